"""The friction models fitted to torque-sensor logs, each linear in its levels.

Every model writes the friction torque as τ_f = Φ(v, t; θ_n) c: a regressor Φ whose columns
depend on a few nonlinear parameters θ_n (a Stribeck velocity, a bristle stiffness), times
levels c that enter linearly. The fit (:mod:`~fjmanip.identify.friction.fit`) solves for c
exactly at each θ_n (variable projection), so the nonlinear search has one to four
dimensions whatever extra linear terms (offset, position harmonics, load) sit beside it.

* ``coulomb_viscous``: F_c± tanh(v/v_ε) + b± v, levels per direction
  (:class:`~fjmanip.motor.CoulombViscousFriction`); θ_n none.
* ``stribeck``: [F_c + (F_s − F_c) exp(−|v/v_s|^δ)] tanh(v/v_ε) + F_v v
  (:class:`~fjmanip.motor.StribeckFriction`; Armstrong-Hélouvry, Dupont and Canudas de
  Wit, Automatica 30(7), 1994); θ_n = (v_s, δ).
* ``lugre``: the bristle force w = σ0 z with ẇ = σ0 v − σ0 |v| w / g(v), g the Stribeck
  curve, and τ_f = w + (σ1/σ0) ẇ + σ2 v (Canudas de Wit et al., IEEE TAC 40(3), 1995;
  :class:`~fjmanip.motor.LuGreFriction`); θ_n = (σ0, F_c, F_s, v_s), levels (σ1/σ0, σ2).
* ``dahl``: ẇ = σ0 v (1 − w sgn(v) / F_c), τ_f = w + σ2 v (Dahl, "A solid friction
  model", Aerospace Corp. TOR-0158, 1968; the exponent-1 form), θ_n = (σ0, F_c); it is
  LuGre with F_s = F_c and σ1 = 0, and is written to a card as that.

The bristle state is integrated along the log's own stamps exactly for a rate held over
each step (the ODE is linear in w for a given v: w relaxes to g(v) sgn v at rate
σ0 |v| / g(v)), which stays stable at any σ0 and step, and restarts at each segment
(:class:`~fjmanip.identify.friction.log.Segment`) from the measured friction torque,
clipped to the break-away level.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ...errors import UnknownNameError

#: A pair of arrays (bounds; a force and its rate).
Pair = tuple[NDArray[np.float64], NDArray[np.float64]]

__all__ = [
    "FRICTION_FIT_MODELS",
    "CoulombViscousFit",
    "DahlFit",
    "FrictionFitModel",
    "LuGreFit",
    "SegmentData",
    "StribeckFit",
    "bristle_force",
    "fit_model",
]


@dataclass(frozen=True, eq=False)
class SegmentData:
    """One gap-free stretch of one joint's log, as the models read it.

    Attributes
    ----------
    t : numpy.ndarray
        Stamps, (K,), s.
    q, v : numpy.ndarray
        Angle and rate, (K,), rad and rad/s.
    y : numpy.ndarray
        The friction torque to explain, (K,), N·m.
    load : numpy.ndarray or None
        The joint's rigid-body torque |τ_J| for the load term, (K,), N·m.
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    v: NDArray[np.float64]
    y: NDArray[np.float64]
    load: NDArray[np.float64] | None = None


def _relax(
    t: NDArray[np.float64], rate: NDArray[np.float64], target: NDArray[np.float64], w0: float
) -> NDArray[np.float64]:
    """W with w' = rate_k (target_k − w) held over each step [t_k, t_k+1]; w(t_0) = w0.

    Exact per step: w_{k+1} = α_k w_k + (1 − α_k) target_k, α_k = exp(−rate_k h_k). Done as
    a chunked scan (a chunk's response from rest, then the chunks chained), all in NumPy.
    """
    K = t.size
    h = np.diff(t)
    a = -np.minimum(rate[:-1] * h, 700.0)  # log α_k ≤ 0
    beta = (1.0 - np.exp(a)) * target[:-1]
    steps = K - 1
    B = 64
    chunks = -(-steps // B)
    pad = chunks * B - steps
    a = np.concatenate([a, np.zeros(pad)]).reshape(chunks, B)
    beta = np.concatenate([beta, np.zeros(pad)]).reshape(chunks, B)
    L = np.concatenate([np.zeros((chunks, 1)), np.cumsum(a, axis=1)], axis=1)  # (c, B+1)
    # response at offset m (1..B) from rest: sum_{j<m} beta_j exp(L_m - L_{j+1}),
    # a few thousand chunks at a time (the (c, B, B) array stays below 100 MB)
    mask = np.tril(np.ones((B, B), bool))
    rest = np.empty((chunks, B))
    for lo in range(0, chunks, 2048):
        Lc = L[lo : lo + 2048]
        expo = Lc[:, 1:, None] - Lc[:, None, 1:]  # (c, m, j+1)
        E = np.where(mask, np.exp(np.minimum(expo, 0.0)), 0.0)
        rest[lo : lo + 2048] = np.einsum("cmj,cj->cm", E, beta[lo : lo + 2048])
    decay = np.exp(L[:, 1:])  # from the chunk's start to offset m
    starts = np.empty(chunks)
    w = w0
    for c in range(chunks):
        starts[c] = w
        w = decay[c, -1] * w + rest[c, -1]
    out = (decay * starts[:, None] + rest).reshape(-1)[:steps]
    return np.concatenate([[w0], out])


def bristle_force(seg: SegmentData, sigma0: float, g: NDArray[np.float64]) -> Pair:
    """The bristle force w = σ0 z and its rate along a segment (module docstring).

    Parameters
    ----------
    seg : SegmentData
        The segment.
    sigma0 : float
        Bristle stiffness, N·m/rad.
    g : numpy.ndarray
        The Stribeck curve g(v) > 0 at each sample, (K,), N·m.

    Returns
    -------
    w, dw : numpy.ndarray
        (K,) each: N·m and N·m/s.
    """
    v = seg.v
    rate = sigma0 * np.abs(v) / g
    target = g * np.sign(v)
    w0 = float(np.clip(seg.y[0], -g[0], g[0]))
    w = _relax(seg.t, rate, target, w0)
    dw = sigma0 * v - rate * w
    return w, dw


class FrictionFitModel(ABC):
    """Family interface: a friction model fitted to a torque-sensor log (module docstring).

    A model names its levels (``levels``, linear) and its nonlinear parameters
    (``nonlinear``, with positive bounds and a starting guess from the data), builds the
    regressor of a segment, and turns its fitted values into a motor-layer friction table.
    """

    #: The name used by ``--model``.
    name: ClassVar[str]
    #: The linear parameters, in the regressor's column order.
    levels: ClassVar[tuple[str, ...]]
    #: The nonlinear parameters (searched, > 0).
    nonlinear: ClassVar[tuple[str, ...]] = ()
    #: Whether the model has an internal state integrated along the log.
    dynamic: ClassVar[bool] = False

    def __init__(self, v_eps: float) -> None:
        self.v_eps = float(v_eps)

    def start(self, segs: Sequence[SegmentData]) -> list[NDArray[np.float64]]:
        """Starting points of the nonlinear search (log-space), from the data."""
        return [np.zeros(0)]

    def bounds(self, segs: Sequence[SegmentData]) -> Pair:
        """Bounds of the nonlinear parameters (natural units), from the data."""
        return np.zeros(0), np.zeros(0)

    @abstractmethod
    def regressor(self, seg: SegmentData, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Φ(seg; θ_n), (K, len(levels)): τ_f = Φ c."""

    def lower(self) -> list[float]:
        """Lower bounds of the levels: 0 (a friction level is never negative)."""
        return [0.0] * len(self.levels)

    def fixed(self, seg: SegmentData, theta: NDArray[np.float64]) -> NDArray[np.float64] | None:
        """The part of τ_f with no level in front (a bristle force), or None."""
        return None

    @abstractmethod
    def table(self, values: Mapping[str, float]) -> dict[str, Any]:
        """The motor layer's ``[friction]`` table of the fitted values."""

    def sign(self, v: NDArray[np.float64]) -> NDArray[np.float64]:
        """tanh(v / v_ε)."""
        return np.asarray(np.tanh(v / self.v_eps), float)


def _rates(segs: Sequence[SegmentData]) -> NDArray[np.float64]:
    return np.concatenate([np.abs(s.v) for s in segs])


def _levels(segs: Sequence[SegmentData]) -> float:
    y = np.concatenate([s.y for s in segs])
    return max(float(np.percentile(np.abs(y - np.median(y)), 90)), 1e-9)


class CoulombViscousFit(FrictionFitModel):
    """F_c± tanh(v/v_ε) + b± v (module docstring)."""

    name = "coulomb_viscous"
    levels = ("coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg")

    def regressor(self, seg: SegmentData, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """[tanh⁺, tanh⁻, v⁺, v⁻] (the magnitudes' columns)."""
        pos = seg.v >= 0.0
        th = self.sign(seg.v)
        return np.column_stack([th * pos, th * ~pos, seg.v * pos, seg.v * ~pos])

    def table(self, values: Mapping[str, float]) -> dict[str, Any]:
        """A ``coulomb_viscous`` table (negative levels clipped to zero)."""
        return {
            "model": "coulomb_viscous",
            **{k: max(values[k], 0.0) for k in self.levels},
            "v_eps": self.v_eps,
        }


class StribeckFit(FrictionFitModel):
    """[F_c + (F_s − F_c) exp(−|v/v_s|^δ)] tanh(v/v_ε) + F_v v (module docstring)."""

    name = "stribeck"
    levels = ("coulomb", "static", "viscous")
    nonlinear = ("v_stribeck", "delta")

    def start(self, segs: Sequence[SegmentData]) -> list[NDArray[np.float64]]:
        """v_s at a few quantiles of the logged speeds, δ = 2."""
        v = _rates(segs)
        quant = [max(float(np.percentile(v, p)), 2.0 * self.v_eps) for p in (10, 30, 60)]
        return [np.log([vs, 2.0]) for vs in quant]

    def bounds(self, segs: Sequence[SegmentData]) -> Pair:
        """v_s between v_ε / 2 and 10 × the fastest logged speed; δ in [0.3, 4]."""
        vmax = max(float(np.max(_rates(segs))), 10.0 * self.v_eps)
        return np.array([0.5 * self.v_eps, 0.3]), np.array([10.0 * vmax, 4.0])

    def regressor(self, seg: SegmentData, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """[tanh (1 − e), tanh e, v] with e = exp(−|v/v_s|^δ)."""
        vs, delta = theta
        e = np.exp(-(np.abs(seg.v / vs) ** delta))
        th = self.sign(seg.v)
        return np.column_stack([th * (1.0 - e), th * e, seg.v])

    def table(self, values: Mapping[str, float]) -> dict[str, Any]:
        """A ``stribeck`` table."""
        return {
            "model": "stribeck",
            "coulomb": max(values["coulomb"], 0.0),
            "static": max(values["static"], 0.0),
            "v_stribeck": values["v_stribeck"],
            "viscous": max(values["viscous"], 0.0),
            "delta": values["delta"],
            "v_eps": self.v_eps,
        }


class LuGreFit(FrictionFitModel):
    """LuGre's bristle force, its rate and the viscous term (module docstring)."""

    name = "lugre"
    levels = ("sigma1_over_sigma0", "sigma2")
    nonlinear = ("sigma0", "coulomb", "static", "v_stribeck")
    dynamic = True

    def start(self, segs: Sequence[SegmentData]) -> list[NDArray[np.float64]]:
        """σ0 from the level over a presliding span of a few v_ε, F_c = F_s / 1.2, v_s."""
        level = _levels(segs)
        v = _rates(segs)
        vs = max(float(np.percentile(v, 30)), 2.0 * self.v_eps)
        out = []
        for span in (1e-4, 1e-3):
            out.append(np.log([level / span, 0.8 * level, level, vs]))
        return out

    def bounds(self, segs: Sequence[SegmentData]) -> Pair:
        """σ0 within [level/1 rad, level/1e-7 rad]; levels within [1e-3, 10] × the data's."""
        level = _levels(segs)
        vmax = max(float(np.max(_rates(segs))), 10.0 * self.v_eps)
        lo = np.array([level, 1e-3 * level, 1e-3 * level, 0.5 * self.v_eps])
        hi = np.array([level / 1e-7, 10.0 * level, 10.0 * level, 10.0 * vmax])
        return lo, hi

    def regressor(self, seg: SegmentData, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """[ẇ, v]: the levels' columns (the bristle force w itself is :meth:`fixed`)."""
        dw = self.bristle(seg, theta)[1]
        return np.column_stack([dw, seg.v])

    def bristle(self, seg: SegmentData, theta: NDArray[np.float64]) -> Pair:
        """The bristle force and its rate at θ_n = (σ0, F_c, F_s, v_s)."""
        sigma0, fc, fs, vs = theta
        g = fc + (fs - fc) * np.exp(-((seg.v / vs) ** 2))
        return bristle_force(seg, sigma0, np.maximum(g, 1e-12))

    def fixed(self, seg: SegmentData, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """The part of τ_f with no level in front: w."""
        return self.bristle(seg, theta)[0]

    def table(self, values: Mapping[str, float]) -> dict[str, Any]:
        """A ``lugre`` table (σ1 = σ0 × the fitted ratio, clipped to ≥ 0)."""
        s0 = values["sigma0"]
        return {
            "model": "lugre",
            "sigma0": s0,
            "sigma1": max(values["sigma1_over_sigma0"], 0.0) * s0,
            "sigma2": max(values["sigma2"], 0.0),
            "coulomb": values["coulomb"],
            "static": values["static"],
            "v_stribeck": values["v_stribeck"],
            "delta": 2.0,
        }


class DahlFit(FrictionFitModel):
    """Dahl's bristle force and a viscous term (module docstring)."""

    name = "dahl"
    levels = ("viscous",)
    nonlinear = ("sigma0", "coulomb")
    dynamic = True

    def start(self, segs: Sequence[SegmentData]) -> list[NDArray[np.float64]]:
        """σ0 from a presliding span of 1e-4 or 1e-3 rad, F_c the data's level."""
        level = _levels(segs)
        return [np.log([level / span, level]) for span in (1e-4, 1e-3)]

    def bounds(self, segs: Sequence[SegmentData]) -> Pair:
        """σ0 within [level/1 rad, level/1e-7 rad], F_c within [1e-3, 10] × the level."""
        level = _levels(segs)
        return np.array([level, 1e-3 * level]), np.array([level / 1e-7, 10.0 * level])

    def regressor(self, seg: SegmentData, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """[v] beside the bristle force."""
        return seg.v[:, None]

    def fixed(self, seg: SegmentData, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """The bristle force w (g = F_c)."""
        sigma0, fc = theta
        return bristle_force(seg, sigma0, np.full(seg.v.size, fc))[0]

    def table(self, values: Mapping[str, float]) -> dict[str, Any]:
        """A ``lugre`` table with F_s = F_c and σ1 = 0: Dahl's model (module docstring)."""
        fc = values["coulomb"]
        return {
            "model": "lugre",
            "sigma0": values["sigma0"],
            "sigma1": 0.0,
            "sigma2": max(values["viscous"], 0.0),
            "coulomb": fc,
            "static": fc,
            "v_stribeck": 1.0,
            "delta": 2.0,
        }


#: The friction models ``fjmanip identify --friction --model`` fits, by name.
FRICTION_FIT_MODELS: dict[str, type[FrictionFitModel]] = {
    m.name: m for m in (CoulombViscousFit, StribeckFit, LuGreFit, DahlFit)
}


def fit_model(name: str, v_eps: float) -> FrictionFitModel:
    """The fit model of that name.

    Parameters
    ----------
    name : str
        A key of :data:`FRICTION_FIT_MODELS`.
    v_eps : float
        The sign's regularisation velocity, rad/s.

    Raises
    ------
    UnknownNameError
        For another name (the message lists the models).
    """
    if name not in FRICTION_FIT_MODELS:
        raise UnknownNameError("friction model (--model)", name, tuple(FRICTION_FIT_MODELS))
    return FRICTION_FIT_MODELS[name](v_eps)
