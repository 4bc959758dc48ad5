"""Stage 4, the steppers: one control period of the plant with τ held.

:class:`RK4Stepper` (NumPy, the reference, runs every fixed-base plant),
:class:`NativeStepper` (the same RK4 in C++ around Pinocchio's ABA, for the built-in
models) and :class:`LieRK4Stepper` (RK4 on SE(3) for a free-floating base), chosen by
:func:`make_stepper` from :data:`STEPPERS`.
"""

from .base import Stepper
from .lie import LieRK4Stepper
from .native import (
    NATIVE_FRICTION,
    NATIVE_PLANTS,
    NATIVE_STIFFNESS,
    NativeStepper,
    native_available,
    native_unsupported_reason,
)
from .registry import BACKENDS, STEPPERS, make_stepper
from .rk4 import RK4Stepper, rk4_step, rk4_steps

__all__ = [
    "BACKENDS",
    "NATIVE_FRICTION",
    "NATIVE_PLANTS",
    "NATIVE_STIFFNESS",
    "STEPPERS",
    "LieRK4Stepper",
    "NativeStepper",
    "RK4Stepper",
    "Stepper",
    "make_stepper",
    "native_available",
    "native_unsupported_reason",
    "rk4_step",
    "rk4_steps",
]
