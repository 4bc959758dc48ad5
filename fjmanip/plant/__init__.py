"""Stage 3, the plant: link model plus motor layer, one class per coupling mode.

``FlexibleJointPlant(link, motor)`` builds the plant of ``motor.coupling``:
:class:`ReducedPlant` (eqs. (1)–(2)), :class:`ConstantCouplingPlant` (eqs. (A1)–(A2))
or :class:`RotorBodyPlant` (exact rotor bodies); :class:`RigidPlant` is their rigid limit
(13)–(14); :class:`FreeFloatingPlant` puts the arm on a free-floating
:class:`Spacecraft`. :func:`flexible_arm` loads a bundled
arm with the motor layer stored beside its URDF.
"""

from .arms import arm_names, flexible_arm, motor_config
from .base import AccelerationKernel, FlexibleJointPlant, PlantState
from .constant import ConstantCouplingPlant
from .floating import FloatingKinematics, FreeFloatingPlant, floating_model
from .linearization import fastest_mode, linearize
from .mount import FIXED_BASE, Base, FixedBase, FreeFloatingBase
from .reduced import ReducedPlant
from .representative import representative_motor_layer
from .rigid import RigidPlant, rigid_limit
from .rotor_bodies import RotorBodyPlant
from .spacecraft import (
    BASE_MODES,
    DEFAULT_MASS_RATIO,
    Spacecraft,
    parse_base,
    representative_spacecraft,
)

__all__ = [
    "BASE_MODES",
    "DEFAULT_MASS_RATIO",
    "FIXED_BASE",
    "AccelerationKernel",
    "Base",
    "ConstantCouplingPlant",
    "FixedBase",
    "FlexibleJointPlant",
    "FloatingKinematics",
    "FreeFloatingBase",
    "FreeFloatingPlant",
    "PlantState",
    "ReducedPlant",
    "RigidPlant",
    "RotorBodyPlant",
    "Spacecraft",
    "arm_names",
    "fastest_mode",
    "flexible_arm",
    "floating_model",
    "linearize",
    "motor_config",
    "parse_base",
    "representative_motor_layer",
    "representative_spacecraft",
    "rigid_limit",
]
