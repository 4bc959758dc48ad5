"""Designed gains verified in closed loop: :func:`design_gains`.

:func:`~fjmanip.design.gains.predict_gains` sizes the gains from the nominal model; this
module runs the design on the nominal plant, over the run it is meant for, and corrects it
where the prediction is not enough. The refinement is deterministic (fixed rules, no
randomness) and every step is reported in :attr:`GainDesign.refinement`:

1. simulate the nominal closed loop;
2. the **gain ratio** of axis a is ρ_a = max_t K_e,a(t) / (g K*_a), with g the frozen
   loop's gain margin (:func:`~fjmanip.analysis.frozen_gain_loop`): the adaptive gain
   against the largest frozen gain known to be stable;
3. a run that diverged goes half-way back (geometric mean per axis) to the rates of the
   last run that did not; where there is none, it cuts the rates of the axes with
   ρ_a > 0.5 by 4 (of every axis if none);
4. a stable run whose RMS error after the transient exceeds ``target`` of an axis' travel
   raises the rates of that axis, while ρ_a < 1 leaves room, by (share / target)²
   clipped to [2, :data:`MAX_RATE_STEP`]: the error of an adaptive gain falls more
   slowly than its rates rise (K_e grows with Γ e², the error with 1/K_e), so a step
   sized by the miss reaches the target in one or two runs where doubling needs five
   (:func:`next_rate_scale`);
5. stop when every axis meets the target (``verified``), or nothing can change, or after
   ``max_iterations`` runs (the report then says which target is missed). The returned
   gains are those of the last run.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..controllers.base import Controller
from ..controllers.baselines import GravityCompensation
from ..controllers.composite import DMSAC, DSAC
from ..controllers.gains import DSACGains
from ..errors import ParameterError, SimulationDiverged
from ..loop.closed_loop import build_loop
from ..loop.engine import run_loop
from ..loop.ideal_model import IdealModel
from ..loop.trajectories import Trajectory
from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from ..result.result import SimulationResult
from .decoupled import path_configurations
from .gains import DesignRules, GainDesign, Law, predict_gains, unit_group_floor

__all__ = [
    "DEFAULT_TRANSIENT",
    "MAX_RATE_STEP",
    "controller_for",
    "design_gains",
    "next_rate_scale",
    "tracking_errors",
]

#: Errors are judged after this time, s (or a quarter of a shorter run).
DEFAULT_TRANSIENT = 2.0

#: The largest factor one refinement step raises an axis' rates by.
MAX_RATE_STEP = 64.0


def controller_for(design: GainDesign, plant: FlexibleJointPlant | None = None) -> Controller:
    """The DSAC or DMSAC controller of a design (gravity-compensated if it was designed so).

    Parameters
    ----------
    design : GainDesign
        The design.
    plant : FlexibleJointPlant, optional
        The nominal plant whose g(q) compensates gravity; required when the design has
        ``predicted["gravity_compensation"]``.
    """
    T = design.output_transform
    law: Controller = (
        DSAC(design.gains, output_transform=T)
        if isinstance(design.gains, DSACGains)
        else DMSAC(design.gains, output_transform=T)
    )
    if design.predicted.get("gravity_compensation"):
        if plant is None:
            raise ParameterError("plant", None, "the nominal plant (the design compensates g)")
        law = GravityCompensation(law, plant)
    return law


def reference_travel(travel: NDArray[np.float64], labels: list[str]) -> NDArray[np.float64]:
    """Per component, its travel, or 0.2 of the largest travel in its unit where it is less.

    A component the path holds still (an orientation kept constant) is judged against the
    motion of its kind rather than against zero.
    """
    return np.maximum(unit_group_floor(travel, labels), 1e-12)


def tracking_errors(result: SimulationResult, transient: float | None = None) -> dict[str, Any]:
    """Errors against the ideal model's path x_rm after the transient, per component.

    Parameters
    ----------
    result : SimulationResult
        A run (possibly partial).
    transient : float, optional
        Start of the judged window, s; :data:`DEFAULT_TRANSIENT` or a quarter of a
        shorter run.

    Returns
    -------
    dict
        ``rms``, ``max`` (output units), ``travel`` (max − min of the commanded path),
        ``reference_travel`` (:func:`reference_travel`), ``rms_share`` (rms / reference
        travel), ``transient_s``; NaN where the run ended before the window.
    """
    m = result.x.shape[1] if result.x.ndim == 2 else len(result.output_labels)
    duration = float(result.metadata.get("duration", result.t[-1] if len(result) else 0.0))
    t0 = min(DEFAULT_TRANSIENT, 0.25 * duration) if transient is None else float(transient)
    cmd = result.u_m[:, :m]
    travel = cmd.max(axis=0) - cmd.min(axis=0) if len(result) else np.zeros(m)
    ref = reference_travel(travel, result.output_labels) if m else travel
    sel = result.t > t0
    if not np.any(sel):
        nan = np.full(m, np.nan)
        rms, mx = nan, nan
    else:
        err = result.x[sel] - result.x_m[sel, :m]
        rms, mx = np.sqrt(np.mean(err**2, axis=0)), np.abs(err).max(axis=0)
    return {
        "rms": rms,
        "max": mx,
        "travel": travel,
        "reference_travel": ref,
        "rms_share": rms / ref,
        "transient_s": t0,
    }


def _run(
    design: GainDesign,
    plant: FlexibleJointPlant,
    loop_args: dict[str, Any],
) -> tuple[SimulationResult, float | None]:
    loop = build_loop(plant, controller_for(design, plant), **loop_args)
    try:
        return run_loop(loop, "auto"), None
    except SimulationDiverged as exc:
        return exc.result, float(exc.time)


def next_rate_scale(
    scale: NDArray[np.float64],
    stable: NDArray[np.float64] | None,
    diverged: bool,
    share: NDArray[np.float64],
    rho: NDArray[np.float64],
    target: float,
) -> tuple[NDArray[np.float64], str]:
    """One step of the refinement (module docstring): the next run's rates' scale per axis.

    Parameters
    ----------
    scale : numpy.ndarray
        This run's scale per axis, shape (m,).
    stable : numpy.ndarray or None
        The scale of the last run that did not diverge, shape (m,), if any.
    diverged : bool
        Whether this run diverged.
    share : numpy.ndarray
        RMS error after the transient / reference travel per axis, shape (m,).
    rho : numpy.ndarray
        Gain ratio per axis, shape (m,).
    target : float
        The RMS share aimed at.

    Returns
    -------
    tuple
        The next scale (shape (m,)) and the change made: ``"verified"``, ``"none"``
        (nothing left to change) or a sentence.
    """
    new = np.array(scale, float)
    if diverged and stable is not None and np.any(stable != scale):
        return np.sqrt(
            stable * new
        ), "diverged: rates back half-way (in log) to the last stable run's"
    if diverged:
        hot = rho > 0.5
        new[hot if hot.any() else slice(None)] /= 4.0
        return new, "diverged: rates / 4 on " + (
            "the axes near their gain limit" if hot.any() else "every axis"
        )
    if np.all(share <= target):
        return new, "verified"
    up = (share > target) & (rho < 1.0)
    if not up.any():
        return new, "none"
    new[up] *= np.clip((share[up] / target) ** 2, 2.0, MAX_RATE_STEP)
    return new, "error above target: rates x (share / target)^2 on those axes"


def design_gains(
    plant: FlexibleJointPlant,
    output: Output,
    trajectory: Trajectory,
    ideal_model: IdealModel,
    law: Law,
    *,
    q0: ArrayLike,
    duration: float,
    dt: float = 1e-3,
    qm0: ArrayLike | None = None,
    gravity_compensation: bool = False,
    target: float = 0.04,
    max_iterations: int = 6,
    rules: DesignRules | None = None,
    scale: ArrayLike = 1.0,
) -> GainDesign:
    """Gains for DSAC or DMSAC predicted from the nominal model, verified in closed loop.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The nominal plant.
    output, trajectory, ideal_model : Output, Trajectory, IdealModel
        The run the gains are for.
    law : {"dsac", "dmsac"}
        The control law.
    q0 : array_like
        Initial link configuration, shape (n,).
    duration : float
        Length of the run, s (the verification runs it whole).
    dt : float, optional
        Control period, s.
    qm0 : array_like, optional
        Initial motor positions; the static equilibrium under gravity compensation, else q0.
    gravity_compensation : bool, optional
        Add g(q) to the law (:class:`~fjmanip.controllers.GravityCompensation`).
    target : float, optional
        RMS error after the transient, as a share of each component's travel, that the
        refinement aims at (0.04: 4 %).
    max_iterations : int, optional
        Closed-loop runs at most.
    rules : DesignRules, optional
        The prediction's constants.
    scale : float or array_like, optional
        The rates' scale per axis the first run starts from (shape (m,) or one for all).

    Returns
    -------
    GainDesign
        With ``refinement``: one entry per run (rates' scale per axis, status, divergence
        time, RMS share and gain ratio per axis, the change made), and
        ``predicted["verified"]``.
    """
    if not (np.isfinite(target) and target > 0):
        raise ParameterError("target", target, "finite and > 0 (a share of the travel)")
    q = np.asarray(q0, float)
    rest_qm = plant.holding_motor_positions(q) if qm0 is None and gravity_compensation else qm0
    loop_args = dict(
        output=output, trajectory=trajectory, ideal_model=ideal_model, duration=duration,
        dt=dt, q0=q, qm0=rest_qm,
    )  # fmt: skip
    scale = np.broadcast_to(np.asarray(scale, float), (output.dim,)).copy()
    path = path_configurations(plant, output, trajectory, q, duration)[1:]
    steps: list[dict[str, Any]] = []
    verified = False
    stable: NDArray[np.float64] | None = None
    for it in range(max(1, int(max_iterations))):
        design = predict_gains(
            plant, output, trajectory, ideal_model, law, q0=q, dt=dt, duration=duration,
            rules=rules, scale=scale, gravity_compensation=gravity_compensation, path=path,
        )  # fmt: skip
        result, diverged = _run(design, plant, loop_args)
        errors = tracking_errors(result)
        limit = design.predicted["frozen_loop_gain_margin"] * design.predicted["target_gain"]
        K = result.controller_log.get("K_e")
        rho = np.abs(K).max(axis=0) / limit if K is not None and len(K) else np.zeros_like(limit)
        share = errors["rms_share"]
        new, change = next_rate_scale(scale, stable, diverged is not None, share, rho, target)
        verified = change == "verified"
        steps.append({
            "run": it + 1, "rate_scale": scale.tolist(), "status": result.status,
            "diverged_at_s": diverged, "rms_share": np.asarray(share).tolist(),
            "gain_ratio": rho.tolist(), "change": change,
        })  # fmt: skip
        if change in ("verified", "none"):
            break
        if diverged is None:
            stable = scale.copy()
        scale = new
    design.predicted["verified"] = verified
    design.predicted["target_rms_share"] = target
    return design.with_refinement(steps)
