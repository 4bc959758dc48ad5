"""Joint friction models f(v) (the friction term of eq. (A1)), on either side of the spring.

Each model maps a velocity v (the link's q̇, or the rotor's q̇_m for motor-side
friction; rad/s, shape (n,)) to the friction torque (N·m, shape (n,)) that opposes the
motion. :class:`LuGreFriction` also has a state per joint (:mod:`fjmanip.motor.stateful`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector, positive_vector, readonly, table_vector
from ..errors import DimensionError, ParameterError
from ..registry import Registry
from .compiled_form import CompiledForm, per_joint_rows
from .stateful import StatefulElement

__all__ = [
    "FRICTION_MODELS",
    "CoulombViscousFriction",
    "FrictionModel",
    "LuGreFriction",
    "NoFriction",
    "StribeckFriction",
    "TanhFriction",
    "ViscousFriction",
]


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

    def scaled(self, factors: ArrayLike) -> FrictionModel:
        """The same model with its torque levels scaled per joint (wear, uncertainty).

        What scales is each model's force levels (Coulomb, static, viscous); its shape
        parameters (velocities, exponents, the bristle stiffness) stay.

        Parameters
        ----------
        factors : array_like
            Per-joint factors, shape (n,), > 0.
        """
        raise ParameterError("friction_scale", type(self).__name__, "a model with torque "
                             "levels to scale")  # fmt: skip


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

    def scaled(self, factors: ArrayLike) -> NoFriction:
        """No friction, scaled: still none."""
        return self


def _factors(factors: ArrayLike) -> NDArray[np.float64]:
    return positive_vector("friction_scale", np.atleast_1d(np.asarray(factors, float)))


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

    def scaled(self, factors: ArrayLike) -> ViscousFriction:
        """B scaled per joint."""
        return ViscousFriction(self.b * _factors(factors))


@dataclass(frozen=True, init=False, eq=False)
class TanhFriction(FrictionModel):
    r"""Continuous, symmetric friction of eq. (A5).

    .. math::

        f(\dot{q}) = \gamma_1[\tanh(\gamma_2 \dot{q}) - \tanh(\gamma_3 \dot{q})]
        + \gamma_4 \tanh(\gamma_5 \dot{q}) + \gamma_6 \dot{q} \qquad (A5)

    element-wise.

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

    def scaled(self, factors: ArrayLike) -> TanhFriction:
        """γ1, γ4 and γ6 (the torque levels of (A5)) scaled per joint."""
        f = _factors(factors)
        g = np.array(np.broadcast_to(self.gamma, (6, max(f.size, self.gamma.shape[1]))))
        g[[0, 3, 5]] *= f
        return TanhFriction(g)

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


#: Default regularisation velocity v_ε of the sign, rad/s.
DEFAULT_V_EPS = 1e-3
#: Default Stribeck exponent δ (the Gaussian shape).
DEFAULT_DELTA = 2.0


class _JointParameterFriction(FrictionModel):
    """A friction model whose parameters are its ``toml_keys``, each one value or n.

    The parameters are read-only 1-D arrays of one common length (1: shared by every
    joint), validated once (finite, ≥ 0; those in :attr:`positive` > 0); their order in
    ``toml_keys`` is the rows of the compiled form's table.
    """

    toml_keys: ClassVar[tuple[str, ...]]
    #: Parameters that must be > 0 (the others ≥ 0).
    positive: ClassVar[tuple[str, ...]] = ()
    #: TOML entries that may be left out, with their values.
    defaults: ClassVar[Mapping[str, float]] = {}
    #: The parameters that are torque levels (:meth:`scaled` scales them).
    levels: ClassVar[tuple[str, ...]] = ()

    def scaled(self, factors: ArrayLike) -> FrictionModel:
        """The torque levels (:attr:`levels`) scaled per joint; the rest unchanged."""
        f = _factors(factors)
        return type(self)(**{k: getattr(self, k) * (f if k in self.levels else 1.0)
                             for k in self.toml_keys})  # fmt: skip

    def _set(self, **values: ArrayLike) -> None:
        name = type(self).__name__
        out = {k: np.atleast_1d(as_vector(k, np.atleast_1d(v))) for k, v in values.items()}
        sizes = {a.shape[0] for a in out.values()} - {1}
        if len(sizes) > 1:
            raise DimensionError(
                f"{name} parameters", "one entry or n entries each",
                {k: a.shape for k, a in out.items()}, "the same number of joints in each",
            )  # fmt: skip
        size = sizes.pop() if sizes else 1
        for k, a in out.items():
            strict = k in self.positive
            if not np.all(a > 0 if strict else a >= 0):
                raise ParameterError(k, a.tolist(), "> 0 in every entry" if strict else ">= 0")
            object.__setattr__(self, k, readonly(np.array(np.broadcast_to(a, (size,)), float)))

    @classmethod
    def from_table(cls, table: Mapping[str, Any], n: int) -> FrictionModel:
        """The parameters: scalars or one entry per joint (those in ``defaults`` optional)."""
        full = {**cls.defaults, **table}
        return cls(**{k: table_vector(full, k, n) for k in cls.toml_keys})

    @property
    def n(self) -> int | None:
        """Number of joints, or ``None`` when one parameter set is shared."""
        k = getattr(self, self.toml_keys[0]).shape[0]
        return None if k == 1 else int(k)

    def native_parameters(self, n: int) -> NDArray[np.float64]:
        """The parameters in ``toml_keys`` order, shape (len(toml_keys), n).

        Parameters
        ----------
        n : int
            Number of joints.
        """
        return per_joint_rows(n, *(getattr(self, k) for k in self.toml_keys))


@dataclass(frozen=True, init=False, eq=False)
class CoulombViscousFriction(_JointParameterFriction):
    """Coulomb + viscous friction with its own levels for each direction of motion.

    f(v) = F_c± tanh(v / v_ε) + b± v, with (F_c+, b+) for v ≥ 0 and (F_c−, b−) for v < 0
    (the asymmetric Coulomb and viscous levels harmonic drives show; e.g. the
    Compliant Joint Toolbox's joint models, Wagner et al., "The Compliant Joint
    Toolbox for MATLAB", 2019). The sign function is regularised by tanh(v / v_ε):
    below |v| ≈ v_ε the Coulomb term is a steep viscous one, so this model cannot stick
    (LuGre can).

    Parameters
    ----------
    coulomb_pos, coulomb_neg : array_like
        Coulomb levels F_c+ and F_c− (magnitudes), N·m, ≥ 0; one value or one per joint.
    viscous_pos, viscous_neg : array_like
        Viscous coefficients b+ and b−, N·m·s/rad, ≥ 0.
    v_eps : array_like, optional
        Regularisation velocity v_ε of the sign, rad/s, > 0 (1e-3 by default).
    """

    toml_keys = ("coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg", "v_eps")
    levels = ("coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg")
    native_name = "coulomb_viscous"
    positive = ("v_eps",)
    defaults = MappingProxyType({"v_eps": DEFAULT_V_EPS})

    coulomb_pos: NDArray[np.float64]
    coulomb_neg: NDArray[np.float64]
    viscous_pos: NDArray[np.float64]
    viscous_neg: NDArray[np.float64]
    v_eps: NDArray[np.float64]

    def __init__(
        self,
        coulomb_pos: ArrayLike,
        coulomb_neg: ArrayLike,
        viscous_pos: ArrayLike,
        viscous_neg: ArrayLike,
        v_eps: ArrayLike = DEFAULT_V_EPS,
    ) -> None:
        self._set(coulomb_pos=coulomb_pos, coulomb_neg=coulomb_neg, viscous_pos=viscous_pos,
                  viscous_neg=viscous_neg, v_eps=v_eps)  # fmt: skip

    def torque(self, dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """F_c± tanh(q̇ / v_ε) + b± q̇, element-wise."""
        pos = dq >= 0.0
        fc = np.where(pos, self.coulomb_pos, self.coulomb_neg)
        b = np.where(pos, self.viscous_pos, self.viscous_neg)
        return fc * np.tanh(dq / self.v_eps) + b * dq


@dataclass(frozen=True, init=False, eq=False)
class StribeckFriction(_JointParameterFriction):
    """Stribeck friction: Coulomb, static break-away and viscous levels.

    f(v) = [F_c + (F_s − F_c) exp(−|v / v_s|^δ)] tanh(v / v_ε) + F_v v
    (the Stribeck curve of Armstrong-Hélouvry, Dupont and Canudas de Wit, "A survey of
    models, analysis tools and compensation methods for the control of machines with
    friction", Automatica 30(7), 1994). The sign is regularised by tanh(v / v_ε) with
    v_ε ≪ v_s, so the steady curve has its Stribeck dip but the model does not stick
    (LuGre does).

    Parameters
    ----------
    coulomb : array_like
        Coulomb level F_c, N·m, ≥ 0; one value or one per joint.
    static : array_like
        Static (break-away) level F_s, N·m, ≥ 0.
    v_stribeck : array_like
        Stribeck velocity v_s, rad/s, > 0.
    viscous : array_like
        Viscous coefficient F_v, N·m·s/rad, ≥ 0.
    delta : array_like, optional
        Stribeck exponent δ, > 0 (2, the Gaussian shape, by default).
    v_eps : array_like, optional
        Regularisation velocity v_ε of the sign, rad/s, > 0 (1e-3 by default).
    """

    toml_keys = ("coulomb", "static", "v_stribeck", "viscous", "delta", "v_eps")
    levels = ("coulomb", "static", "viscous")
    native_name = "stribeck"
    positive = ("v_stribeck", "delta", "v_eps")
    defaults = MappingProxyType({"delta": DEFAULT_DELTA, "v_eps": DEFAULT_V_EPS})

    coulomb: NDArray[np.float64]
    static: NDArray[np.float64]
    v_stribeck: NDArray[np.float64]
    viscous: NDArray[np.float64]
    delta: NDArray[np.float64]
    v_eps: NDArray[np.float64]

    def __init__(
        self,
        coulomb: ArrayLike,
        static: ArrayLike,
        v_stribeck: ArrayLike,
        viscous: ArrayLike,
        delta: ArrayLike = DEFAULT_DELTA,
        v_eps: ArrayLike = DEFAULT_V_EPS,
    ) -> None:
        self._set(coulomb=coulomb, static=static, v_stribeck=v_stribeck, viscous=viscous,
                  delta=delta, v_eps=v_eps)  # fmt: skip

    def torque(self, dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """The regularised Stribeck curve, element-wise."""
        g = self.coulomb + (self.static - self.coulomb) * np.exp(
            -(np.abs(dq / self.v_stribeck) ** self.delta)
        )
        return g * np.tanh(dq / self.v_eps) + self.viscous * dq


@dataclass(frozen=True, init=False, eq=False)
class LuGreFriction(_JointParameterFriction, StatefulElement):
    """LuGre friction: a bristle state per joint, so friction sticks and breaks away.

    Canudas de Wit, Olsson, Åström and Lischinsky, "A new model for control of systems with
    friction", IEEE Trans. Automatic Control 40(3), 1995:

        ż = v − σ0 |v| z / g(v),    f = σ0 z + σ1 ż + σ2 v,
        g(v) = F_c + (F_s − F_c) exp(−|v / v_s|^δ),

    with z the mean bristle deflection (rad), v the joint's rate. At rest the bristles act as
    a stiff spring σ0 with damping σ1 + σ2: a torque below F_s only deflects them
    (presliding, a hysteresis in displacement), one above it breaks them away. In steady
    sliding z = g(v) sgn(v)/σ0 and f = g(v) sgn(v) + σ2 v, the Stribeck curve with no
    regularised sign. The bristles store σ0 z²/2; the model is not passive for every σ1
    (Barabanov & Ortega, 2000), so :meth:`LuGreFriction.power_lost` is the exact balance
    f v − σ0 z ż, which the energy tests integrate.

    As a friction model its :meth:`torque` is the steady sliding curve (what the
    rigid limit and the friction–velocity figures use); the plant runs the bristle
    dynamics through :meth:`evaluate` (compiled: ``lugre`` in ``drive.hpp``'s stateful
    forms).

    Parameters
    ----------
    sigma0 : array_like
        Bristle stiffness σ0, N·m/rad, > 0; one value or one per joint.
    sigma1 : array_like
        Bristle damping σ1, N·m·s/rad, ≥ 0.
    sigma2 : array_like
        Viscous coefficient σ2, N·m·s/rad, ≥ 0.
    coulomb : array_like
        Coulomb level F_c, N·m, > 0.
    static : array_like
        Static (break-away) level F_s, N·m, > 0.
    v_stribeck : array_like
        Stribeck velocity v_s, rad/s, > 0.
    delta : array_like, optional
        Stribeck exponent δ, > 0 (2 by default).
    """

    toml_keys = ("sigma0", "sigma1", "sigma2", "coulomb", "static", "v_stribeck", "delta")
    levels = ("sigma2", "coulomb", "static")
    native_name = "lugre"
    positive = ("sigma0", "coulomb", "static", "v_stribeck", "delta")
    defaults = MappingProxyType({"delta": DEFAULT_DELTA})
    state_name = "bristle"
    state_unit = "rad"

    sigma0: NDArray[np.float64]
    sigma1: NDArray[np.float64]
    sigma2: NDArray[np.float64]
    coulomb: NDArray[np.float64]
    static: NDArray[np.float64]
    v_stribeck: NDArray[np.float64]
    delta: NDArray[np.float64]

    def __init__(
        self,
        sigma0: ArrayLike,
        sigma1: ArrayLike,
        sigma2: ArrayLike,
        coulomb: ArrayLike,
        static: ArrayLike,
        v_stribeck: ArrayLike,
        delta: ArrayLike = DEFAULT_DELTA,
    ) -> None:
        self._set(sigma0=sigma0, sigma1=sigma1, sigma2=sigma2, coulomb=coulomb,
                  static=static, v_stribeck=v_stribeck, delta=delta)  # fmt: skip

    def stribeck(self, v: NDArray[np.float64]) -> NDArray[np.float64]:
        """g(v) = F_c + (F_s − F_c) exp(−|v / v_s|^δ), shape (n,), N·m.

        Parameters
        ----------
        v : numpy.ndarray
            Joint rates, shape (n,), rad/s.
        """
        return self.coulomb + (self.static - self.coulomb) * np.exp(
            -(np.abs(v / self.v_stribeck) ** self.delta)
        )

    def torque(self, dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """The steady sliding friction g(v) sgn(v) + σ2 v (zero at rest), shape (n,)."""
        return self.stribeck(dq) * np.sign(dq) + self.sigma2 * dq

    def evaluate(
        self, v: NDArray[np.float64], w: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(f, ż) = (σ0 z + σ1 ż + σ2 v, v − σ0 |v| z / g(v)) at rate v, bristles z = w."""
        zdot = v - self.sigma0 * np.abs(v) * w / self.stribeck(v)
        return self.sigma0 * w + self.sigma1 * zdot + self.sigma2 * v, zdot

    def stored_energy(self, w: NDArray[np.float64]) -> float:
        """Σ σ0 z²/2 (J)."""
        return 0.5 * float(np.sum(self.sigma0 * w * w))

    def stored_gradient(self, w: NDArray[np.float64]) -> NDArray[np.float64]:
        """σ0 z."""
        return np.asarray(self.sigma0 * w, float)

    def fastest_rate(self, v: NDArray[np.float64]) -> NDArray[np.float64]:
        """σ0 |v| / g(v), 1/s."""
        return np.asarray(self.sigma0 * np.abs(v) / self.stribeck(v), float)


#: Friction models by their TOML name (``[friction] model = "..."``).
FRICTION_MODELS: Registry[type[FrictionModel]] = Registry(
    "friction model",
    {
        "none": NoFriction,
        "viscous": ViscousFriction,
        "tanh": TanhFriction,
        "coulomb_viscous": CoulombViscousFriction,
        "stribeck": StribeckFriction,
        "lugre": LuGreFriction,
    },
)
