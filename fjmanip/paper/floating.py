"""The paper's square on a free-floating base: the conclusion's next step, measured.

:func:`free_floating_sweep` runs the paper's nominal DSAC case (its arm, plant, gains,
square and 60 s) on the fixed base and on the representative spacecraft
(:func:`~fjmanip.plant.representative_spacecraft`, a cube of 10× the arm's mass) scaled
in mass and inertia, and reports per run the corner overshoots (BENCHMARK.md), the peak
torque, the base's peak attitude deviation and position drift, and the largest distance
of the arm's root from its start.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from ..analysis.metrics import corner_overshoots
from ..errors import SimulationDiverged
from ..loop.closed_loop import build_loop
from ..loop.engine import run_loop
from ..plant.floating import FreeFloatingPlant
from ..plant.spacecraft import representative_spacecraft
from ..result.result import SimulationResult
from .preset import (
    PAPER,
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_robot,
    paper_trajectory,
    plant_from_name,
)

__all__ = ["SWEEP_FACTORS", "base_motion", "free_floating_sweep"]

#: Scale factors of the representative spacecraft in the README's sweep (mass ratios
#: 10, 30, 100 and 1000 to the arm), lightest first.
SWEEP_FACTORS = (1.0, 3.0, 10.0, 100.0)


def base_motion(result: SimulationResult) -> dict[str, float]:
    """Peak attitude deviation (deg) and position drift (m) of a free base over a run."""
    pose = result.signal("base_pose")
    R0 = pin.XYZQUATToSE3(pose[0]).rotation
    angles = [np.linalg.norm(pin.log3(R0.T @ pin.XYZQUATToSE3(p).rotation)) for p in pose]
    return {
        "attitude_deg": float(np.degrees(max(angles))),
        "drift_m": float(np.linalg.norm(pose[:, :3] - pose[0, :3], axis=1).max()),
    }


def free_floating_sweep(
    factors: Sequence[float] = SWEEP_FACTORS, duration: float | None = None
) -> list[dict[str, Any]]:
    """The paper's nominal DSAC case on the fixed base and on scaled spacecraft.

    Parameters
    ----------
    factors : sequence of float, optional
        Scale factors of the representative spacecraft's mass and inertia.
    duration : float, optional
        Simulated time, s; the paper's 60 s by default.

    Returns
    -------
    list of dict
        One row per base, the fixed base first: ``base``, ``mass_kg``, ``mass_ratio``,
        ``status``, ``diverged_at_s``, ``overshoot_m`` (three corners), ``peak_torque_Nm``,
        ``attitude_deg``, ``drift_m``, ``wall_s``.
    """
    fixed = plant_from_name("nominal", paper_robot())
    arm_mass = float(sum(i.mass for i in fixed.link.model.inertias))
    cube = representative_spacecraft(fixed.link)
    traj = paper_trajectory()
    rows = []
    for factor in (None, *factors):
        plant = fixed if factor is None else FreeFloatingPlant(
            fixed.link, fixed.motor, cube.scaled(factor), "nominal"
        )  # fmt: skip
        loop = build_loop(
            plant, paper_controller("dsac"), output=paper_output(), trajectory=traj,
            ideal_model=paper_ideal_model(), duration=duration or PAPER.duration,
            q0=paper_initial_configuration(),
        )  # fmt: skip
        wall = time.perf_counter()
        try:
            res, diverged = run_loop(loop), None
        except SimulationDiverged as exc:
            res, diverged = exc.result, float(exc.time)
        wall = time.perf_counter() - wall
        mass = None if factor is None else cube.mass * factor
        row: dict[str, Any] = {
            "base": "fixed" if factor is None else f"{cube.name} x{factor:g}",
            "mass_kg": mass,
            "mass_ratio": None if mass is None else mass / arm_mass,
            "status": res.status,
            "diverged_at_s": diverged,
            "overshoot_m": corner_overshoots(res.t, res.x, traj.vertices, traj.change_times)
            if diverged is None
            else None,
            "peak_torque_Nm": float(np.abs(res.tau).max()),
            "wall_s": wall,
        }
        row.update(
            base_motion(res) if factor is not None else {"attitude_deg": 0.0, "drift_m": 0.0}
        )
        rows.append(row)
    return rows
