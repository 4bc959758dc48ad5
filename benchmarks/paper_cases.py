"""The paper's six 60 s cases through fjmanip.simulate: wall time, memory, per-step split."""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Any

from fjmanip import SimulationDiverged, simulate
from fjmanip.paper import PAPER, paper_controller, paper_initial_configuration, paper_robot
from fjmanip.paper.benchmark import ALL_CASES
from fjmanip.steppers.native import native_available

from .common import table, time_call

_MEMORY_PROBE = """
import json, sys, tracemalloc
from fjmanip import SimulationDiverged, simulate
from fjmanip.paper import paper_controller, paper_initial_configuration, paper_robot
plant, ctrl, duration = sys.argv[1], sys.argv[2], float(sys.argv[3])
robot = paper_robot()
controller = paper_controller(ctrl)
q0 = paper_initial_configuration()
tracemalloc.start()
try:
    r = simulate(robot, controller, plant=plant, duration=duration, q0=q0)
except SimulationDiverged as e:
    r = e.result
peak = tracemalloc.get_traced_memory()[1]
tracemalloc.stop()
logged = sum(v.nbytes for v in r.signals.values()) + sum(
    v.nbytes for v in r.controller_log.values())
print(json.dumps({"peak_bytes": peak, "logged_bytes": logged, "samples": len(r)}))
"""


def _run(plant: str, ctrl: str, profile: bool = False, engine: str = "auto") -> Any:
    try:
        return simulate(
            paper_robot(),
            paper_controller(ctrl),
            plant=plant,
            duration=PAPER.duration,
            q0=paper_initial_configuration(),
            profile=profile,
            engine=engine,
        )
    except SimulationDiverged as exc:
        return exc.result


def _memory(plant: str, ctrl: str, duration: float) -> dict[str, Any]:
    out = subprocess.run(
        [sys.executable, "-c", _MEMORY_PROBE, plant, ctrl, str(duration)],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout)


def run(repeat: int) -> dict[str, Any]:
    """Measure every case; return the JSON payload and print the table."""
    rows, cases = [], []
    for plant, ctrl in ALL_CASES:
        wall, res = time_call(lambda p=plant, c=ctrl: _run(p, c), repeat)
        # the split of a sample's cost by part comes from the Python engine's profile
        prof = _run(plant, ctrl, profile=True, engine="python").metadata["timing_s"]
        steps = len(res)
        split_us = {k: 1e6 * v / steps for k, v in prof.items()}
        full = _memory(plant, ctrl, PAPER.duration)
        peak_mb = full["peak_bytes"] / 2**20
        per_sample = full["logged_bytes"] / max(1, full["samples"])
        cases.append(
            {
                "plant": plant,
                "controller": ctrl,
                "status": res.status,
                "samples": steps,
                "wall_time_s": wall,
                "per_step_us": split_us,
                "peak_traced_MB": peak_mb,
                "logged_bytes": full["logged_bytes"],
                "logged_bytes_per_sample": per_sample,
            }
        )
        rows.append(
            [
                f"{plant} {ctrl}",
                res.status,
                wall["median"],
                f"{wall['min']:.2f}-{wall['max']:.2f}",
                1e6 * wall["median"] / steps,
                split_us["plant"],
                split_us["controller"],
                split_us["output"],
                split_us["logging_and_checks"],
                split_us["reference"],
                peak_mb,
                full["logged_bytes"] / 2**20,
                per_sample,
            ]
        )
    print(
        table(
            [
                "case",
                "status",
                "wall s",
                "range",
                "us/step",
                "plant",
                "controller",
                "output",
                "log+checks",
                "reference",
                "peak MB",
                "logged MB",
                "B/sample",
            ],
            rows,
        )
    )
    return {
        "suite": "paper_cases",
        "repeat": repeat,
        "cases": cases,
        "backend": "native" if native_available() else "numpy",
        "notes": "default plant stepper (compiled when built); per-step split from one run "
        "with simulate(profile=True); peak memory is "
        "the peak of Python/NumPy allocations traced by tracemalloc during simulate() "
        "in a fresh process (a separate, slower run); logged bytes are the result's "
        "arrays plus the controller's logs",
    }
