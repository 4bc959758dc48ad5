"""fjmanip against a naive NumPy implementation and MuJoCo, on the same work."""

from __future__ import annotations

from typing import Any

import numpy as np

from fjmanip import simulate
from fjmanip.paper import (
    PAPER,
    paper_controller,
    paper_initial_configuration,
    paper_robot,
    plant_from_name,
)
from fjmanip.steppers import RK4Stepper, make_stepper
from fjmanip.steppers.native import native_available

from . import naive
from .common import per_call, stats, table

STEP_CALLS = 5000  # calls per timed block of the physics-step comparison


def _fjmanip(plant_name: str, backend: str) -> tuple[float, np.ndarray]:
    robot = paper_robot()
    r = simulate(
        robot,
        paper_controller("dsac"),
        plant=plant_from_name(plant_name, robot),
        duration=PAPER.duration,
        q0=paper_initial_configuration(),
        backend=backend,
    )
    return r.metadata["wall_time_s"], r.q


def _physics_steps(repeat: int, have_mujoco: bool) -> dict[str, dict[str, float]]:
    """One RK4 step of the plant alone (h = 1 ms, τ held), µs per call, side by side."""
    rng = np.random.default_rng(0)
    q0 = paper_initial_configuration()
    x = np.concatenate([q0, rng.normal(size=2) * 0.1, q0 + 0.01, rng.normal(size=2) * 0.1])
    tau = np.array([3.0, -1.0])
    h = PAPER.control_period
    calls: dict[str, Any] = {}
    for plant in ("nominal", "nonlinear:consistent"):
        fjp = plant_from_name(plant, paper_robot())
        stepper = make_stepper(fjp, h, 1)  # the default: compiled when built
        z = np.concatenate([x[0:2], x[4:6], x[2:4], x[6:8]])  # fjmanip order [q, qm, dq, dqm]
        calls[f"{plant} fjmanip"] = lambda s=stepper, z=z: s.step(z, tau)
        if native_available():
            py = RK4Stepper(fjp, h, 1)
            calls[f"{plant} fjmanip-numpy"] = lambda s=py, z=z: s.step(z, tau)
        if plant == "nominal":
            calls[f"{plant} naive"] = lambda: naive.rk4_step(x, tau, h)
        if have_mujoco:
            import mujoco

            from .mujoco_plant import build

            mp = build(fjp, h, rotors_on_links=plant != "nominal")
            mp.data.qpos[mp.jq], mp.data.qpos[mp.jm] = x[:2], x[4:6]
            mp.data.ctrl[:] = tau
            calls[f"{plant} mujoco"] = (mp, lambda mp=mp: mujoco.mj_step(mp.model, mp.data))
    samples: dict[str, list[float]] = {k: [] for k in calls}
    for _ in range(repeat):  # interleaved, like the whole runs
        for key, c in calls.items():
            if isinstance(c, tuple):
                mp, fn = c
                with mp.callbacks():
                    st = per_call(fn, STEP_CALLS, 1)
            else:
                st = per_call(c, STEP_CALLS, 1)
            samples[key].append(1e6 * st["median"])
    return {k: stats(v) for k, v in samples.items()}


def run(repeat: int) -> dict[str, Any]:
    """Nominal DSAC (and the coupled nonlinear plant in MuJoCo), interleaved repeats."""
    try:
        from .mujoco_plant import run_mujoco

        have_mujoco = True
    except ImportError:
        have_mujoco = False
    q0 = paper_initial_configuration()
    times: dict[str, list[float]] = {}
    agreement: dict[str, float] = {}
    numpy_row = ["fjmanip-numpy"] if native_available() else []
    work = [("nominal", impl) for impl in ["fjmanip", *numpy_row, "naive"]]
    if have_mujoco:
        work += [("nominal", "mujoco")]
        work += [("nonlinear:consistent", impl) for impl in ["fjmanip", *numpy_row, "mujoco"]]
    ref: dict[str, np.ndarray] = {}
    import time

    for _ in range(repeat):
        for plant, impl in work:
            if impl == "fjmanip":
                wall, q = _fjmanip(plant, "auto")
                ref[plant] = q
            elif impl == "fjmanip-numpy":
                wall, q = _fjmanip(plant, "numpy")
            elif impl == "naive":
                t0 = time.perf_counter()
                _, q, _ = naive.run_dsac(q0, PAPER.duration, PAPER.control_period)
                wall = time.perf_counter() - t0
            else:
                fjp = plant_from_name(plant, paper_robot())
                out = run_mujoco(
                    fjp,
                    paper_controller("dsac"),
                    q0,
                    PAPER.duration,
                    PAPER.control_period,
                    1,
                    rotors_on_links=plant != "nominal",
                )
                wall, q = out["wall_time_s"], out["q"]
            times.setdefault(f"{plant} {impl}", []).append(wall)
            if impl != "fjmanip":
                agreement[f"{plant} {impl}"] = float(np.abs(q - ref[plant]).max())
    results = {k: stats(v) for k, v in times.items()}
    rows = []
    for key, st in results.items():
        plant = key.rsplit(" ", 1)[0]
        base = results[f"{plant} fjmanip"]["median"]
        rows.append(
            [
                key,
                st["median"],
                f"{st['min']:.2f}-{st['max']:.2f}",
                st["median"] / base,
                agreement.get(key, 0.0),
            ]
        )
    print(
        table(["60 s DSAC run", "wall s", "range", "time / fjmanip", "max |dq| vs fjmanip"], rows)
    )
    steps = _physics_steps(repeat, have_mujoco)
    step_rows = []
    for key, st in steps.items():
        base = steps[f"{key.rsplit(' ', 1)[0]} fjmanip"]["median"]
        step_rows.append(
            [key, st["median"], f"{st['min']:.2f}-{st['max']:.2f}", st["median"] / base]
        )
    print()
    print(table(["one RK4 plant step (h = 1 ms)", "us", "range", "time / fjmanip"], step_rows))
    return {
        "suite": "baselines",
        "repeat": repeat,
        "wall_time_s": results,
        "physics_step_us": steps,
        "max_abs_dq_rad": agreement,
        "mujoco_available": have_mujoco,
        "fjmanip_backend": "native" if native_available() else "numpy",
        "notes": "'fjmanip' is the default (compiled stepper when built), 'fjmanip-numpy' "
        "the NumPy stepper; same controller class, ideal model and trajectory in every loop; "
        "RK4 with h = 1 ms everywhere; MuJoCo's rotors hang on the world for "
        "the reduced model and ride on the links for the coupled one",
    }
