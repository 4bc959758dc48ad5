"""Stage 2, the motor layer: what sits on the motor side of each joint spring.

Rotor inertias J_m, the joint springs (:mod:`~fjmanip.motor.stiffness`), link-side
friction (:mod:`~fjmanip.motor.friction`), the rotor–link coupling (the S matrix of the
Appendix and the rotor-body tree, :mod:`~fjmanip.motor.coupling`), the
:class:`MotorLayer` that holds them, and its TOML reader. It builds on the robot stage
only.
"""

from .config import load_motor_layer, motor_layer_from_dict
from .friction import (
    FRICTION_MODELS,
    CoulombViscousFriction,
    FrictionModel,
    NoFriction,
    StribeckFriction,
    TanhFriction,
    ViscousFriction,
)
from .layer import COUPLING_MODES, CouplingMode, MotorLayer
from .stiffness import (
    STIFFNESS_MODELS,
    CubicSoftWindupStiffness,
    LinearStiffness,
    StiffnessModel,
)

__all__ = [
    "COUPLING_MODES",
    "FRICTION_MODELS",
    "STIFFNESS_MODELS",
    "CoulombViscousFriction",
    "CouplingMode",
    "CubicSoftWindupStiffness",
    "FrictionModel",
    "LinearStiffness",
    "MotorLayer",
    "NoFriction",
    "StiffnessModel",
    "StribeckFriction",
    "TanhFriction",
    "ViscousFriction",
    "load_motor_layer",
    "motor_layer_from_dict",
]
