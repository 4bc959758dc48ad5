"""Stage 5, the outputs: y = α x + ẋ (eq. (6)) and the inverse kinematics of x.

:class:`TaskSpaceOutput` (any of x, y, z and the SO(3) log rx, ry, rz of a frame) and
:class:`JointSpaceOutput` (x = q), sharing :class:`Output`.
"""

from .base import DEFAULT_ALPHA, Output, OutputSample
from .joint_space import JointSpaceOutput
from .kinematics import inverse_kinematics
from .task_space import COMPONENTS, TaskSpaceOutput

__all__ = [
    "COMPONENTS",
    "DEFAULT_ALPHA",
    "JointSpaceOutput",
    "Output",
    "OutputSample",
    "TaskSpaceOutput",
    "inverse_kinematics",
]
