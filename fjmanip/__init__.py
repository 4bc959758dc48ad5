"""fjmanip: simulation and adaptive output-feedback control of flexible-joint arms.

Link dynamics from Pinocchio on any URDF, a separate motor layer (rotors, joint
springs, friction, rotor–link coupling), the composite DSAC and DMSAC controllers of
Ulrich & Sasiadek's flexible-joint space manipulator paper, and its square-trajectory
benchmark. Typical use::

    import fjmanip
    result = fjmanip.simulate("paper_two_link", fjmanip.paper_controller("dsac"))
"""

from .arms import flexible_arm
from .chain import planar_chain_urdf, write_planar_chain
from .config import load_motor_layer, motor_layer_from_dict
from .controllers import (
    DMSAC,
    DSAC,
    CallableController,
    Controller,
    DMSACGains,
    DSACGains,
    LoopDimensions,
    Measurement,
)
from .errors import (
    DimensionError,
    FjmanipError,
    FrameNotFoundError,
    JointNotFoundError,
    NonFiniteInputError,
    OptionalDependencyError,
    ParameterError,
    ResultFileError,
    RobotLoadError,
    SimulationDiverged,
    UnsupportedJointError,
    WorkspaceError,
)
from .friction import FrictionModel, NoFriction, TanhFriction, ViscousFriction
from .ideal_model import DiscreteIdealModel, IdealModel
from .kinematics import inverse_kinematics
from .link_model import LinkModel, load_robot
from .metrics import polyline_metrics
from .motor import MotorLayer
from .native import native_available
from .outputs import JointSpaceOutput, Output, TaskSpaceOutput
from .plant import FlexibleJointPlant
from .presets import (
    PAPER,
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_plant,
    paper_robot,
    paper_trajectory,
)
from .result import SimulationResult
from .simulation import simulate
from .stability import asp_along_path, asp_check, boundary_layer
from .stiffness import CubicSoftWindupStiffness, LinearStiffness, StiffnessModel
from .trajectories import CallableTrajectory, PolylineTrajectory, SquareTrajectory, Trajectory

__version__ = "0.1.0"

__all__ = [
    "DMSAC",
    "DSAC",
    "PAPER",
    "CallableController",
    "CallableTrajectory",
    "Controller",
    "CubicSoftWindupStiffness",
    "DMSACGains",
    "DSACGains",
    "DimensionError",
    "DiscreteIdealModel",
    "FjmanipError",
    "FlexibleJointPlant",
    "FrameNotFoundError",
    "FrictionModel",
    "IdealModel",
    "JointNotFoundError",
    "JointSpaceOutput",
    "LinearStiffness",
    "LinkModel",
    "LoopDimensions",
    "Measurement",
    "MotorLayer",
    "NoFriction",
    "NonFiniteInputError",
    "OptionalDependencyError",
    "Output",
    "ParameterError",
    "PolylineTrajectory",
    "ResultFileError",
    "RobotLoadError",
    "SimulationDiverged",
    "SimulationResult",
    "SquareTrajectory",
    "StiffnessModel",
    "TanhFriction",
    "TaskSpaceOutput",
    "Trajectory",
    "UnsupportedJointError",
    "ViscousFriction",
    "WorkspaceError",
    "__version__",
    "asp_along_path",
    "asp_check",
    "boundary_layer",
    "flexible_arm",
    "inverse_kinematics",
    "load_motor_layer",
    "load_robot",
    "motor_layer_from_dict",
    "native_available",
    "paper_controller",
    "paper_ideal_model",
    "paper_initial_configuration",
    "paper_plant",
    "paper_robot",
    "paper_trajectory",
    "planar_chain_urdf",
    "polyline_metrics",
    "simulate",
    "write_planar_chain",
]
