"""Off-nominal events on both engines, side by side.

A payload captured, a stiffness ramp (the plant rebuilt at every sample of it), torque
saturation and measurement noise, each at 1 s of a 3 s run of the paper's arm, with DSAC
and with De Luca's dynamic feedback (the law that the robustness comparison needed events
on the compiled engine for: its Python engine runs minutes per 60 s case). Interleaved
repeats; the wall times, their ratio and max |Δq| between the engines' trajectories.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

import fjmanip
from fjmanip.loop import build_loop, run_loop
from fjmanip.paper import (
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_robot,
    paper_trajectory,
    plant_from_name,
)
from fjmanip.paper.compare import design_controllers
from fjmanip.steppers.native import native_available

from .common import stats, table

DURATION = 3.0  # s, the events at 1 s
#: The events, by label.
EVENT_SETS: dict[str, tuple[Any, ...]] = {
    "payload 3 kg": (fjmanip.PayloadCapture(time=1.0, mass=3.0),),
    "stiffness ramp to 40 % over 1 s": (fjmanip.StiffnessChange(time=1.0, factor=0.4, ramp=1.0),),
    "|tau_i| <= 30 N m": (fjmanip.TorqueSaturation(limit=30.0, time=1.0),),
    "noise 1e-4 rad, 1e-3 rad/s": (
        fjmanip.MeasurementNoise(std_q=1e-4, std_dq=1e-3, seed=0, time=1.0),
    ),
}
LAWS = ("dsac", "dynamic_feedback_linearization")


def run(repeat: int) -> dict[str, Any]:
    """Every event set with every law on both engines; the table printed, the payload returned."""
    if not native_available():
        print("the compiled extension is not built: nothing to compare")
        return {"suite": "events", "native": False}
    make = design_controllers(duration=DURATION)
    rows, payload = [], {}
    for label, events in EVENT_SETS.items():
        for law in LAWS:
            walls: dict[str, list[float]] = {"compiled": [], "python": []}
            qs = {}
            for _ in range(repeat):
                for engine in walls:  # interleaved
                    loop = build_loop(
                        plant_from_name("nominal", paper_robot()), make[law](),
                        output=paper_output(), trajectory=paper_trajectory(),
                        ideal_model=paper_ideal_model(), duration=DURATION,
                        q0=paper_initial_configuration(), events=events,
                    )  # fmt: skip
                    t0 = time.perf_counter()
                    r = run_loop(loop, engine)
                    walls[engine].append(time.perf_counter() - t0)
                    qs[engine] = r.q
            c, p = stats(walls["compiled"]), stats(walls["python"])
            dq = float(np.abs(qs["compiled"] - qs["python"]).max())
            rows.append([label, law, c["median"], p["median"], p["median"] / c["median"], dq])
            payload[f"{label}, {law}"] = {"compiled_s": c, "python_s": p, "max_abs_dq_rad": dq}
    print(f"off-nominal events at 1 s of a {DURATION:g} s run of the paper's arm, both engines")
    print(table(["events", "law", "compiled s", "python s", "python / compiled",
                 "max |dq| between them (rad)"], rows))  # fmt: skip
    return {
        "suite": "events",
        "repeat": repeat,
        "runs": payload,
        "notes": "wall time of run_loop on each engine (the loop built outside the timing); "
        "the stiffness ramp rebuilds the compiled plant at each of its 1000 samples",
    }
