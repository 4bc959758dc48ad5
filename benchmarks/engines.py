"""The loop engines side by side: the paper's 60 s case, per-step cost, many runs, n-link scaling.

1. The nominal DSAC 60 s case through ``fjmanip.simulate`` on the compiled engine (the
   default), on the Python engine (compiled stepper, then NumPy stepper), a naive NumPy
   loop and MuJoCo driven by the same controller, all on the same trajectory (max |Δq|
   against the compiled engine).
2. The compiled loop's cost per control sample against the compiled plant stepper alone
   (``NativeStepper.step_many``: RK4 steps in one call, no loop around them).
3. ``simulate_many`` on 1 and 2 threads over the same 100 short runs (throughput).
4. The compiled loop's cost per sample on planar chains of 2-64 joints, UR5 and Panda,
   joint-space and (where square) task-space outputs, with the fitted growth exponent.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import fjmanip
from fjmanip import DMSAC, DMSACGains, IdealModel, JointSpaceOutput, TaskSpaceOutput
from fjmanip.loop import PolylineTrajectory, build_loop, run_loop
from fjmanip.paper import (
    PAPER,
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_robot,
    paper_trajectory,
    plant_from_name,
)
from fjmanip.robot.chain import write_planar_chain
from fjmanip.steppers import make_stepper
from fjmanip.steppers.native import native_available

from . import naive
from .common import stats, table

CHAIN_SIZES = (2, 4, 8, 16, 32, 64)
#: simulate_many: how many runs, and their lengths (s): 5 s is the target's "short"; 1 s
#: shows where the per-run Python work (about 1.5 ms, GIL held) starts to dominate
MANY_RUNS, MANY_DURATIONS = 100, (5.0, 1.0)


def _paper_loop(duration: float = PAPER.duration) -> Any:
    robot = paper_robot()
    return build_loop(
        plant_from_name("nominal", robot), paper_controller("dsac"), output=paper_output(),
        trajectory=paper_trajectory(), ideal_model=paper_ideal_model(), duration=duration,
        q0=paper_initial_configuration(),
    )  # fmt: skip


def _paper_case(repeat: int) -> tuple[list[list[Any]], dict[str, Any]]:
    q0 = paper_initial_configuration()
    try:
        from .mujoco_plant import run_mujoco
    except ImportError:
        run_mujoco = None
    impls: dict[str, Any] = {
        "fjmanip.simulate, compiled engine": lambda: fjmanip.simulate(
            "paper_two_link", paper_controller("dsac")
        ),
        "Python engine, compiled stepper": lambda: fjmanip.simulate(
            "paper_two_link", paper_controller("dsac"), engine="python"
        ),
        "Python engine, NumPy stepper": lambda: fjmanip.simulate(
            "paper_two_link", paper_controller("dsac"), engine="python", backend="numpy"
        ),
        "naive NumPy loop": lambda: naive.run_dsac(q0, PAPER.duration, PAPER.control_period),
    }
    if run_mujoco is not None:
        impls["MuJoCo, same controller"] = lambda: run_mujoco(
            plant_from_name("nominal", paper_robot()), paper_controller("dsac"), q0,
            PAPER.duration, PAPER.control_period, 1,
        )  # fmt: skip
    times: dict[str, list[float]] = {k: [] for k in impls}
    qs: dict[str, np.ndarray] = {}
    for _ in range(repeat):
        for name, fn in impls.items():
            t0 = time.perf_counter()
            out = fn()
            times[name].append(time.perf_counter() - t0)
            qs[name] = (
                out.q if hasattr(out, "q") else (out["q"] if isinstance(out, dict) else out[1])
            )
    ref = qs["fjmanip.simulate, compiled engine"]
    rows, payload = [], {}
    base = stats(times["fjmanip.simulate, compiled engine"])["median"]
    for name in impls:
        st = stats(times[name])
        dq = float(np.abs(qs[name] - ref).max())
        rows.append([name, st["median"], f"{st['min']:.3f}-{st['max']:.3f}", st["median"] / base,
                     PAPER.duration / st["median"], dq])  # fmt: skip
        payload[name] = {"wall_time_s": st, "max_abs_dq_rad": dq}
    return rows, payload


def _per_step(repeat: int) -> dict[str, Any]:
    loop_us, step_us = [], []
    plant = plant_from_name("nominal", paper_robot())
    stepper = make_stepper(plant, PAPER.control_period, 1, "native")
    q0 = paper_initial_configuration()
    z = np.concatenate([q0, q0, np.zeros(4)])
    N = round(PAPER.duration / PAPER.control_period)
    for _ in range(repeat):
        r = run_loop(_paper_loop(), "compiled", profile=True)
        loop_us.append(1e6 * r.metadata["timing_s"]["compiled_loop"] / N)
        t0 = time.perf_counter()
        stepper.step_many(z, np.array([1.0, -0.5]), N)  # type: ignore[attr-defined]
        step_us.append(1e6 * (time.perf_counter() - t0) / N)
    a, b = stats(loop_us), stats(step_us)
    return {"loop_us": a, "stepper_us": b, "ratio": a["median"] / b["median"]}


def _many(repeat: int, duration: float) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for workers in (1, 2):
        walls = []
        for _ in range(repeat):
            loops = [_paper_loop(duration) for _ in range(MANY_RUNS)]
            t0 = time.perf_counter()
            results = fjmanip.simulate_many(loops, workers=workers)
            walls.append(time.perf_counter() - t0)
            assert all(getattr(r, "status", None) == "ok" for r in results)
        st = stats(walls)
        out[f"{workers} thread{'s' if workers > 1 else ''}"] = {
            "wall_time_s": st, "runs_per_s": MANY_RUNS / st["median"]
        }  # fmt: skip
    one, two = (out[k]["runs_per_s"] for k in ("1 thread", "2 threads"))
    out["speed-up"] = two / one
    return out


def _scaling_point(link: Any, output: Any, repeat: int) -> float:
    n = link.n
    plant = fjmanip.FlexibleJointPlant(
        link, fjmanip.MotorLayer(np.full(n, 0.5), fjmanip.LinearStiffness(np.full(n, 800.0)))
    )
    q0 = link.neutral() + 0.3
    x0 = output.position(link, q0)
    traj = PolylineTrajectory([x0, x0 + 0.01], durations=[1.0])
    steps, samples = 3000, []
    for _ in range(repeat):
        loop = build_loop(
            plant, DMSAC(DMSACGains(10.0, 10.0, 0.1, 1.0)), output=output, trajectory=traj,
            ideal_model=IdealModel.second_order(output.dim, 10.0, 0.9, output.alpha),
            duration=steps * 1e-3, q0=q0,
        )  # fmt: skip
        r = run_loop(loop, "compiled", profile=True)
        samples.append(1e6 * r.metadata["timing_s"]["compiled_loop"] / steps)
    return float(np.median(samples))


def _scaling(repeat: int) -> tuple[list[list[Any]], dict[str, Any]]:
    points: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in CHAIN_SIZES:
            link = fjmanip.load_robot(
                write_planar_chain(Path(tmp) / f"c{n}.urdf", np.ones(n), np.ones(n))
            )
            joint = _scaling_point(link, JointSpaceOutput().bind(link), repeat)
            p = {"robot": f"chain{n}", "n": n, "joint_us": joint}
            if n in (2, 3):
                comps = ("x", "y") if n == 2 else ("x", "y", "rz")
                p["task_us"] = _scaling_point(link, TaskSpaceOutput(comps), repeat)
            points.append(p)
    for name in ("ur5", "panda"):
        link = fjmanip.load_robot(name)
        p = {"robot": name, "n": link.n,
             "joint_us": _scaling_point(link, JointSpaceOutput().bind(link), repeat)}  # fmt: skip
        if link.n == 6:
            p["task_us"] = _scaling_point(
                link, TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz")), repeat
            )
        points.append(p)
    chains = [p for p in points if p["robot"].startswith("chain") and p["n"] >= 8]
    slope = float(np.polyfit(np.log([p["n"] for p in chains]),
                             np.log([p["joint_us"] for p in chains]), 1)[0])  # fmt: skip
    rows = [[p["robot"], p["n"], p["joint_us"], p.get("task_us", "")] for p in points]
    rows.append(["growth exponent (chains, n >= 8)", "", slope, ""])
    return rows, {"points": points, "exponent_joint": slope}


def run(repeat: int) -> dict[str, Any]:
    """Every comparison of the module docstring; the tables printed, the payload returned."""
    if not native_available():
        print("the compiled extension is not built: nothing to compare")
        return {"suite": "engines", "native": False}
    rows, paper = _paper_case(repeat)
    print("The paper's nominal DSAC case, 60 s at 1 kHz, on the same trajectory")
    print(table(["implementation", "wall s", "range", "time / compiled", "x real time",
                 "max |dq| vs compiled (rad)"], rows))  # fmt: skip
    step = _per_step(repeat)
    print()
    print(table(["per control sample", "us", "range"], [
        ["compiled loop (output, law, RK4 step, logging, checks)", step["loop_us"]["median"],
         f"{step['loop_us']['min']:.2f}-{step['loop_us']['max']:.2f}"],
        ["compiled plant stepper alone (one RK4 step)", step["stepper_us"]["median"],
         f"{step['stepper_us']['min']:.2f}-{step['stepper_us']['max']:.2f}"],
        ["ratio loop / stepper", step["ratio"], ""],
    ]))  # fmt: skip
    many = {f"{d:g} s": _many(repeat, d) for d in MANY_DURATIONS}
    mrows = []
    for label, m in many.items():
        for k in ("1 thread", "2 threads"):
            mrows.append([f"{label} runs, {k}", m[k]["wall_time_s"]["median"], m[k]["runs_per_s"]])
        mrows.append([f"{label} runs, speed-up 2 threads / 1", "", m["speed-up"]])
    print()
    print(table([f"simulate_many, {MANY_RUNS} runs", "wall s", "runs / s"], mrows))
    srows, scaling = _scaling(repeat)
    print()
    print("compiled loop, µs per control sample (DMSAC, RK4, reduced model)")
    print(table(["robot", "n", "joint-space output", "task-space output"], srows))
    return {
        "suite": "engines",
        "repeat": repeat,
        "paper_case": paper,
        "per_step": step,
        "simulate_many": many,
        "scaling": scaling,
        "notes": "all runs RK4 at h = 1 ms; per-step costs from the compiled engine's profile "
        "(the loop alone, reference and result assembly excluded); simulate_many runs "
        f"{MANY_RUNS} independent nominal DSAC loops of each length",
    }
