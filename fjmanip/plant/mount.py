"""What the arm's root stands on: a fixed base or a free-floating spacecraft.

The base is one component a plant holds (``plant.base``), and what differs between the
two kinds is asked of it rather than tested for across the code: the state it adds to
z = [q, q_m, q̇, q̇_m] (nothing, or the base pose and twist), the steppers that integrate
it (flat RK4, or RKMK4 on SE(3)) and whether the off-nominal events apply.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

from .spacecraft import Spacecraft

__all__ = ["FIXED_BASE", "Base", "FixedBase", "FreeFloatingBase"]


class Base(ABC):
    """Family interface of the arm's base (a frozen dataclass per kind)."""

    #: "fixed" or "free-floating" (the CLI's ``--base`` words).
    mode: ClassVar[str]
    #: Whether the base moves (its pose and twist are states).
    free: ClassVar[bool]
    #: Entries the base adds to the state after [q, q_m, q̇, q̇_m].
    state_entries: ClassVar[int]
    #: The stepper backends that integrate a plant on this base.
    steppers: ClassVar[tuple[str, ...]]
    #: What :meth:`stepper_reason` says of any other backend.
    stepper_hint: ClassVar[str]

    def stepper_reason(self, backend: str) -> str | None:
        """Why ``backend`` cannot step a plant on this base (``None`` when it can).

        Parameters
        ----------
        backend : str
            A stepper backend name ("numpy", "native", "lie").
        """
        return None if backend in self.steppers else self.stepper_hint

    @property
    @abstractmethod
    def events_reason(self) -> str | None:
        """Why the off-nominal events cannot run on this base (``None`` when they can)."""


@dataclass(frozen=True)
class FixedBase(Base):
    """The paper's stabilised platform: the arm's root does not move."""

    mode: ClassVar[str] = "fixed"
    free: ClassVar[bool] = False
    state_entries: ClassVar[int] = 0
    steppers: ClassVar[tuple[str, ...]] = ("numpy", "native")
    stepper_hint: ClassVar[str] = (
        "a fixed-base plant (flat coordinates: the 'numpy' or 'native' RK4)"
    )

    @property
    def events_reason(self) -> None:
        """``None``: every event applies."""
        return None


@dataclass(frozen=True)
class FreeFloatingBase(Base):
    """A free-floating spacecraft at the arm's root (no gravity, no external force).

    Parameters
    ----------
    spacecraft : Spacecraft
        The platform's rigid-body parameters.
    """

    mode: ClassVar[str] = "free-floating"
    free: ClassVar[bool] = True
    state_entries: ClassVar[int] = 13  # pose (p, quaternion x y z w), twist (v, ω)
    steppers: ClassVar[tuple[str, ...]] = ("lie",)
    stepper_hint: ClassVar[str] = (
        "a free-floating base is stepped by the Lie-group stepper (backend 'lie')"
    )

    spacecraft: Spacecraft

    @property
    def events_reason(self) -> str:
        """The off-nominal events rebuild fixed-base plants."""
        return "none on a free-floating base (the off-nominal events rebuild fixed-base plants)"


#: The fixed base every fixed-base plant holds.
FIXED_BASE = FixedBase()
