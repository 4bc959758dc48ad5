"""Identify a joint drive from logs: linear least squares, then the nonlinear elements.

The model is the reduced flexible-joint model (1)–(2) with the drive of
:mod:`fjmanip.motor`, joint by joint (each joint's spring, rotor and frictions enter its own
two equations only):

* motor side:  τ_i = J_i q̈_m,i + L_i + f_m,i(q̇_m,i)
* link side:   [M(q) q̈ + C(q, q̇) q̇ + g(q)]_i = L_i − f_i(q̇_i)   (Pinocchio's RNEA)
* torque sensor, when logged:  τ_J,i = L_i

with L_i = k_i s(δ_i; b_i) + d_i δ̇_i (δ = q_m − q, s the backlash's dead zone) and each
friction Coulomb + viscous with its own levels per direction, f(v) = F_c± tanh(v/v_ε) +
b± v (:class:`~fjmanip.motor.CoulombViscousFriction`, v_ε fixed). Everything but the
backlash is linear in the parameters: a weighted linear least squares gives them (each
group of equations weighted by the inverse of its residual's spread, from a first
unweighted pass), with standard errors from σ² (AᵀWA)⁻¹ — σ² inflated by 1/(2 f_c Δt), since
residuals low-passed at f_c are correlated over about 1/(2 f_c): K samples hold only
2 f_c K Δt independent ones — plus, in quadrature, a systematic part: the derivative
filter biases every estimate (the rates and accelerations it gives are not the true
ones), and no σ² shows that, so the fit is repeated at half and at twice the cut-off and
each estimate's largest change is added; and the condition number of the column-scaled
regressor.
With backlash (or any element of :mod:`fjmanip.identify.nonlinear`), the bounded
``scipy.optimize.least_squares`` there refines all of a joint's parameters and b from
that fit, with the covariance at the optimum. Parameters the
data cannot separate or determine — a rank-deficient scaled regressor, a pair correlated
too strongly, a standard error too large for the estimate, an estimate at its bound or
leaning on an undetermined one (the limits in :mod:`fjmanip.identify.regression`) — are
named in the report, with why, and not returned as numbers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..errors import ParameterError
from ..motor.friction import DEFAULT_V_EPS
from ..motor.layer import MotorLayer
from ..robot.link_model import LinkModel
from .links import check_elements, fit_with_links
from .log import DriveLog
from .regression import (
    JointFit,
    System,
    joint_system,
    judge,
    parameter_names,
)
from .signals import filtered_signals

__all__ = [
    "ELEMENTS",
    "GRAVITY_CORRELATION",
    "MIN_BLOCKS",
    "STUCK_FRACTION",
    "STUCK_LEVEL",
    "SYSTEMATIC_CUTOFFS",
    "Identification",
    "gravity_warnings",
    "identify",
    "residual_flags",
]

#: |correlation| of the link residual with g(q) that warns of gravity left out.
GRAVITY_CORRELATION = 0.5
#: The drive elements ``identify`` can fit, besides rotor inertia and stiffness (always).
ELEMENTS = ("damping", "friction", "motor_friction", "backlash")


@dataclass
class Identification:
    """The outcome of :func:`identify`: per joint estimates, and the report.

    Attributes
    ----------
    joints : list of JointFit
        One per joint, in the arm's order.
    elements : tuple of str
        The fitted elements.
    cutoff : float
        The derivative filter's cut-off, Hz.
    v_eps : float
        The friction's fixed regularisation velocity, rad/s.
    samples : int
        Samples used (after the filter's edges), over every log.
    sources : list of str
        The logs.
    links : JointFit or None
        With ``link_inertia``: the links' dynamic parameters (``<body>.<parameter>``).
    """

    joints: list[JointFit]
    elements: tuple[str, ...]
    cutoff: float
    v_eps: float
    samples: int
    sources: list[str]
    #: The links' inertial parameters, with ``link_inertia`` (else None).
    links: JointFit | None = None
    #: What the fit found suspicious but not fatal (e.g. a residual that follows g(q)).
    warnings: list[str] = field(default_factory=list)
    #: The gravity vector of the link model fitted with, (3,), m/s².
    gravity: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    #: The other cut-offs refitted at for the systematic errors, Hz.
    systematic_cutoffs: list[float] = field(default_factory=list)
    #: What the residual says the model cannot explain (:func:`residual_flags`).
    flags: dict[str, str] = field(default_factory=dict)

    @property
    def identified(self) -> bool:
        """Whether every drive parameter of every joint was identified.

        (The links' π, with ``link_inertia``, is reported apart: most of its single
        entries are never identifiable, only their base combinations.)
        """
        return all(not j.unidentifiable for j in self.joints) and not self.flags

    def unidentified(self) -> list[str]:
        """``joint.parameter`` for every parameter the data did not identify."""
        return [f"{j.joint}.{k}" for j in self.joints for k in j.unidentifiable]

    def value(self, joint: int, name: str) -> float:
        """An estimate, or an error naming why it is missing.

        Parameters
        ----------
        joint : int
            Joint index.
        name : str
            Parameter name (``stiffness``, ``rotor_inertia``, ...).
        """
        v = self.joints[joint].values.get(name)
        if v is None:
            raise ParameterError(
                f"{self.joints[joint].joint}.{name}", None,
                "identifiable from these logs (see the report: excite the joint more richly)",
            )  # fmt: skip
        return float(v)

    def motor_layer(self, gear_ratio: Any = 1.0) -> MotorLayer:
        """The identified drive as a motor layer (every parameter must be identified).

        Parameters
        ----------
        gear_ratio : array_like, optional
            N per joint, for the motor-side readings (the fit is link-side).
        """
        n = len(self.joints)
        missing = self.unidentified()
        if missing:
            raise ParameterError(
                "identification", missing,
                "identified: excite these joints more richly, or leave the element out of "
                "--model (a parameter the data shows as zero is not identified either)",
            )  # fmt: skip

        from ..motor.cards import stack_layers
        from .nonlinear import JointModel

        model = JointModel.of([e for e in self.elements if e != "link_inertia"], self.v_eps)
        layers = [model.layer({k: float(v) for k, v in j.values.items() if v is not None})
                  for j in self.joints]  # fmt: skip
        layer = layers[0] if n == 1 else stack_layers(layers, source="identified")
        return layer.replace(gear_ratio=gear_ratio, source="identified")

    def report(self) -> dict[str, Any]:
        """The report: estimates, standard errors, residuals, identifiability (JSON)."""
        links = None
        if self.links is not None:
            links = {"estimates": self.links.values, "standard_errors": self.links.stderr,
                     "unidentifiable": self.links.why}  # fmt: skip
        return {
            "links": links,
            "identified": self.identified,
            "gravity": self.gravity,
            "warnings": self.warnings,
            "flags": self.flags,
            "elements": list(self.elements),
            "cutoff_hz": self.cutoff,
            "systematic_cutoffs_hz": self.systematic_cutoffs,
            "friction_v_eps": self.v_eps,
            "samples": self.samples,
            "logs": self.sources,
            "joints": [
                {
                    "joint": j.joint,
                    "estimates": j.values,
                    "standard_errors": j.stderr,
                    "statistical_errors": j.statistical,
                    "systematic_errors": j.systematic,
                    "condition_number": j.condition_number,
                    "rank": j.rank,
                    "unidentifiable": j.why,
                    "correlated": [list(c) for c in j.correlated],
                    "residual_rms": j.residual_rms,
                }
                for j in self.joints
            ],
        }


def identify(
    logs: Sequence[DriveLog],
    link: LinkModel,
    elements: Sequence[str] = ("damping", "friction", "motor_friction"),
    *,
    cutoff: float = 20.0,
    v_eps: float = DEFAULT_V_EPS,
    systematic: bool = True,
) -> Identification:
    """Fit the drive of every joint to the logs (module docstring).

    Parameters
    ----------
    logs : sequence of DriveLog
        One or more logs of the arm (their columns matched to the arm's joints by name).
    link : LinkModel
        The arm (its URDF, through :func:`fjmanip.load_robot`): M, C, g by RNEA.
    elements : sequence of str, optional
        Besides rotor inertia and stiffness: any of :data:`ELEMENTS` and
        :data:`fjmanip.identify.nonlinear.NONLINEAR_ELEMENTS`.
    cutoff : float, optional
        The derivative filter's cut-off, Hz (:mod:`fjmanip.identify.signals`).
    v_eps : float, optional
        The friction models' regularisation velocity, rad/s (fixed, not fitted).
    systematic : bool, optional
        Refit at :data:`SYSTEMATIC_CUTOFFS` times the cut-off (those below the logs'
        Nyquist frequency) and add the largest change of each estimate to its standard
        error, in quadrature: the derivative filter's bias, which σ² (AᵀWA)⁻¹ does not
        hold (``JointFit.systematic``, ``JointFit.statistical``).

    Raises
    ------
    ParameterError
        For an unknown element, logs of other joints, or logs too short for the filter.
    """
    from .nonlinear import NONLINEAR_ELEMENTS

    known = (*ELEMENTS, *NONLINEAR_ELEMENTS, "link_inertia")
    bad = [e for e in elements if e not in known]
    if bad:
        import difflib

        close = [m for e in bad for m in difflib.get_close_matches(e, known, n=1)]
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        raise ParameterError("elements", bad, f"among {', '.join(known)} (--model){hint}")
    for pair in (("friction", "stribeck", "lugre"),
                 ("motor_friction", "motor_stribeck", "motor_lugre")):  # fmt: skip
        if sum(e in elements for e in pair) > 1:
            raise ParameterError("elements", list(elements), f"one of {', '.join(pair)} (--model)")
    if not logs:
        raise ParameterError("logs", [], "one drive log or more")
    joints = list(link.joint_names)
    parts = []
    for lg in logs:
        sel = lg.select(joints)
        parts.append(filtered_signals(sel.t, sel.q, sel.qm, sel.tau, sel.tauj, cutoff, v_eps))
    names = ("q", "dq", "ddq", "qm", "dqm", "ddqm", "tau", "friction", "motor_friction")
    cat = {k: np.concatenate([getattr(p, k) for p in parts]) for k in names}
    sensed = all(p.tauj is not None for p in parts)
    tauj = np.concatenate([p.tauj for p in parts if p.tauj is not None]) if sensed else None
    model, data = link.model, link.model.createData()
    rows = zip(cat["q"], cat["dq"], cat["ddq"], strict=True)
    link_torque = np.array([pin.rnea(model, data, q, dq, ddq) for q, dq, ddq in rows])

    fits: list[JointFit] = []
    linear_fits: list[JointFit] = []
    inflation = max(1.0, 1.0 / (2.0 * cutoff * min(lg.dt for lg in logs)))
    if "stribeck_exponent" in elements and not {"stribeck", "motor_stribeck"} & set(elements):
        raise ParameterError("elements", list(elements), "stribeck or motor_stribeck with "
                             "stribeck_exponent (--model)")  # fmt: skip
    # backlash too: one nonlinear fit for every element outside the linear regressor
    nonlinear = [e for e in elements if e in NONLINEAR_ELEMENTS or e == "backlash"]
    if "link_inertia" in elements:
        check_elements(elements, nonlinear)
        lin = tuple(e for e in elements if e != "link_inertia")
        joint_fits, links = fit_with_links(link, cat, tauj, lin, v_eps, inflation)
        out = Identification(joint_fits, tuple(elements), float(cutoff), float(v_eps),
                             int(cat["q"].shape[0]), [lg.source for lg in logs])  # fmt: skip
        out.links = links
        return out
    proxy = {"stribeck": "friction", "lugre": "friction", "motor_stribeck": "motor_friction",
             "motor_lugre": "motor_friction"}  # fmt: skip
    skip = {"three_slope", "hysteresis", "stribeck_exponent", "backlash"}
    linear = tuple(dict.fromkeys(proxy.get(e, e) for e in elements if e not in skip))
    for i, joint in enumerate(joints):
        sensor = None if tauj is None else tauj[:, i]
        fit = _fit_joint(i, joint, cat, link_torque[:, i], sensor, linear, v_eps, inflation)
        linear_fits.append(fit)
        if nonlinear:
            fit = _fit_nonlinear(i, fit, parts, cat, link_torque[:, i], sensor,
                                 tuple(elements), v_eps, inflation)  # fmt: skip
        fits.append(fit)
    samples = int(cat["q"].shape[0])
    sources = [lg.source for lg in logs]
    out = Identification(fits, tuple(elements), float(cutoff), float(v_eps), samples, sources)
    out.gravity = [float(x) for x in link.gravity]
    out.warnings = gravity_warnings(link, cat["q"], linear_fits)
    out.flags = residual_flags(linear_fits, fits, cat["dq"], [p.t for p in parts], v_eps)
    if systematic:
        nyquist = 0.5 / max(lg.dt for lg in logs)
        others = [f * cutoff for f in SYSTEMATIC_CUTOFFS if f * cutoff < 0.9 * nyquist]
        refits = [identify(logs, link, elements, cutoff=c, v_eps=v_eps, systematic=False)
                  for c in others]  # fmt: skip
        out.systematic_cutoffs = others
        for i, fit in enumerate(fits):
            _add_systematic(fit, [r.joints[i] for r in refits])
    return out


#: The cut-offs, as multiples of the fit's, whose refits give the systematic error.
SYSTEMATIC_CUTOFFS = (0.5, 2.0)
#: Fewest independent blocks of the link residual for trustworthy error bars.
MIN_BLOCKS = 10
#: Fraction of samples at rest above which a fit is checked for stick-slip.
STUCK_FRACTION = 0.05
#: A stuck joint's unexplained torque is of its break-away level's size: at least this share
#: of the fitted Coulomb level (a slow joint's noise-sized residual is no stick-slip).
STUCK_LEVEL = 0.25


def residual_flags(
    linear: Sequence[JointFit],
    fits: Sequence[JointFit],
    dq: NDArray[np.float64],
    stamps: Sequence[NDArray[np.float64]],
    v_eps: float,
) -> dict[str, str]:
    """What the link residual says the model cannot explain: stick-slip, a coloured residual.

    ``stick_slip``: a joint at rest (|q̇| < 2 v_ε) on more than :data:`STUCK_FRACTION` of
    the samples, with a residual there more than twice the moving samples' and more than
    :data:`STUCK_LEVEL` of the fitted Coulomb level (a stuck joint
    holds any torque below break-away; the Coulomb–viscous model cannot say which): its
    link friction levels are marked not identified. ``coloured``: fewer than
    :data:`MIN_BLOCKS` independent blocks of residual (blocks of five integrated correlation
    times): the error bars cannot be trusted. Either makes the fit unidentified (exit 3).

    Parameters
    ----------
    linear : sequence of JointFit
        The linear fits (their ``link_residual``).
    fits : sequence of JointFit
        The final fits, marked in place.
    dq : numpy.ndarray
        The filtered link rates the fit used, (K', n).
    stamps : sequence of numpy.ndarray
        Each log's stamps after the filter's edges (their lengths split the residual).
    v_eps : float
        The friction's regularisation, rad/s.
    """
    from .friction.fit import residual_statistics

    flags: dict[str, str] = {}
    for i, (lin, fit) in enumerate(zip(linear, fits, strict=True)):
        r = lin.link_residual
        if r is None or r.size != dq.shape[0] or np.std(r) == 0.0:
            continue
        _, stats = residual_statistics(r, stamps)
        if stats["blocks"] < MIN_BLOCKS:
            flags[f"{fit.joint}.coloured"] = (
                f"the link residual stays correlated for {stats['correlation_time_s']:.3g} s: "
                f"only {stats['blocks']} independent blocks, too few for an error bar"
            )
        rest = np.abs(dq[:, i]) < 2.0 * v_eps
        if np.mean(rest) > STUCK_FRACTION and np.any(~rest):
            r_rest = float(np.sqrt(np.mean(r[rest] ** 2)))
            r_move = float(np.sqrt(np.mean(r[~rest] ** 2)))
            coulomb = [abs(v) for k, v in lin.values.items() if "coulomb" in k and
                       k.startswith("link_") and v is not None]  # fmt: skip
            level = float(np.mean(coulomb)) if coulomb else 0.0
            if r_rest > 2.0 * r_move and r_rest > STUCK_LEVEL * level:
                why = (f"stick-slip: {100 * np.mean(rest):.0f} % of the samples at rest with a "
                       f"link residual of {r_rest:.3g} N·m there against {r_move:.3g} N·m "
                       "moving; the Coulomb-viscous levels cannot hold a stuck joint")  # fmt: skip
                flags[f"{fit.joint}.stick_slip"] = why
                for name in [k for k in fit.values if k.startswith("link_")]:
                    if name not in fit.why:
                        fit.why[name] = why
                        fit.unidentifiable.append(name)
    return flags


def _add_systematic(fit: JointFit, refits: Sequence[JointFit]) -> None:
    """Each estimate's largest change over the refits, added to its error in quadrature."""
    for name, value in fit.raw.items():
        moved = [abs(r.raw[name] - value) for r in refits if name in r.raw]
        sys_err = max(moved, default=0.0)
        fit.systematic[name] = sys_err
        stat = fit.stderr.get(name)
        fit.statistical[name] = stat
        if stat is not None:
            fit.stderr[name] = float(np.hypot(stat, sys_err))


def gravity_warnings(
    link: LinkModel, q: NDArray[np.float64], fits: Sequence[JointFit]
) -> list[str]:
    """Joints whose link-equation residual follows g(q) in a fit made without gravity.

    A log taken under gravity and fitted without it leaves g(q) in the link equation's
    residual (|ρ| > :data:`GRAVITY_CORRELATION` with a gravity-on copy of the arm's g_i(q)).

    Parameters
    ----------
    link : LinkModel
        The arm as fitted.
    q : numpy.ndarray
        The filtered angles the fit used, (K', n).
    fits : sequence of JointFit
        The linear fits (their ``link_residual``).
    """
    if np.any(link.gravity != 0.0):
        return []
    on = LinkModel(link.model, link.end_effector, True, link.name)
    g = np.array([on.gravity_torque(x) for x in q])
    out = []
    for i, fit in enumerate(fits):
        r = fit.link_residual
        if r is None or np.std(r) == 0 or np.std(g[:, i]) == 0:
            continue
        rho = float(np.corrcoef(r, g[:, i])[0, 1])
        if abs(rho) > GRAVITY_CORRELATION:
            out.append(f"{fit.joint}: the link equation's residual follows g(q) (correlation "
                       f"{rho:.2f}): the logs look taken under gravity; add --gravity")  # fmt: skip
    return out


def _fit_joint(
    i: int,
    joint: str,
    s: dict[str, NDArray[np.float64]],
    link_torque: NDArray[np.float64],
    tauj: NDArray[np.float64] | None,
    elements: tuple[str, ...],
    v_eps: float,
    inflation: float = 1.0,
) -> JointFit:
    """One joint: the weighted linear fit and its report."""
    names = parameter_names(elements)
    delta = s["qm"][:, i] - s["q"][:, i]

    def system(defl: NDArray[np.float64]) -> System:
        return joint_system(names, s, i, link_torque, tauj, v_eps, defl)

    rows, rhs = system(delta)
    theta = np.asarray(np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)[0], float)
    spread = [max(float(np.std(r @ theta - y)), 1e-12) for r, y in zip(rows, rhs, strict=True)]

    def weighted(sys: System) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        A = np.vstack([r / w for r, w in zip(sys[0], spread, strict=True)])
        return A, np.concatenate([y / w for y, w in zip(sys[1], spread, strict=True)])

    A, b = weighted((rows, rhs))
    theta = np.asarray(np.linalg.lstsq(A, b, rcond=None)[0], float)
    jac = A
    wres = weighted((rows, rhs))
    r = wres[0] @ theta - wres[1]
    groups = ["motor", "link", "sensor"][: len(rows)]
    rms = {g: float(np.sqrt(np.mean((rr @ theta - y) ** 2)))
           for g, rr, y in zip(groups, rows, rhs, strict=True)}  # fmt: skip
    fit = judge(joint, names, theta.tolist(), jac, r, rms, inflation)
    fit.link_residual = rows[1] @ theta - rhs[1]
    return fit


def _fit_nonlinear(
    i: int,
    linear: JointFit,
    parts: Sequence[Any],
    s: dict[str, NDArray[np.float64]],
    link_torque: NDArray[np.float64],
    tauj: NDArray[np.float64] | None,
    elements: tuple[str, ...],
    v_eps: float,
    inflation: float,
) -> JointFit:
    """All of a joint's parameters by bounded least squares from the linear fit."""
    from scipy.optimize import least_squares

    from .nonlinear import JointModel, initial_guesses

    model = JointModel.of(elements, v_eps)
    start = {k: v for k, v in linear.raw.items()}
    span = float(np.max(np.abs(link_torque))) or 1.0
    rates = {"motor": float(np.max(np.abs(s["dqm"][:, i]))), "link": float(np.max(np.abs(
        s["dq"][:, i])))}  # fmt: skip
    spread = [max(linear.residual_rms[g], 1e-12) for g in ("motor", "link")]
    if tauj is not None:
        spread.append(max(linear.residual_rms.get("sensor", 1e-12), 1e-12))

    def residual(x: NDArray[np.float64]) -> NDArray[np.float64]:
        motor, need, spring = model.predict(x, parts, i)
        out = [(motor - s["tau"][:, i]) / spread[0], (need - link_torque) / spread[1]]
        if tauj is not None:
            out.append((spring - tauj) / spread[2])
        return np.concatenate(out)

    fits = (
        least_squares(residual, x0, bounds=(model.lower, model.upper),
                      x_scale=np.maximum(np.abs(x0), 1e-9), method="trf", xtol=1e-12,
                      ftol=1e-12, gtol=1e-12, max_nfev=400)
        for x0 in initial_guesses(model, start, span, rates)
    )  # fmt: skip
    sol = min(fits, key=lambda f: f.cost)  # the best of a few starts (the first on a tie)
    r = np.asarray(sol.fun, float)
    m = len(spread)
    size = r.size // m
    groups = ["motor", "link", "sensor"][:m]
    rms = {g: float(np.sqrt(np.mean((r[k * size : (k + 1) * size] * spread[k]) ** 2)))
           for k, g in enumerate(groups)}  # fmt: skip
    at_bound = [name for name, x, lo, hi in zip(model.names, sol.x, model.lower, model.upper,
                strict=True) if (np.isfinite(hi) and x >= hi * (1 - 1e-6)) or
                (lo > 0 and x <= lo * (1 + 1e-6))]  # fmt: skip
    return judge(linear.joint, model.names, sol.x.tolist(), np.asarray(sol.jac, float), r, rms,
                  inflation, at_bound)  # fmt: skip
