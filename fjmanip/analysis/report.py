"""Short summaries of a run: tracking error after the transient, torques, ASP verdict."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from ..result.base_motion import base_motion
from ..result.result import SimulationResult
from .stability import SingularityWarning, asp_along_path

__all__ = ["format_summary", "run_summary"]


def run_summary(
    result: SimulationResult,
    plant: FlexibleJointPlant,
    output: Output,
    kv: Any,
    transient: float = 1.0,
    path_samples: int = 50,
) -> dict[str, Any]:
    """Summarise a run.

    Parameters
    ----------
    result : SimulationResult
        The run.
    plant, output : FlexibleJointPlant, Output
        What it ran on (for the stability checks along the achieved path).
    kv : float or array_like
        The fast-term gains K_v used, one for every joint or shape (n,), N·m·s/rad (for
        the boundary-layer check, sampled at the run's control period; ε is taken
        against the run's ideal-model bandwidth).
    transient : float, optional
        Errors are taken over t > ``transient`` (s).
    path_samples : int, optional
        Configurations along the run at which the ASP and boundary-layer checks run.

    Returns
    -------
    dict
        ``error_max`` / ``error_rms``: per output component, |x − x_rd(t)| after the
        transient (output units: m or rad); ``ideal_error_max``: against the ideal
        model's x_rm; ``peak_torque_Nm`` (per joint, in ``effort_units``: N·m, or N for a
        prismatic joint); ``asp`` (bool), ``boundary_layer_stable``,
        ``max_jacobian_condition``, ``epsilon_max``, ``verdict`` (str); ``wall_time_s``;
        on a free-floating base also ``base_attitude_peak_deg`` (the base's peak attitude
        deviation from its start, degrees) and ``base_drift_m`` (its origin's peak
        displacement, m). The checks along the path then use the generalised Jacobian
        at each sample's base attitude and the generalised inertia.
    """
    m = output.dim
    kv = np.asarray(kv, float)
    if kv.size == 1:  # one K_v for every joint (the gains' scalar form)
        kv = np.full(plant.n, float(kv.ravel()[0]))
    sel = result.t > transient
    if not np.any(sel):
        sel = np.ones_like(result.t, bool)
    e_cmd = np.abs(result.x[sel] - result.u_m[sel, :m])
    e_ideal = np.abs(result.x[sel] - result.x_m[sel, :m])
    idx = np.linspace(0, len(result) - 1, min(path_samples, len(result))).astype(int)
    A_m = np.asarray(result.metadata["ideal_model"]["A_m"], float)
    omega_slow = float(np.abs(np.linalg.eigvals(A_m)).max())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SingularityWarning)
        period = result.metadata.get("dt", None)
        hold = result.metadata.get("controller_hold", 1)
        dt = None if period is None else float(period) * int(hold)
        kins = [plant.kinematics(z) for z in result.states(idx)]
        path = asp_along_path(
            plant, output, result.q[idx], kv, omega_slow=omega_slow, dt=dt, kinematics=kins
        )
    for w in caught:
        warnings.warn(w.message, w.category, stacklevel=2)
    summary: dict[str, Any] = {
        "components": getattr(output, "labels", []),
        "error_max": e_cmd.max(axis=0).tolist(),
        "error_rms": np.sqrt(np.mean(e_cmd**2, axis=0)).tolist(),
        "ideal_error_max": e_ideal.max(axis=0).tolist(),
        "peak_torque_Nm": np.abs(result.tau).max(axis=0).tolist(),
        "effort_units": result.units("tau"),
        "asp": path.asp,
        "boundary_layer_stable": path.boundary_layer_stable,
        "max_jacobian_condition": float(path.jacobian_condition.max()),
        "epsilon_max": float(path.epsilon.max()),
        "verdict": path.verdict(),
        "wall_time_s": float(result.metadata.get("wall_time_s", float("nan"))),
        "status": result.status,
    }
    if "base_pose" in result.signals:
        motion = base_motion(result)
        summary["base_attitude_peak_deg"] = motion["attitude_deg"]
        summary["base_drift_m"] = motion["drift_m"]
    return summary


def format_summary(title: str, s: dict[str, Any]) -> str:
    """A few readable lines of :func:`run_summary`'s output."""
    comps = s["components"] or [f"x{i + 1}" for i in range(len(s["error_max"]))]
    err = ", ".join(
        f"{c}: max {a:.4f} rms {b:.4f}"
        for c, a, b in zip(comps, s["error_max"], s["error_rms"], strict=True)
    )
    return "\n".join(
        [
            f"{title} [{s['status']}, {s['wall_time_s']:.1f} s wall]",
            f"  tracking error after the transient: {err}",
            f"  peak torque ({', '.join(dict.fromkeys(s.get('effort_units') or ['N·m']))}): "
            f"{np.round(s['peak_torque_Nm'], 2).tolist()}",
            f"  {s['verdict']}",
        ]
        + (
            [
                f"  base: peak attitude deviation {s['base_attitude_peak_deg']:.2f} deg, "
                f"drift {s['base_drift_m']:.3f} m"
            ]
            if "base_attitude_peak_deg" in s
            else []
        )
    )
