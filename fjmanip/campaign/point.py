"""One campaign run: a point of the space through its scenario, reduced to a row of metrics.

Executed by the workers (:mod:`~fjmanip.campaign.executors`); the row's columns are
:func:`columns`, one per parameter and metric, with the versions that made it.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.metrics import gain_peaks, polyline_errors, settled
from ..errors import ControllerError, FjmanipWarning, SimulationDiverged
from ..loop.engine import run_loop
from ..loop.trajectories import PolylineTrajectory
from ..versions import versions
from .scenario import Scenario
from .space import ParameterSpace

__all__ = ["columns", "failed_row", "raised_row", "run_point"]


def columns(space: ParameterSpace, n: int) -> list[str]:
    """A campaign's columns: ``run_id``, the parameters, ``seed``, the metrics, the versions.

    Parameters
    ----------
    space : ParameterSpace
        The campaign's space.
    n : int
        The arm's joints (one peak-torque column each).
    """
    metrics = ["status", "diverged_at_s", "diverged_quantity", "overshoot_1_m", "overshoot_2_m",
               "overshoot_3_m", "rms_error", "max_error", "settled"]  # fmt: skip
    metrics += [f"peak_torque_{i + 1}_Nm" for i in range(n)]
    metrics += ["peak_deflection_rad", "gain_peak_K_e", "gain_peak_K_x", "gain_peak_K_u"]
    metrics += ["warning", "wall_time_s", "fjmanip_version", "pinocchio_version"]
    return ["run_id", *space.names, "seed", *metrics]


def run_point(
    scenario: Scenario, point: dict[str, Any], run_id: int, seed: int, keep: str | None = None
) -> dict[str, Any]:
    """One run, reduced to its row of metrics (executed by the workers).

    Parameters
    ----------
    scenario : Scenario
        The base run.
    point : dict
        This run's parameters.
    run_id : int
        Its index in the space.
    seed : int
        Its seed.
    keep : str, optional
        A folder to save the full result in (``run_<id>.npz``).
    """
    t0 = time.perf_counter()
    loop = scenario.build(point, seed)
    quantity = ""
    with warnings.catch_warnings(record=True) as caught:  # kept in the row, not printed
        warnings.simplefilter("always", FjmanipWarning)
        try:
            result = run_loop(loop)
        except SimulationDiverged as exc:
            result, quantity = exc.result, exc.quantity
        except ControllerError as exc:
            result, quantity = exc.result, f"controller: {exc.reason}"
    wall = time.perf_counter() - t0
    row: dict[str, Any] = {"run_id": run_id, **point, "seed": seed, "status": result.status}
    row["diverged_at_s"] = result.diverged_at
    row["diverged_quantity"] = quantity
    if isinstance(loop.trajectory, PolylineTrajectory) and len(result) > 1:
        m = polyline_errors(result.t, result.x, loop.trajectory)
        over = list(m["overshoot_m"]) + [float("nan")] * 3
        row.update({f"overshoot_{i + 1}_m": over[i] for i in range(3)})
        row["rms_error"], row["max_error"] = m["rms_error_m"], m["max_error_m"]
        row["settled"] = "yes" if m["settled"] else "no"
    elif len(result):
        cmd = result.u_m[:, : result.x.shape[1]]
        e = np.linalg.norm(result.x - cmd, axis=1)
        row["rms_error"], row["max_error"] = float(np.sqrt(np.mean(e**2))), float(e.max())
        size = float(np.linalg.norm(cmd.max(axis=0) - cmd.min(axis=0)))
        start = result.t[-1] - 0.1 * (result.t[-1] - result.t[0])  # the run's last tenth
        row["settled"] = "yes" if size > 0 and settled(result.t, e, size, start=start) else "no"
    if len(result):
        peaks = np.abs(result.tau).max(axis=0)
        row.update({f"peak_torque_{i + 1}_Nm": float(p) for i, p in enumerate(peaks)})
        row["peak_deflection_rad"] = float(np.abs(result.qm - result.q).max())
    for k, v in gain_peaks(result.controller_log).items():
        row[f"gain_peak_{k}"] = v
    mine = [w for w in caught if issubclass(w.category, FjmanipWarning)]
    row["warning"] = f"{mine[0].category.__name__}: {mine[0].message}"[:200] if mine else ""
    row["wall_time_s"] = wall
    ver = versions()
    row["fjmanip_version"], row["pinocchio_version"] = ver["fjmanip"], ver["pinocchio"]
    if keep is not None:
        result.save(Path(keep) / f"run_{run_id}.npz")
    return row


def failed_row(point: dict[str, Any], run_id: int, seed: int, reason: str) -> dict[str, Any]:
    """The row of a run that could not be run to its end: status ``failed`` and why.

    Parameters
    ----------
    point : dict
        The run's parameters.
    run_id, seed : int
        Its number and seed.
    reason : str
        What happened (kept in the row's ``diverged_quantity`` column, 200 characters).
    """
    ver = versions()
    return {"run_id": run_id, **point, "seed": seed, "status": "failed",
            "diverged_quantity": reason[:200], "fjmanip_version": ver["fjmanip"],
            "pinocchio_version": ver["pinocchio"]}  # fmt: skip


def raised_row(point: dict[str, Any], run_id: int, seed: int, exc: Exception) -> dict[str, Any]:
    """The failed row of a run that raised ``exc`` (its type and message as the reason)."""
    return failed_row(point, run_id, seed, f"{type(exc).__name__}: {exc}")
