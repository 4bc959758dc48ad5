"""Stage 1, the robot: rigid link dynamics and kinematics of an arm, from a URDF.

:class:`LinkModel` (Pinocchio's CRBA, RNEA, ABA and frame kinematics on a copy of the
arm's model), :func:`load_robot` (URDF paths, bundled and example-robot-data names,
locked joints), the bundled robot resources and the planar chain generator. Nothing
here knows about motors, springs or control.
"""

from .chain import planar_chain_urdf, write_planar_chain
from .link_model import (
    PRISMATIC_JOINTS,
    REVOLUTE_JOINTS,
    SUPPORTED_JOINTS,
    FrameKinematics,
    LinkModel,
    reach,
)
from .loading import RobotSource, as_link_model, load_robot
from .resources import ERD_ROBOTS, bundled_robot_names

__all__ = [
    "ERD_ROBOTS",
    "PRISMATIC_JOINTS",
    "REVOLUTE_JOINTS",
    "SUPPORTED_JOINTS",
    "FrameKinematics",
    "LinkModel",
    "RobotSource",
    "as_link_model",
    "bundled_robot_names",
    "load_robot",
    "planar_chain_urdf",
    "reach",
    "write_planar_chain",
]
