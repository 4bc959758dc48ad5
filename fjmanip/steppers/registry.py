"""The steppers by backend name, and the choice of one for a plant.

``"auto"`` takes the first stepper of :data:`STEPPERS` that can run the plant here
(the compiled one when it was built and covers the plant's models, else NumPy).
"""

from __future__ import annotations

from ..errors import ParameterError
from ..plant.base import FlexibleJointPlant
from ..registry import Registry
from .base import Stepper
from .lie import LieRK4Stepper
from .native import NativeStepper
from .rk4 import RK4Stepper

__all__ = ["BACKENDS", "STEPPERS", "make_stepper"]

#: The plant steppers by backend name, in the order ``"auto"`` tries them.
STEPPERS: Registry[type[Stepper]] = Registry(
    "stepper backend", {"native": NativeStepper, "numpy": RK4Stepper, "lie": LieRK4Stepper}
)

#: Backend names :func:`make_stepper` accepts.
BACKENDS: tuple[str, ...] = ("auto", *STEPPERS.names())


def make_stepper(
    plant: FlexibleJointPlant,
    dt: float,
    substeps: int,
    backend: str = "auto",
    steppers: Registry[type[Stepper]] = STEPPERS,
) -> Stepper:
    """The plant's stepper: compiled or NumPy RK4 (the same method and trajectory).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    dt : float
        Control period, s.
    substeps : int
        Steps per period.
    backend : str, optional
        A name of ``steppers`` (``"native"``: :class:`NativeStepper`, an error if it was
        not built or does not cover the plant; ``"numpy"``: :class:`RK4Stepper`), or
        ``"auto"`` (default): the first that can run the plant.
    steppers : Registry, optional
        The steppers to choose from.
    """
    if backend == "auto":
        for cls in steppers.values():
            if cls.unsupported_reason(plant) is None:
                return cls(plant, dt, substeps)
        raise ParameterError("backend", backend, f"one of {', '.join(steppers)} for this plant")
    if not isinstance(backend, str):
        raise ParameterError("backend", backend, f"'auto' or one of {', '.join(steppers)}")
    return steppers[backend](plant, dt, substeps)
