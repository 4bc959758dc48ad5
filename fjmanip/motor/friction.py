"""Link-side joint friction models f(q̇) (the friction term of eq. (A1)).

Each model maps the link velocity q̇ (rad/s, shape (n,)) to the friction torque
(N·m, shape (n,)) that opposes the motion in eq. (A1).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import positive_vector, readonly, table_vector
from ..errors import DimensionError, ParameterError
from ..registry import Registry
from .compiled_form import CompiledForm, per_joint_rows

__all__ = ["FRICTION_MODELS", "FrictionModel", "NoFriction", "TanhFriction", "ViscousFriction"]


class FrictionModel(CompiledForm, ABC):
    """Family interface of friction models.

    A new model is a subclass implementing :attr:`n`, :meth:`torque` and
    :meth:`from_table`, plus one entry in :data:`FRICTION_MODELS` for the TOML reader.
    It then runs on the NumPy stepper; a compiled form
    (:class:`~fjmanip.motor.compiled_form.CompiledForm`: one function in ``drive.hpp``,
    :attr:`native_name` and :meth:`native_parameters`) runs it compiled.
    """

    #: Whether f(q̇) is identically zero (lets the plants skip the friction term).
    is_zero: bool = False

    @property
    @abstractmethod
    def n(self) -> int | None:
        """Number of joints, or ``None`` if the model fits any."""

    @abstractmethod
    def torque(self, dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """Friction torque f(q̇), shape (n,), N·m.

        Parameters
        ----------
        dq : numpy.ndarray
            Link velocity q̇, shape (n,), rad/s.
        """

    #: The keys of the model's TOML table besides ``model`` (``None``: not checked).
    toml_keys: ClassVar[tuple[str, ...] | None] = None

    @classmethod
    def from_table(cls, table: Mapping[str, Any], n: int) -> FrictionModel:
        """Build the model from its TOML table (``[friction]``) for ``n`` joints.

        Models without a TOML form keep this default, which refuses.

        Parameters
        ----------
        table : mapping
            The parsed ``[friction]`` table.
        n : int
            Number of joints (a scalar entry is repeated ``n`` times).
        """
        raise ParameterError(
            "friction.model", cls.__name__, "a model with a TOML form (from_table)"
        )

    def check_size(self, n: int) -> None:
        """Raise :class:`DimensionError` unless the model fits ``n`` joints.

        Parameters
        ----------
        n : int
            The number of joints expected.
        """
        if self.n is not None and self.n != n:
            raise DimensionError(
                f"{type(self).__name__} parameters", (n,), (self.n,), "one entry per joint"
            )


@dataclass(frozen=True)
class NoFriction(FrictionModel):
    """Frictionless joints, f(q̇) = 0 (the reduced model (1)–(2))."""

    toml_keys = ()
    native_name = "none"

    is_zero = True

    def native_parameters(self, n: int) -> NDArray[np.float64]:
        """No parameters: shape (0, n).

        Parameters
        ----------
        n : int
            Number of joints.
        """
        return per_joint_rows(n)

    @classmethod
    def from_table(cls, table: Mapping[str, Any], n: int) -> NoFriction:
        """No parameters."""
        return cls()

    @property
    def n(self) -> None:
        """Fits any number of joints."""
        return None

    def torque(self, dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """Zero, shape (n,)."""
        return np.zeros_like(dq)


@dataclass(frozen=True, init=False, eq=False)
class ViscousFriction(FrictionModel):
    """Viscous friction f = b q̇.

    Parameters
    ----------
    b : array_like
        Per-joint viscous coefficients, shape (n,), N·m·s/rad, > 0.
    """

    toml_keys = ("b",)
    native_name = "viscous"

    b: NDArray[np.float64]

    def __init__(self, b: ArrayLike) -> None:
        object.__setattr__(self, "b", readonly(positive_vector("b", b)))

    def native_parameters(self, n: int) -> NDArray[np.float64]:
        """[b], shape (1, n).

        Parameters
        ----------
        n : int
            Number of joints.
        """
        return per_joint_rows(n, self.b)

    @classmethod
    def from_table(cls, table: Mapping[str, Any], n: int) -> ViscousFriction:
        """``b`` (N·m·s/rad): a scalar or one entry per joint."""
        return cls(table_vector(table, "b", n))

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.b.shape[0])

    def torque(self, dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """B q̇."""
        return self.b * dq


@dataclass(frozen=True, init=False, eq=False)
class TanhFriction(FrictionModel):
    """Continuous, symmetric friction of eq. (A5).

    f(q̇) = γ1 [tanh(γ2 q̇) − tanh(γ3 q̇)] + γ4 tanh(γ5 q̇) + γ6 q̇, element-wise.

    Parameters
    ----------
    gamma : array_like
        The six positive parameters γ1..γ6, shape (6,) (same for every joint) or
        (6, n) (one column per joint). Units: γ1, γ4 in N·m; γ2, γ3, γ5 in s/rad;
        γ6 in N·m·s/rad.

    Notes
    -----
    The model is dissipative (f(q̇)·q̇ ≥ 0) when γ2 ≥ γ3, as in the paper's values;
    :attr:`dissipative` tells.
    """

    toml_keys = ("gamma",)
    native_name = "tanh"

    gamma: NDArray[np.float64]

    def __init__(self, gamma: ArrayLike) -> None:
        g = np.asarray(gamma, dtype=float)
        if g.ndim == 1 and g.shape[0] == 6:
            g = g.reshape(6, 1)
        if g.ndim != 2 or g.shape[0] != 6:
            raise DimensionError("TanhFriction.gamma", "(6,) or (6, n)", g.shape)
        g = positive_vector("gamma", g.ravel()).reshape(g.shape)
        object.__setattr__(self, "gamma", readonly(g))
        # f = Σ_r c_r tanh(s_r q̇) + γ6 q̇ with (c, s) = (γ1, γ2), (−γ1, γ3), (γ4, γ5): one
        # tanh call on a (3, n) array
        object.__setattr__(self, "_scales", readonly(g[[1, 2, 4]].copy()))
        object.__setattr__(self, "_coefs", readonly(np.stack([g[0], -g[0], g[3]])))
        visc = g[5]
        object.__setattr__(self, "_viscous", float(visc[0]) if visc.shape[0] == 1 else visc)

    def native_parameters(self, n: int) -> NDArray[np.float64]:
        """[γ1; …; γ6], shape (6, n).

        Parameters
        ----------
        n : int
            Number of joints.
        """
        return per_joint_rows(n, *self.gamma)

    @classmethod
    def from_table(cls, table: Mapping[str, Any], n: int) -> TanhFriction:
        """``gamma``: six values, or six rows of one entry per joint."""
        return cls(np.asarray(table.get("gamma", []), float))

    @property
    def n(self) -> int | None:
        """Number of joints, or ``None`` when one parameter set is shared."""
        return None if self.gamma.shape[1] == 1 else int(self.gamma.shape[1])

    @property
    def dissipative(self) -> bool:
        """Whether f(q̇)·q̇ ≥ 0 for all q̇ (γ2 ≥ γ3 on every joint)."""
        return bool(np.all(self.gamma[1] >= self.gamma[2]))

    def torque(self, dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """Eq. (A5)."""
        th = np.tanh(self._scales * dq)  # type: ignore[attr-defined]
        return (self._coefs * th).sum(axis=0) + self._viscous * dq  # type: ignore[attr-defined]


#: Friction models by their TOML name (``[friction] model = "..."``).
FRICTION_MODELS: Registry[type[FrictionModel]] = Registry(
    "friction model", {"none": NoFriction, "viscous": ViscousFriction, "tanh": TanhFriction}
)
