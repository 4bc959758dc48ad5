"""Short summaries of a run: tracking error after the transient, torques, ASP verdict."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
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
    kv : array_like
        The fast-term gains K_v used (for the boundary-layer check, sampled at the run's
        control period; ε is taken against the run's ideal-model bandwidth).
    transient : float, optional
        Errors are taken over t > ``transient`` (s).
    path_samples : int, optional
        Configurations along the run at which the ASP and boundary-layer checks run.

    Returns
    -------
    dict
        ``error_max`` / ``error_rms``: per output component, |x − x_rd(t)| after the
        transient (output units: m or rad); ``ideal_error_max``: against the ideal
        model's x_rm; ``peak_torque_Nm``; ``asp`` (bool), ``boundary_layer_stable``,
        ``max_jacobian_condition``, ``epsilon_max``, ``verdict`` (str); ``wall_time_s``.
    """
    m = output.dim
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
        path = asp_along_path(plant, output, result.q[idx], kv, omega_slow=omega_slow, dt=dt)
    for w in caught:
        warnings.warn(w.message, w.category, stacklevel=2)
    return {
        "components": getattr(output, "labels", []),
        "error_max": e_cmd.max(axis=0).tolist(),
        "error_rms": np.sqrt(np.mean(e_cmd**2, axis=0)).tolist(),
        "ideal_error_max": e_ideal.max(axis=0).tolist(),
        "peak_torque_Nm": np.abs(result.tau).max(axis=0).tolist(),
        "asp": path.asp,
        "boundary_layer_stable": path.boundary_layer_stable,
        "max_jacobian_condition": float(path.jacobian_condition.max()),
        "epsilon_max": float(path.epsilon.max()),
        "verdict": path.verdict(),
        "wall_time_s": float(result.metadata.get("wall_time_s", float("nan"))),
        "status": result.status,
    }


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
            f"  peak torque (N·m): {np.round(s['peak_torque_Nm'], 2).tolist()}",
            f"  {s['verdict']}",
        ]
    )
