r"""Fit friction models to torque-sensor logs: variable projection, honest error bars, flags.

For each joint and model the friction torque is explained as

    τ_f = f_model(v, t; θ_n, c) + o + Σ_k [a_k cos(k ω q) + b_k sin(k ω q)] + c_L |τ_J| tanh(v/v_ε)

with o the torque sensor's constant offset (always fitted), the position harmonics of
order ``harmonics`` (ω = 2π / ``position_period``: cogging, gear ripple and the rigid
model's residual are periodic in q) and, with ``load``, a Coulomb level growing with the
joint's rigid-body torque τ_J (a strain-wave gear's load-dependent friction). Every term
but the model's nonlinear parameters θ_n is linear: at each θ_n the levels follow by
linear least squares (variable projection, Golub and Pereyra 1973), and θ_n is searched
in log space by ``scipy.optimize.least_squares`` within bounds from the data, from a few
starts.

**Standard errors.** A real log's residual is coloured (its correlation time runs to
seconds), so σ² (JᵀJ)⁻¹ would understate the spread many times over. The covariance is
the sandwich (JᵀJ)⁻¹ S (JᵀJ)⁻¹ with S the batch-means estimate of the score's long-run
covariance (Newey and West 1987; blocks of five integrated correlation times of the
residual, within segments). Two choices bias the estimates beyond that and are added as
a systematic part (``systematic_errors``, combined in quadrature into
``standard_errors``): the derivative filter, when the rates are computed from q (the
largest change of each estimate refitted at half and at twice the cut-off), and the
sign's regularisation v_ε, for the models that use it (refitted at
:data:`V_EPS_FACTORS` times v_ε).

**Flags** (a fit the model cannot explain, reported and turned into exit 3 by the
command): ``stick_slip`` — a static model (Coulomb–viscous, Stribeck) on a log that
spends more than :data:`STUCK_FRACTION` of its samples below 2 v_ε with a residual there
more than twice the moving samples' (presliding and sticking need LuGre or Dahl);
``coloured`` — fewer than :data:`MIN_BLOCKS` independent blocks of residual, so no error
bar can be trusted; ``at_bound`` — a nonlinear parameter at its search bound;
``undetermined`` — a model parameter whose standard error exceeds its magnitude (a
level the bound holds at zero is listed under ``residual["at_zero"]`` instead: the data
show none of it);
``gravity`` — a residual that correlates with g(q) (\|ρ\| > :data:`GRAVITY_CORRELATION`)
on a log fitted without ``--gravity``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...errors import ParameterError
from .models import FrictionFitModel, SegmentData

__all__ = [
    "GRAVITY_CORRELATION",
    "MIN_BLOCKS",
    "STUCK_FRACTION",
    "V_EPS_FACTORS",
    "Extras",
    "ModelFit",
    "fit_segments",
    "plain_fit_rms",
    "predict",
    "residual_statistics",
    "validation_rms",
]

#: Fraction of samples at rest above which a static model's fit is checked for stick-slip.
STUCK_FRACTION = 0.05
#: Fewest independent residual blocks for trustworthy standard errors.
MIN_BLOCKS = 10
#: |correlation| of the residual with g(q) that flags a fit made without gravity.
GRAVITY_CORRELATION = 0.5
#: The regularisation v_ε is a choice: the levels are refitted at these multiples of it.
V_EPS_FACTORS = (0.5, 2.0)


@dataclass(frozen=True)
class Extras:
    """The linear terms beside the model (module docstring).

    Attributes
    ----------
    harmonics : int
        Order of the position Fourier series (0: none).
    position_period : float or None
        Its base period in q, rad; ``None``: twice the span of q over the fitted logs
        (:meth:`resolved`), a basis as well conditioned over the data as a cosine
        transform's and smooth where the data end (a cogging or ripple period, such as
        2π / gear ratio, is given explicitly).
    position_origin : float
        The angle the harmonics are phased from, rad (the smallest q fitted, by
        :meth:`resolved`).
    load : bool
        Fit the load-dependent Coulomb term c_L |τ_J| tanh(v/v_ε).
    """

    harmonics: int = 0
    position_period: float | None = None
    position_origin: float = 0.0
    load: bool = False

    def __post_init__(self) -> None:
        if (
            isinstance(self.harmonics, bool)
            or int(self.harmonics) != self.harmonics
            or (self.harmonics < 0)
        ):
            raise ParameterError("harmonics", self.harmonics, "an integer >= 0 (--harmonics)")
        if self.position_period is not None and not (
            np.isfinite(self.position_period) and self.position_period > 0
        ):
            raise ParameterError(
                "position_period", self.position_period, "finite and > 0, rad (--position-period)"
            )

    def resolved(self, segs: Sequence[SegmentData]) -> Extras:
        """These extras with the period and origin fixed from the data (class docstring)."""
        q = np.concatenate([s.q for s in segs])
        lo, span = float(np.min(q)), float(np.ptp(q))
        period = self.position_period
        if period is None:
            period = 2.0 * span if span > 0 else 2.0 * np.pi
        return Extras(self.harmonics, float(period), lo, self.load)

    def names(self) -> list[str]:
        """The extra parameters' names."""
        out = ["offset"]
        for k in range(1, self.harmonics + 1):
            out += [f"cos{k}", f"sin{k}"]
        return out + (["load_coulomb"] if self.load else [])

    def lower(self) -> list[float]:
        """Lower bounds of the extra parameters (the load's Coulomb level is ≥ 0)."""
        return [-np.inf] * (1 + 2 * self.harmonics) + ([0.0] if self.load else [])

    def columns(self, seg: SegmentData, sign: NDArray[np.float64]) -> NDArray[np.float64]:
        """(K, len(names())) columns of one segment."""
        cols = [np.ones(seg.t.size)]
        if self.harmonics:
            w = 2.0 * np.pi / (self.position_period or 2.0 * np.pi)
            x = seg.q - self.position_origin
            for k in range(1, self.harmonics + 1):
                cols += [np.cos(k * w * x), np.sin(k * w * x)]
        if self.load:
            if seg.load is None:
                raise ParameterError(
                    "load",
                    True,
                    "the joint's rigid-body torque: tauj_ columns and --robot (--load)",
                )
            cols.append(np.abs(seg.load) * sign)
        return np.column_stack(cols)


@dataclass
class ModelFit:
    """One joint's fit of one model.

    Attributes
    ----------
    joint, model : str
        The joint and the model's name.
    parameters : dict
        Every fitted value (model parameters, then the extras), natural units.
    standard_errors : dict
        Their standard errors (statistical and systematic in quadrature).
    statistical_errors, systematic_errors : dict
        The two parts (systematic: the derivative filter's, when rates were computed).
    rms : float
        The fit's residual RMS on its own logs, N·m.
    validation_rms : dict
        Residual RMS per held-out log (keyed by file name), N·m, the sensor's offset
        re-zeroed on that log (:func:`validation_rms`).
    validation_rms_fitted_offset : dict
        The same with the fitted offset carried over.
    flags : dict
        Flag name → why (module docstring); empty when the model explains the data.
    residual : dict
        Lag-one autocorrelation, correlation time (s), independent blocks, rest fraction.
    v_eps : float
        The sign regularisation used, rad/s.
    """

    joint: str
    model: str
    parameters: dict[str, float]
    standard_errors: dict[str, float]
    statistical_errors: dict[str, float]
    systematic_errors: dict[str, float]
    rms: float
    v_eps: float
    validation_rms: dict[str, float] = field(default_factory=dict)
    validation_rms_fitted_offset: dict[str, float] = field(default_factory=dict)
    flags: dict[str, str] = field(default_factory=dict)
    residual: dict[str, Any] = field(default_factory=dict)
    extras: Extras = field(default_factory=Extras)
    theta: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    levels: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))

    def report(self) -> dict[str, Any]:
        """The JSON entry of ``report.json``."""
        return {
            "parameters": self.parameters,
            "standard_errors": self.standard_errors,
            "statistical_errors": self.statistical_errors,
            "systematic_errors": self.systematic_errors,
            "rms": self.rms,
            "validation_rms": self.validation_rms,
            "flags": self.flags,
            "residual": self.residual,
            "v_eps": self.v_eps,
        }


def _design(
    model: FrictionFitModel, extras: Extras, segs: Sequence[SegmentData], theta: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stacked regressor Φ (model levels, then extras) and the fixed part f, over segments."""
    phis, fixed = [], []
    for s in segs:
        phi = model.regressor(s, theta)
        phis.append(np.hstack([phi, extras.columns(s, model.sign(s.v))]))
        f = model.fixed(s, theta)
        fixed.append(np.zeros(s.t.size) if f is None else f)
    return np.vstack(phis), np.concatenate(fixed)


def predict(
    model: FrictionFitModel,
    extras: Extras,
    segs: Sequence[SegmentData],
    theta: NDArray[np.float64],
    levels: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The fitted friction torque over the segments, (ΣK,), N·m.

    Parameters
    ----------
    model, extras
        The model and its extra terms.
    segs : sequence of SegmentData
        The data.
    theta, levels : numpy.ndarray
        The nonlinear parameters (natural units) and the linear ones (model, extras).
    """
    phi, f = _design(model, extras, segs, theta)
    return np.asarray(phi @ levels + f, float)


def _project(
    model: FrictionFitModel,
    extras: Extras,
    segs: Sequence[SegmentData],
    theta: NDArray[np.float64],
    y: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The levels at θ_n (bounded linear least squares: physical levels ≥ 0) and the residual."""
    from scipy.optimize import lsq_linear

    phi, f = _design(model, extras, segs, theta)
    scale = np.maximum(np.sqrt(np.mean(phi * phi, axis=0)), 1e-300)
    lower = np.array([*model.lower(), *extras.lower()])
    a = phi / scale
    c = np.linalg.lstsq(a, y - f, rcond=None)[0]
    if np.any(c < lower):
        sol = lsq_linear(a, y - f, bounds=(lower, np.inf), method="bvls")
        c = sol.x
    c = c / scale
    return c, phi @ c + f - y


def residual_statistics(
    r: NDArray[np.float64], stamps: Sequence[NDArray[np.float64]]
) -> tuple[int, dict[str, Any]]:
    """The block length (samples) for the error bars and the residual's statistics.

    Parameters
    ----------
    r : numpy.ndarray
        Residual over the segments, (ΣK,).
    stamps : sequence of numpy.ndarray
        Each gap-free stretch's stamps, s (the residual is split by their lengths).
    """
    rho_sum, lag1, pieces, start = [], [], [], 0
    for t in stamps:
        x = r[start : start + t.size] - np.mean(r[start : start + t.size])
        start += t.size
        n = x.size
        var = float(x @ x)
        if n < 8 or var == 0.0:
            continue
        m = 1 << int(np.ceil(np.log2(2 * n)))
        spec = np.fft.rfft(x, m)
        acf = np.fft.irfft(spec * np.conj(spec), m)[: n // 2] / var
        neg = np.flatnonzero(acf[1:] <= 0.0)
        stop = int(neg[0]) + 1 if neg.size else acf.size
        rho_sum.append(1.0 + 2.0 * float(np.sum(acf[1:stop])))
        lag1.append(float(acf[1]))
        pieces.append(n)
    tau = float(np.average(rho_sum, weights=pieces)) if pieces else 1.0
    period = float(np.median(np.concatenate([np.diff(t) for t in stamps])))
    block = max(1, int(np.ceil(5.0 * tau)))
    blocks = int(sum(t.size // block for t in stamps))
    return block, {
        "lag1_autocorrelation": float(np.average(lag1, weights=pieces)) if pieces else 0.0,
        "correlation_time_s": 0.5 * tau * period,
        "integrated_correlation_samples": tau,
        "blocks": blocks,
    }


def _covariance(
    jac: NDArray[np.float64], r: NDArray[np.float64], segs: Sequence[SegmentData], block: int
) -> NDArray[np.float64]:
    """The batch-means sandwich (JᵀJ)⁻¹ S (JᵀJ)⁻¹ (module docstring)."""
    scale = np.maximum(np.sqrt(np.sum(jac * jac, axis=0)), 1e-300)
    js = jac / scale
    bread = np.linalg.pinv(js.T @ js)
    score = js * r[:, None]
    sums, start = [], 0
    for s in segs:
        g = score[start : start + s.t.size]
        start += s.t.size
        nb = g.shape[0] // block
        if nb == 0:
            sums.append(g.sum(axis=0))
            continue
        used = g[: nb * block].reshape(nb, block, -1).sum(axis=1)
        sums.extend(used)
        if g.shape[0] > nb * block:
            sums.append(g[nb * block :].sum(axis=0))
    G = np.array(sums)
    meat = G.T @ G
    cov = bread @ meat @ bread
    return np.asarray(cov / np.outer(scale, scale), float)


def _jacobian(
    model: FrictionFitModel,
    extras: Extras,
    segs: Sequence[SegmentData],
    theta: NDArray[np.float64],
    levels: NDArray[np.float64],
) -> NDArray[np.float64]:
    """∂τ_f/∂[θ_n, levels]: the regressor exactly, θ_n by central differences."""
    phi, _ = _design(model, extras, segs, theta)
    cols = []
    for i in range(theta.size):
        h = 1e-5 * max(abs(theta[i]), 1e-12)
        up, dn = theta.copy(), theta.copy()
        up[i] += h
        dn[i] -= h
        cols.append(
            (predict(model, extras, segs, up, levels) - predict(model, extras, segs, dn, levels))
            / (2.0 * h)
        )
    return np.column_stack([*cols, phi]) if cols else phi


def _search(
    model: FrictionFitModel, extras: Extras, segs: Sequence[SegmentData], y: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], list[str]]:
    """θ_n by bounded least squares from a few starts; the levels and residual at it."""
    if not model.nonlinear:
        c, r = _project(model, extras, segs, np.zeros(0), y)
        return np.zeros(0), c, r, []
    from scipy.optimize import least_squares

    lo, hi = model.bounds(segs)
    llo, lhi = np.log(lo), np.log(hi)

    def resid(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return _project(model, extras, segs, np.exp(x), y)[1]

    best = None
    for x0 in model.start(segs):
        x0 = np.clip(x0, llo + 1e-9, lhi - 1e-9)
        sol = least_squares(
            resid,
            x0,
            bounds=(llo, lhi),
            method="trf",
            x_scale=1.0,
            diff_step=1e-4,
            xtol=1e-10,
            ftol=1e-10,
            max_nfev=200,
        )
        if best is None or sol.cost < best.cost:
            best = sol
    assert best is not None
    theta = np.exp(best.x)
    c, r = _project(model, extras, segs, theta, y)
    span = lhi - llo
    at = [
        n
        for n, x, a, b, w in zip(model.nonlinear, best.x, llo, lhi, span, strict=True)
        if min(x - a, b - x) < 1e-3 * w
    ]
    return theta, c, r, at


def fit_segments(
    joint: str,
    model: FrictionFitModel,
    extras: Extras,
    segs: Sequence[SegmentData],
    *,
    refit: Sequence[Sequence[SegmentData]] = (),
    gravity: NDArray[np.float64] | None = None,
    v_eps_factors: Sequence[float] = V_EPS_FACTORS,
) -> ModelFit:
    """Fit one model to one joint's segments (module docstring).

    Parameters
    ----------
    joint : str
        The joint's name.
    model : FrictionFitModel
        The model.
    extras : Extras
        The linear terms beside it.
    segs : sequence of SegmentData
        The joint's data, every log's segments.
    refit : sequence of sequence of SegmentData, optional
        The same data with rates at other cut-offs: their estimates' spread is part of
        the systematic error.
    v_eps_factors : sequence of float, optional
        A model that uses the regularised sign (a static one, or any with ``load``) is
        refitted with v_ε scaled by each: that spread is the other part.
    gravity : numpy.ndarray, optional
        g_i(q) along the data, (ΣK,), when the log was fitted without gravity: a residual
        correlated with it is flagged.
    """
    extras = extras.resolved(segs)
    y = np.concatenate([s.y for s in segs])
    theta, c, r, at = _search(model, extras, segs, y)
    names = [*model.nonlinear, *model.levels, *extras.names()]
    values = np.concatenate([theta, c])
    block, stats = residual_statistics(r, [s.t for s in segs])
    jac = _jacobian(model, extras, segs, theta, c)
    cov = _covariance(jac, r, segs, block)
    stat = np.sqrt(np.maximum(np.diag(cov), 0.0))
    sys_err = np.zeros_like(stat)
    others: list[tuple[FrictionFitModel, Sequence[SegmentData]]] = [(model, a) for a in refit]
    if not model.dynamic or extras.load:
        others += [(type(model)(f * model.v_eps), segs) for f in v_eps_factors]
    for other, alt in others:
        ya = np.concatenate([s.y for s in alt])
        ta, ca, _, _ = _search(other, extras, alt, ya)
        sys_err = np.maximum(sys_err, np.abs(np.concatenate([ta, ca]) - values))
    total = np.hypot(stat, sys_err)
    flags: dict[str, str] = {}
    v = np.concatenate([s.v for s in segs])
    rest = np.abs(v) < 2.0 * model.v_eps
    stats["rest_fraction"] = float(np.mean(rest))
    if not model.dynamic and np.mean(rest) > STUCK_FRACTION and np.any(~rest):
        r_rest = float(np.sqrt(np.mean(r[rest] ** 2)))
        r_move = float(np.sqrt(np.mean(r[~rest] ** 2)))
        if r_rest > 2.0 * r_move:
            flags["stick_slip"] = (
                f"{100 * np.mean(rest):.0f} % of the samples are at rest (|v| < "
                f"{2 * model.v_eps:.3g} rad/s) with a residual of {r_rest:.3g} N·m there against "
                f"{r_move:.3g} N·m moving: a static model cannot hold a joint stuck; fit lugre "
                "or dahl"
            )
    if stats["blocks"] < MIN_BLOCKS:
        flags["coloured"] = (
            f"the residual stays correlated for {stats['correlation_time_s']:.3g} s: only "
            f"{stats['blocks']} independent blocks, too few for an error bar (a longer log, "
            "or a model that explains more)"
        )
    if at:
        flags["at_bound"] = f"{', '.join(at)} at the search bound: the data do not fix it"
    physical = [*model.nonlinear, *model.levels]
    zero = [n for n, x in zip(model.levels, c, strict=False) if x == 0.0]
    stats["at_zero"] = zero
    loose = [
        n
        for n, x, e in zip(names, values, total, strict=True)
        if n in physical and n not in zero and e > abs(x)
    ]
    if loose:
        flags["undetermined"] = (
            f"{', '.join(loose)}: standard error above the estimate (the log does not excite it)"
        )
    if gravity is not None and np.std(gravity) > 0 and np.std(r) > 0:
        rho = float(np.corrcoef(r, gravity)[0, 1])
        stats["gravity_correlation"] = rho
        if abs(rho) > GRAVITY_CORRELATION:
            flags["gravity"] = (
                f"the residual correlates with g(q) (ρ = {rho:.2f}): the "
                "log was taken under gravity; add --gravity"
            )
    return ModelFit(
        joint,
        model.name,
        dict(zip(names, values.tolist(), strict=True)),
        dict(zip(names, total.tolist(), strict=True)),
        dict(zip(names, stat.tolist(), strict=True)),
        dict(zip(names, sys_err.tolist(), strict=True)),
        float(np.sqrt(np.mean(r * r))),
        model.v_eps,
        flags=flags,
        residual=stats,
        extras=extras,
        theta=theta,
        levels=c,
    )


def validation_rms(
    fit: ModelFit, model: FrictionFitModel, segs: Sequence[SegmentData]
) -> tuple[float, float]:
    """The fitted model's residual RMS on a held-out log, N·m: re-zeroed and as fitted.

    A torque sensor's offset is a property of the run (it drifts with temperature and is
    zeroed at start-up), not of the friction, and the card leaves it out; so the first
    figure re-estimates it on the held-out log (the residual's mean: one constant) and
    carries every other term over. The second carries the fitted offset over as well.

    Parameters
    ----------
    fit : ModelFit
        The fit.
    model : FrictionFitModel
        Its model (same v_ε).
    segs : sequence of SegmentData
        The held-out log's segments of that joint.
    """
    y = np.concatenate([s.y for s in segs])
    r = predict(model, fit.extras, segs, fit.theta, fit.levels) - y
    return float(np.std(r)), float(np.sqrt(np.mean(r * r)))


def plain_fit_rms(
    model: FrictionFitModel,
    fit_segs: Sequence[SegmentData],
    checks: Sequence[Sequence[SegmentData]] = (),
) -> tuple[float, list[tuple[float, float]]]:
    """A plain least-squares fit of the model alone (no offset, no extras): its RMS.

    The classical fit a model class is compared with: fitted once to ``fit_segs``.

    Parameters
    ----------
    model : FrictionFitModel
        The model.
    fit_segs : sequence of SegmentData
        The data fitted to.
    checks : sequence of sequence of SegmentData, optional
        Held-out data, one entry per log.

    Returns
    -------
    rms : float
        On the fitted data, N·m.
    check_rms : list of (float, float)
        On each held-out log, N·m: re-zeroed (its mean residual removed, as
        :func:`validation_rms` does) and as fitted.
    """
    extras = _NoExtras()
    y = np.concatenate([s.y for s in fit_segs])
    theta, c, r, _ = _search(model, extras, fit_segs, y)  # type: ignore[arg-type]
    out = []
    for check in checks:
        yc = np.concatenate([s.y for s in check])
        pc = predict(model, extras, check, theta, c)  # type: ignore[arg-type]
        out.append((float(np.std(pc - yc)), float(np.sqrt(np.mean((pc - yc) ** 2)))))
    return float(np.sqrt(np.mean(r * r))), out


class _NoExtras:
    """No extra terms at all (not even the offset): the classical fits."""

    harmonics = 0
    load = False

    def names(self) -> list[str]:
        return []

    def columns(self, seg: SegmentData, sign: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.zeros((seg.t.size, 0))

    def lower(self) -> list[float]:
        return []
