"""Gains for DSAC and DMSAC on any arm, from the nominal model (the paper's design logic).

The composite laws (23), (24) work in two time scales (Sec. IV): the fast term
τ_f = K_v(q̇ − q̇_m) (19) damps the boundary layer (16), and the slow adaptive term
J_yᵀ u acts on the quasi-steady-state model (13)–(14) of effective inertia
Λ = (J_y H⁻¹ J_yᵀ)⁻¹ (H = M + J_m). :func:`predict_gains` sizes every gain from those
two models, per axis:

1. **K_v** for a boundary-layer damping ratio ``zeta_fast`` (0.7),
   K_v,i = 2 ζ_f √(k_i J_m,i), capped at ``kv_sample_share`` J_m,i / dt so that the
   sampled (zero-order-hold) fast loop stays stable, then checked with
   :func:`~fjmanip.analysis.boundary_layer` at the control period (halved until stable).
2. **The slow loop's bandwidth** κ (1/s): with u = K_e e_y and y = α x + ẋ the axis
   behaves as Λ ẍ + K_e ẋ + K_e α x = K_e y_m, whose fast pole is −K_e/Λ. It must stay
   ``separation`` (4) times below the slowest boundary-layer mode ω_f (time-scale
   separation, ε small) and ``sample_separation`` (20) times below π/dt:
   κ = min(ω_f / 4, (π/dt) / 20); the target gain is K*_a = κ Λ_aa.
3. **Adaptation rates** sized to the error level e_ref,a the design expects: a share
   ``error_share`` (5 %) of the axis' commanded output excursion (y_d = α x_rd + ẋ_rd).
   The proportional part reaches ``proportional_share`` (¼) of K* at e_ref
   (Γ_Pe = ¼ K*/e_ref²); the integral part reaches K* in ``adaptation_time`` (1 s) at
   e_ref and is held there by the leakage (Γ_Ie = σ_e K*/e_ref², σ_e = 1/T_a, eq. (52)).
4. **DSAC's feedforward** K_x x_m + K_u u_m adapts with Γ_x,j = Γ_u,j = Γ_e e_ref² /
   (4 s_j²) (P and I alike), s_j the scale of the regressor entry j (its largest
   magnitude along the commanded path), so at the error e_ref the four feedforward
   terms of an axis together grow as fast as its feedback; leakage
   ``sigma_feedforward`` (0.5 1/s).

The predicted margins (ε, boundary-layer damping, the fastest plant mode against π/dt)
come with the gains in :class:`GainDesign`; :func:`fjmanip.design.design_gains` then
verifies them in closed loop on the nominal plant.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..analysis.frozen_loop import frozen_gain_loop
from ..analysis.stability import boundary_layer
from ..controllers.gains import DMSACGains, DSACGains
from ..controllers.tuning import effective_inertia, output_mobility
from ..errors import ParameterError
from ..loop.ideal_model import IdealModel
from ..loop.trajectories import Trajectory
from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from ..plant.linearization import fastest_mode, fastest_oscillation
from .decoupled import DecoupledOutput, MappedTrajectory, decoupling, mobility_spread

__all__ = [
    "DesignRules",
    "GainDesign",
    "Law",
    "coupled_errors",
    "predict_gains",
    "predicted_errors",
    "slow_loop",
    "unit_group_floor",
]

Law = Literal["dsac", "dmsac"]

#: Feedforward regressor entries per axis (x_rm, ẋ_rm, x_rd, ẋ_rd): their rates share
#: the feedback's growth among them.
_FEEDFORWARD_TERMS = 4.0


@dataclass(frozen=True)
class DesignRules:
    """The constants of the design rule (module docstring), the same for every arm.

    Attributes
    ----------
    zeta_fast : float
        Target damping ratio of each rotor–spring oscillator.
    kv_sample_share : float
        K_v,i ≤ kv_sample_share · J_m,i / dt.
    separation : float
        κ ≤ ω_f / separation, ω_f the slowest boundary-layer mode.
    sample_separation : float
        κ ≤ (π/dt) / sample_separation.
    proportional_share : float
        K_Pe = proportional_share · K* at e = e_ref.
    adaptation_time : float
        T_a, s: K_Ie reaches K* in T_a at e_ref; σ_e = 1 / T_a.
    sigma_feedforward : float
        Leakage of DSAC's feedforward gains, 1/s.
    decouple : bool
        Make the laws act on decoupled axes y' = T y (:mod:`fjmanip.design.decoupled`);
        ``False`` keeps the paper's axes.
    mobility_band : float
        Along the path the decoupled mobility T CB(q) Tᵀ must keep its eigenvalues within
        [1/band, band]: the demo path is shrunk until it does, a given path is flagged.
    """

    zeta_fast: float = 0.7
    kv_sample_share: float = 0.5
    separation: float = 8.0
    sample_separation: float = 20.0
    proportional_share: float = 0.25
    adaptation_time: float = 1.0
    sigma_feedforward: float = 0.5
    decouple: bool = True
    mobility_band: float = 2.0

    def __post_init__(self) -> None:
        for name, v in self.__dict__.items():
            if isinstance(v, bool):
                continue
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(name, v, "finite and > 0")
        if self.mobility_band <= 1.0:
            raise ParameterError("mobility_band", self.mobility_band, "> 1")


@dataclass(frozen=True)
class GainDesign:
    """Designed gains with what they were built from and the margins they predict.

    Attributes
    ----------
    law : {"dsac", "dmsac"}
        The control law.
    gains : DSACGains or DMSACGains
        The gains.
    predicted : dict
        ``kappa_1_s`` (slow-loop bandwidth κ), ``target_gain`` (K*, per axis),
        ``effective_inertia`` (Λ_aa), ``error_reference`` (e_ref), ``epsilon`` (ideal-model
        bandwidth / slowest boundary-layer mode), ``boundary_layer_damping`` (smallest
        damping ratio of the closed boundary layer), ``boundary_layer_slowest_rad_s``
        (ω_f), ``fastest_mode_rad_s`` (the plant's, at the start), ``nyquist_rad_s``
        (π/dt), ``sampled_radius`` (spectral radius of the sampled fast loop, < 1).
    rules : DesignRules
        The constants used.
    refinement : list of dict
        The closed-loop verification steps (:func:`fjmanip.design.design_gains`).
    output_transform : numpy.ndarray or None
        T (m × m) of the decoupled axes the gains are for (``None``: the output's own).
    """

    law: Law
    gains: DSACGains | DMSACGains
    predicted: dict[str, Any]
    rules: DesignRules
    refinement: list[dict[str, Any]] = field(default_factory=list)
    output_transform: NDArray[np.float64] | None = None

    def with_refinement(self, steps: list[dict[str, Any]]) -> GainDesign:
        """A copy carrying the refinement steps."""
        return replace(self, refinement=list(steps))

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form (law, gains, predictions, rules, refinement)."""
        return {
            "law": self.law,
            "gains": self.gains.to_dict(),
            "predicted": {
                k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v)
                for k, v in self.predicted.items()
            },
            "rules": dict(self.rules.__dict__),
            "refinement": self.refinement,
            "output_transform": None
            if self.output_transform is None
            else self.output_transform.tolist(),
        }


def _fast_damping(
    plant: FlexibleJointPlant, q0: NDArray[np.float64], dt: float, omega: float, r: DesignRules
) -> tuple[NDArray[np.float64], Any, str | None]:
    """K_v by rule 1, halved until the sampled boundary layer is stable.

    A mode beyond π/dt cannot be damped by a term sampled at dt; if no K_v makes the
    sampled loop strictly stable, the one that leaves it closest to marginal (spectral
    radius ≤ 1 + 1e-9, the fast modes left to the plant's own damping) is kept and
    flagged; beyond that the design is refused.
    """
    k = plant.motor.stiffness.tangent_stiffness(np.zeros(plant.n))
    jm = plant.motor.rotor_inertia
    kv = np.minimum(2.0 * r.zeta_fast * np.sqrt(k * jm), r.kv_sample_share * jm / dt)
    best: tuple[float, NDArray[np.float64], Any] | None = None
    for _ in range(20):
        report = boundary_layer(plant, q0, kv, omega_slow=omega, dt=dt)
        if report.stable:
            return kv, report, None
        radius = float(report.sampled_spectral_radius or np.inf)
        if report.continuous_stable and (best is None or radius < best[0]):
            best = (radius, kv.copy(), report)
        kv = 0.5 * kv
    if best is not None and best[0] <= 1.0 + 1e-9:
        return (
            best[1],
            best[2],
            (
                f"the fast term (19) sampled at dt = {dt:g} s cannot damp the boundary layer "
                f"(spectral radius {best[0]:.10g} at best): K_v kept small, the fastest modes "
                "are left undamped; raise the control rate"
            ),
        )
    fastest = report.fastest_mode
    beyond = (
        f"; its fastest mode, {fastest:.4g} rad/s, is beyond pi/dt = {np.pi / dt:.4g} rad/s"
        if fastest > np.pi / dt
        else ""
    )
    raise ParameterError(
        "plant",
        plant.link.name,
        f"a boundary layer the fast term (19) can stabilise at dt = {dt:g} s (no K_v found: "
        f"sampled spectral radius {report.sampled_spectral_radius:.6g} at K_v down to "
        f"{kv.max():.3g}{beyond}): raise the control rate, or soften the springs or add "
        "rotor inertia",
    )


def _slow_coupling(
    plant: FlexibleJointPlant, output: Output, q: NDArray[np.float64], lam: NDArray[np.float64]
) -> float:
    """λ_max(J_y H⁻¹ J_yᵀ diag Λ) ≥ 1: how much the axes' coupling speeds the slow loop up.

    With K_e = κ diag Λ the slow loop's fast poles are κ times the eigenvalues of
    CB diag Λ (CB = J_y H⁻¹ J_yᵀ, eq. (31a)), whose diagonal is 1; the largest can reach m
    on a strongly coupled arm, so K* is divided by it.
    """
    CB = output_mobility(plant, output, q)[1]
    return float(np.max(np.linalg.eigvals(CB * lam[None, :]).real))


def _rest(plant: FlexibleJointPlant, q: NDArray[np.float64], gravity: bool) -> dict[str, Any]:
    """The rest state the loop is linearised at: motors at q + K⁻¹ g(q) under gravity."""
    if not gravity:
        return {"qm": q, "tau": None, "gravity_compensation": False}
    tau = plant.link.gravity_torque(q)
    return {"qm": plant.holding_motor_positions(q), "tau": tau, "gravity_compensation": True}


def _frozen_margin(
    plant: FlexibleJointPlant,
    output: Output,
    q: NDArray[np.float64],
    per_kappa: NDArray[np.float64],
    kappa: float,
    kv: NDArray[np.float64],
    dt: float,
    rest: dict[str, Any],
    path: Sequence[NDArray[np.float64]] = (),
    gravity: bool = False,
) -> tuple[float, dict[str, Any]]:
    """κ halved until the frozen loop at K_e = κ per_kappa is stable; its margins.

    Stable means stable at ``q`` and at every configuration of ``path`` (the gains are
    frozen along the whole commanded path); the margin is the smallest along it.
    """

    def one(k: float, qq: NDArray[np.float64], rr: dict[str, Any]) -> Any:
        return frozen_gain_loop(plant, output, qq, k * per_kappa, kv, dt=dt, **rr)

    # a path configuration where the fast term alone (K_e = 0) is already unstable in the
    # linearisation cannot be helped by a smaller κ: it is left out of κ's choice, flagged
    others, fast_unstable = [], 0
    for qq in path:
        rr = _rest(plant, qq, gravity)
        if one(0.0, qq, rr).fast_max_real(above=max(kappa, 1.0)) > 0.0:
            fast_unstable += 1
        else:
            others.append((qq, rr))

    class _All:
        """The frozen loops at q and along the path: stable if each is; the worst one."""

        def __init__(self, k: float) -> None:
            self.first = one(k, q, rest)
            self.reports = [self.first]
            if self.first.stable:
                for qq, rr in others:
                    r = one(k, qq, rr)
                    self.reports.append(r)
                    if not r.stable:
                        break
            self.stable = all(r.stable for r in self.reports)
            self.max_real = max(r.max_real for r in self.reports)
            radii = [r.sampled_spectral_radius for r in self.reports]
            self.sampled_spectral_radius = None if None in radii else max(radii)

        def fast_max_real(self, above: float) -> float:
            return float(self.first.fast_max_real(above))

    def check(k: float) -> Any:
        return _All(k)

    base = check(0.0)
    # with K_e = 0 only the fast term acts: a mode faster than the slow loop's bandwidth
    # that is unstable then is one the slow loop cannot reach (slower ones, such as an arm
    # held upright against gravity, are what K_e is for)
    if base.fast_max_real(above=max(kappa, 1.0)) > 0.0:
        raise ParameterError(
            "plant",
            plant.link.name,
            "a plant the fast term (19) keeps stable: with K_e = 0 and the designed K_v the "
            f"linearised loop has an eigenvalue at {base.fast_max_real(max(kappa, 1.0)):+.4g} "
            f"1/s, faster than the slow loop's bandwidth {kappa:.3g} 1/s; check the rotor-link "
            "coupling (coupling = 'none' in the --motor file for geared rotors), or give "
            "stiffer springs or more rotor inertia there",
        )
    halvings = 0
    report = check(kappa)
    while not report.stable and halvings < 12:
        kappa, halvings = 0.5 * kappa, halvings + 1
        report = check(kappa)
    margin = 1.0
    while margin < 64.0 and check(2.0 * margin * kappa).stable:
        margin *= 2.0
    return kappa, {
        "frozen_loop_max_real_1_s": report.max_real,
        "frozen_loop_sampled_radius": report.sampled_spectral_radius,
        "frozen_loop_gain_margin": margin,
        "kappa_halvings_for_stability": halvings,
        "frozen_loop_configurations": 1 + len(others),
        "fast_term_unstable_along_path": fast_unstable,
    }


def _excursions(
    trajectory: Trajectory, duration: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Sample times, commanded positions and accelerations along the run, and the scales.

    Returns t (K,), ẍ_rd (K, m) by central differences of ẋ_rd, and the scales of
    x_m = [x; ẋ] (= those of u_m = [x_rd; ẋ_rd]), shape (2m,).
    """
    t = np.linspace(0.0, duration, 4001)
    X, V = trajectory.evaluate_many(t)
    acc = np.gradient(V, t, axis=0)
    scale = np.concatenate([np.abs(X).max(axis=0), np.abs(V).max(axis=0)])
    return t, acc, scale


def predicted_errors(
    trajectory: Trajectory, kappa: float, alpha: float, duration: float
) -> dict[str, NDArray[np.float64]]:
    """Tracking errors of the slow loop at K_e = K* on the commanded path, per axis.

    With K_e = κ Λ each axis is Λ ẍ + K_e(α x + ẋ) = K_e y_m, so the errors follow the
    commanded acceleration through e_x = ẍ_rd / (s² + κ s + κ α) and
    e_y = (s + α) e_x (integrated exactly on the samples).

    Returns
    -------
    dict
        ``e_y_rms``, ``e_x_rms`` (output units) and ``e_x_rms_share`` (of the travel),
        each shape (m,).
    """
    t, acc, _ = _excursions(trajectory, duration)
    ex, ey = _lag(t, acc, kappa, alpha)
    X = trajectory.sample(t)
    travel = X.max(axis=0) - X.min(axis=0)
    rms_x, rms_y = np.sqrt(np.mean(ex**2, axis=0)), np.sqrt(np.mean(ey**2, axis=0))
    return {
        "e_y_rms": rms_y,
        "e_x_rms": rms_x,
        "e_x_rms_share": rms_x / np.maximum(travel, 1e-12),
    }


def _lag(
    t: NDArray[np.float64], acc: NDArray[np.float64], kappa: float, alpha: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """e_x = a / (s² + κ s + κ α) and e_y = (s + α) e_x of an input a(t), exactly on the samples.

    t has shape (K,) (evenly spaced), acc shape (K, m); returns e_x, e_y of shape (K, m).
    """
    A = np.array([[0.0, 1.0], [-kappa * alpha, -kappa]])
    B = np.array([0.0, 1.0])
    h = t[1] - t[0]
    E = scipy.linalg.expm(np.block([[A, B[:, None]], [np.zeros((1, 3))]]) * h)
    Phi, Gam = E[:2, :2], E[:2, 2]
    z = np.zeros((2, acc.shape[1]))
    ex, ey = np.empty_like(acc), np.empty_like(acc)
    for k in range(acc.shape[0]):
        ex[k], ey[k] = z[0], z[1] + alpha * z[0]
        z = Phi @ z + Gam[:, None] * acc[k][None, :]
    return ex, ey


def coupled_errors(
    plant: FlexibleJointPlant,
    output: Output,
    trajectory: Trajectory,
    configurations: Sequence[ArrayLike],
    kappa: float,
    duration: float,
) -> dict[str, NDArray[np.float64]]:
    """Tracking errors of the decoupled slow loop with its residual coupling, per component.

    The gains are designed for the decoupled axes y' = T y (T from
    :func:`~fjmanip.design.decoupled.decoupling` over ``configurations``), in which the
    loop of each axis is :func:`predicted_errors`' own when T CB(q) Tᵀ = I. Along the
    path it is not: quasi-statically the feedback of all axes together answers the
    commanded accelerations through A(q) = T CB(q) Tᵀ, so the input of the decoupled
    axes' loops is A(q(t))⁻¹ T ẍ_rd(t), and the output's errors are T⁻¹ e'. A light axis
    (a wrist's rotation) that the path holds still is then moved by the heavy axes'
    efforts, as the verification runs see it, before any run.

    Parameters
    ----------
    plant, output : FlexibleJointPlant, Output
        The nominal plant and the output.
    trajectory : Trajectory
        The commanded path; periodic paths repeat ``configurations`` every period.
    configurations : sequence of array_like
        Link configurations evenly spaced over one period of the path (or over
        ``duration``), the start first, each shape (n,)
        (:func:`~fjmanip.design.decoupled.path_configurations`).
    kappa : float
        Slow-loop bandwidth, 1/s.
    duration : float
        Span of the prediction, s.

    Returns
    -------
    dict
        ``e_x_rms`` (output units) and ``e_x_rms_share`` (of each component's travel
        floored by its unit group, as the verification judges it), shape (m,).
    """
    qs = [np.asarray(q, float) for q in configurations]
    T = decoupling(plant, output, qs)
    A_inv = np.array([np.linalg.inv(T @ output_mobility(plant, output, q)[1] @ T.T) for q in qs])
    t, acc, _ = _excursions(trajectory, duration)
    span = float(getattr(trajectory, "period", None) or duration)
    k = np.rint((t % span) / span * max(len(qs) - 1, 1)).astype(int) if len(qs) > 1 else 0
    k = np.minimum(k, len(qs) - 1)
    w = np.einsum("kab,kb->ka", A_inv[k], acc @ T.T)
    ex_d, _ = _lag(t, w, kappa, output.alpha)
    ex = ex_d @ np.linalg.inv(T).T
    X = trajectory.sample(t)
    labels = output.labels
    travel = unit_group_floor(X.max(axis=0) - X.min(axis=0), labels)
    rms = np.sqrt(np.mean(ex**2, axis=0))
    return {"e_x_rms": rms, "e_x_rms_share": rms / np.maximum(travel, 1e-12)}


def unit_group_floor(
    values: NDArray[np.float64], labels: list[str], share: float = 0.2
) -> NDArray[np.float64]:
    """Each entry, or ``share`` of the largest entry with the same unit where it is less.

    A component the path barely moves (an orientation held still) is still moved by the
    others through the coupling, so it is sized by its unit group rather than by ~0.

    Parameters
    ----------
    values : numpy.ndarray
        One value per output component, shape (m,).
    labels : list of str
        The output's labels, ``"name (unit)"``.
    share : float, optional
        The share of the group's largest value.
    """
    units = [lab.rpartition("(")[2] for lab in labels]
    out = np.asarray(values, float).copy()
    for a, u in enumerate(units):
        group = max(values[b] for b in range(len(units)) if units[b] == u)
        out[a] = max(out[a], share * group)
    return out


def _error_reference(predicted: NDArray[np.float64], labels: list[str]) -> Any:
    """e_ref per axis: the predicted e_y, floored by its unit group (:func:`unit_group_floor`)."""
    return np.maximum(unit_group_floor(predicted, labels), max(1e-6 * predicted.max(), 1e-12))


def slow_loop(
    plant: FlexibleJointPlant,
    output: Output,
    q0: ArrayLike,
    *,
    dt: float,
    ideal_model: IdealModel,
    rules: DesignRules | None = None,
    gravity_compensation: bool = False,
    path: Sequence[ArrayLike] = (),
) -> dict[str, Any]:
    """Steps 1–2 of the design: K_v, the slow-loop bandwidth κ and the target gains K*.

    Parameters
    ----------
    plant, output : FlexibleJointPlant, Output
        The nominal plant and the square output.
    q0 : array_like
        Configuration of the evaluation, shape (n,).
    dt : float
        Control period, s.
    ideal_model : IdealModel
        Its bandwidth enters ε.
    rules : DesignRules, optional
        The constants.
    gravity_compensation : bool, optional
        Linearise at the static equilibrium with g(q) compensated.
    path : sequence of array_like, optional
        Further configurations along the commanded path, each shape (n,): the frozen
        loop must be stable at each of them too, and its gain margin is the worst.

    Returns
    -------
    dict
        ``kv`` (n,), ``kappa_1_s``, ``target_gain`` K* (m,), ``effective_inertia`` (m,),
        ``axis_coupling``, ``epsilon``, ``boundary_layer_damping``,
        ``boundary_layer_slowest_rad_s``, ``fastest_mode_rad_s``, ``nyquist_rad_s``,
        ``sampled_radius``, the frozen loop's margins, ``gravity_compensation`` and
        ``flags`` (readable warnings: a mode beyond π/dt, ε > 0.5, κ halved for stability).
    """
    r = rules or DesignRules()
    qv = as_vector("q0", q0, plant.n)
    omega_m = ideal_model.bandwidth
    kv, bl, fast_flag = _fast_damping(plant, qv, dt, omega_m, r)
    lam_bl = bl.eigenvalues
    omega_f = float(np.min(np.abs(lam_bl)))
    nyquist = np.pi / dt
    kappa = min(omega_f / r.separation, nyquist / r.sample_separation)
    Lam = effective_inertia(plant, output, qv)
    coupling = _slow_coupling(plant, output, qv, Lam)
    rest = _rest(plant, qv, gravity_compensation)
    along = [as_vector("path configuration", p, plant.n) for p in path]
    kappa, frozen = _frozen_margin(
        plant, output, qv, Lam / coupling, kappa, kv, dt, rest, along, gravity_compensation
    )
    z0 = np.concatenate([qv, rest["qm"], np.zeros(2 * plant.n)])
    fastest = fastest_mode(plant, z0)
    resonance = fastest_oscillation(plant, z0)
    flags = [] if fast_flag is None else [fast_flag]
    if resonance > nyquist:
        flags.append(
            f"the plant's fastest resonance, {resonance:.4g} rad/s, is beyond pi/dt = "
            f"{nyquist:.4g} rad/s: the control loop cannot act on it (the integration "
            "sub-steps resolve it)"
        )
    if omega_m / omega_f > 0.5:
        flags.append(
            f"weak time-scale separation: epsilon = {omega_m / omega_f:.3g} (ideal-model "
            f"bandwidth {omega_m:.3g} rad/s against the slowest boundary-layer mode "
            f"{omega_f:.3g} rad/s)"
        )
    if frozen["fast_term_unstable_along_path"]:
        flags.append(
            f"at {frozen['fast_term_unstable_along_path']} of the configurations along the "
            "path the linearised loop is unstable with the fast term (19) alone (K_e = 0): "
            "the slow loop cannot help there; the run itself is the check"
        )
    if frozen["kappa_halvings_for_stability"]:
        flags.append(
            f"the frozen-gain loop needed kappa halved "
            f"{frozen['kappa_halvings_for_stability']} times to be stable"
        )
    return {
        "kv": kv,
        "kappa_1_s": kappa,
        "target_gain": kappa * Lam / coupling,
        "effective_inertia": Lam,
        "axis_coupling": coupling,
        "epsilon": omega_m / omega_f,
        "boundary_layer_damping": float(np.min(-lam_bl.real / np.abs(lam_bl))),
        "boundary_layer_slowest_rad_s": omega_f,
        "fastest_mode_rad_s": fastest,
        "fastest_oscillation_rad_s": resonance,
        "nyquist_rad_s": nyquist,
        "sampled_radius": bl.sampled_spectral_radius,
        **frozen,
        "gravity_compensation": gravity_compensation,
        "flags": flags,
    }


def predict_gains(
    plant: FlexibleJointPlant,
    output: Output,
    trajectory: Trajectory,
    ideal_model: IdealModel,
    law: Law,
    *,
    q0: ArrayLike,
    dt: float,
    duration: float,
    rules: DesignRules | None = None,
    scale: ArrayLike = 1.0,
    gravity_compensation: bool = False,
    path: Sequence[ArrayLike] = (),
) -> GainDesign:
    """The model-based design of the module docstring (no simulation).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The nominal plant.
    output : Output
        The square output.
    trajectory : Trajectory
        The commanded path (its excursions size e_ref and the feedforward scales).
    ideal_model : IdealModel
        Eq. (7); its bandwidth enters ε.
    law : {"dsac", "dmsac"}
        The control law.
    q0 : array_like
        The configuration Λ and the boundary layer are evaluated at, shape (n,).
    dt : float
        Control period, s.
    duration : float
        Length of the run, s (the span the excursions are taken over).
    rules : DesignRules, optional
        The rule's constants; the defaults otherwise.
    scale : float or array_like, optional
        Multiplies the adaptation rates of each axis (shape (m,), or one for all): the
        knob of the closed-loop refinement, > 0.
    gravity_compensation : bool, optional
        The law will add g(q) (:class:`~fjmanip.controllers.GravityCompensation`): the
        frozen loop is then linearised at the static equilibrium with that term.
    path : sequence of array_like, optional
        Configurations along the commanded path
        (:func:`fjmanip.design.decoupled.path_configurations`): the decoupling T is the
        mean over them and ``q0``, and the frozen loop is checked at each.

    With ``rules.decouple`` (the default) the gains are designed for the decoupled axes
    y' = T y (:mod:`fjmanip.design.decoupled`), in which Λ' = 1 and the coupling is ~1:
    the design's formulas, on :class:`~fjmanip.design.decoupled.DecoupledOutput`.

    Raises
    ------
    ParameterError
        If no K_v stabilises the sampled boundary layer, or the frozen-gain loop is
        unstable even with K_e → 0 (the message says which).
    """
    if law not in ("dsac", "dmsac"):
        raise ParameterError("law", law, "'dsac' or 'dmsac'")
    r = rules or DesignRules()
    qv = as_vector("q0", q0, plant.n)
    sc = np.broadcast_to(np.asarray(scale, float), (output.dim,)).copy()
    if not np.all(np.isfinite(sc) & (sc > 0)):
        raise ParameterError("scale", sc.tolist(), "finite and > 0")
    along = [as_vector("path configuration", p, plant.n) for p in path]
    T = decoupling(plant, output, [qv, *along]) if r.decouple else None
    law_output = output if T is None else DecoupledOutput(output, T)
    law_path = trajectory if T is None else MappedTrajectory(trajectory, T)
    slow = slow_loop(
        plant, law_output, qv, dt=dt, ideal_model=ideal_model, rules=r,
        gravity_compensation=gravity_compensation, path=along,
    )  # fmt: skip
    kv, kappa, K_star = slow["kv"], slow["kappa_1_s"], slow["target_gain"]
    _, _, sx = _excursions(law_path, duration)
    su = sx
    errors = predicted_errors(law_path, kappa, output.alpha, duration)
    e_ref = _error_reference(errors["e_y_rms"], law_output.labels)
    sigma_e = 1.0 / r.adaptation_time
    gamma_p = sc * r.proportional_share * K_star / e_ref**2
    gamma_i = sc * sigma_e * K_star / e_ref**2
    if law == "dmsac":
        gains: DSACGains | DMSACGains = DMSACGains(gamma_p, gamma_i, sigma_e, kv)
    else:
        e2 = np.tile(e_ref**2, 2)
        ff_p = np.tile(gamma_p, 2) * e2 / _FEEDFORWARD_TERMS
        ff_i = np.tile(gamma_i, 2) * e2 / _FEEDFORWARD_TERMS
        sx2, su2 = np.maximum(sx, 1e-9) ** 2, np.maximum(su, 1e-9) ** 2
        gains = DSACGains(
            gamma_p,
            gamma_i,
            ff_p / sx2,
            ff_i / sx2,
            ff_p / su2,
            ff_i / su2,
            sigma_e,
            r.sigma_feedforward,
            r.sigma_feedforward,
            kv,
        )
    raw = predicted_errors(trajectory, kappa, output.alpha, duration)
    spread = mobility_spread(plant, output, np.eye(output.dim) if T is None else T, [qv, *along])
    predicted = {
        **{k: v for k, v in slow.items() if k != "kv"},
        "error_reference": e_ref,
        "predicted_rms_share": raw["e_x_rms_share"],
        "rate_scale": sc,
        "decoupled": T is not None,
        "mobility_spread": list(spread),
    }
    if T is not None and not (1 / r.mobility_band <= spread[0] and spread[1] <= r.mobility_band):
        predicted["flags"] = [
            *predicted["flags"],
            f"the decoupled mobility T CB(q) T^T ranges over [{spread[0]:.3g}, {spread[1]:.3g}] "
            f"along the path (designed for 1, band [{1 / r.mobility_band:.3g}, "
            f"{r.mobility_band:.3g}]): the path passes near a singularity of this output",
        ]
    return GainDesign(law, gains, predicted, r, output_transform=T)
