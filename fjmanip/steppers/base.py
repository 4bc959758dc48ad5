"""The stepper family's base: one control period of the plant with τ held.

The controller holds τ constant over each control period (zero-order hold), so the
plant is integrated over one period with τ fixed by ``substeps`` fixed steps (h =
dt / substeps). Adaptive integrators would restart at every sample and lose to
fixed-step RK4 here. Steppers work on the plant's state z = [q, q_m, q̇, q̇_m].
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError

if TYPE_CHECKING:
    from ..plant.base import FlexibleJointPlant

__all__ = ["Stepper"]


class Stepper(ABC):
    """Family base of the plant steppers: one control period with τ held.

    A new stepper is a subclass with a :attr:`backend` name, :meth:`step` and (when it
    cannot run every plant or needs a build) :meth:`unsupported_reason`, plus one
    entry in :data:`fjmanip.steppers.STEPPERS`.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    dt : float
        Control period, s.
    substeps : int
        Steps per period (step h = dt / substeps).
    """

    #: The ``backend`` name the stepper registry knows this stepper by.
    backend: str = ""

    def __init__(self, plant: FlexibleJointPlant, dt: float, substeps: int) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ParameterError("dt", dt, "finite and > 0")
        if int(substeps) != substeps or substeps < 1:
            raise ParameterError("substeps", substeps, "a positive integer")
        self.n = plant.n
        self.h = dt / substeps
        self.substeps = int(substeps)

    @classmethod
    def unsupported_reason(cls, plant: FlexibleJointPlant) -> str | None:
        """Why this stepper cannot run ``plant`` here (``None`` when it can).

        Parameters
        ----------
        plant : FlexibleJointPlant
            The plant to integrate.
        """
        return None

    @abstractmethod
    def step(self, z: NDArray[np.float64], tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """Advance z = [q, q_m, q̇, q̇_m] by one period with τ held; a new array."""
