"""Cost growth with the number of joints: plant right-hand side and closed-loop step."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from fjmanip import (
    DMSAC,
    DMSACGains,
    FlexibleJointPlant,
    IdealModel,
    JointSpaceOutput,
    LinearStiffness,
    MotorLayer,
    PolylineTrajectory,
    load_robot,
    simulate,
)
from fjmanip.robot.chain import write_planar_chain
from fjmanip.steppers import make_stepper
from fjmanip.steppers.native import native_available

from .common import per_call, table

CHAIN_SIZES = (2, 4, 8, 16, 32, 64)
#: the plant steppers timed side by side (the compiled one only when it was built)
BACKENDS_MEASURED = ("numpy", "native") if native_available() else ("numpy",)


def _plant(link: Any, coupling: str) -> FlexibleJointPlant:
    n = link.n
    return FlexibleJointPlant(
        link, MotorLayer(np.full(n, 0.5), LinearStiffness(np.full(n, 800.0)), coupling=coupling)
    )


def _costs(link: Any, repeat: int) -> dict[str, Any]:
    n = link.n
    out: dict[str, Any] = {"n": n}
    rng = np.random.default_rng(0)
    for coupling in ("none", "rotor_bodies"):
        plant = _plant(link, coupling)
        z = rng.normal(size=4 * n) * 0.1
        acc = plant.acceleration_kernel(z)
        acc_out, tau = np.empty(2 * n), np.zeros(n)

        def one_rhs(a=acc, tau=tau, out=acc_out) -> None:
            a(tau, out)

        out[f"rhs_{coupling}_us"] = {k: 1e6 * x for k, x in per_call(one_rhs, 2000, repeat).items()}
        for backend in BACKENDS_MEASURED:
            stepper = make_stepper(plant, 1e-3, 1, backend)

            def one_step(s=stepper, z=z, tau=tau) -> None:
                s.step(z, tau)

            out[f"rk4_{coupling}_{backend}_us"] = {
                k: 1e6 * x for k, x in per_call(one_step, 500, repeat).items()
            }
        q0 = link.neutral() + 0.1
        traj = PolylineTrajectory([q0, q0 + 0.05], durations=[1.0])
        steps = 3000  # shorter runs spread widely (first-touch and start-up effects)
        samples = []
        for _ in range(repeat):
            r = simulate(
                link,
                DMSAC(DMSACGains(10.0, 10.0, 0.1, 1.0)),
                plant=plant,
                output=JointSpaceOutput(alpha=0.5),
                ideal_model=IdealModel.second_order(link.n, 10.0, 0.9, 0.5),
                trajectory=traj,
                duration=steps * 1e-3,
                q0=q0,
                profile=True,
            )
            loop = sum(v for k, v in r.metadata["timing_s"].items() if k != "reference")
            samples.append(1e6 * loop / steps)
        out[f"step_{coupling}_us"] = {
            "median": float(np.median(samples)),
            "min": float(np.min(samples)),
            "max": float(np.max(samples)),
        }
    return out


def _exponent(ns: list[int], us: list[float]) -> float:
    """Slope of log(cost) against log(n) over the chains with n >= 8."""
    sel = [i for i, n in enumerate(ns) if n >= 8]
    return float(np.polyfit(np.log([ns[i] for i in sel]), np.log([us[i] for i in sel]), 1)[0])


def run(repeat: int) -> dict[str, Any]:
    """Planar chains of 2..64 joints and the example-robot-data arms."""
    rows, points = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for n in CHAIN_SIZES:
            # 1 m, 1 kg links: elastic modes stay near 60 rad/s at every n, so RK4 at
            # 1 ms is stable and every chain runs the same closed loop
            path = write_planar_chain(Path(tmp) / f"chain{n}.urdf", np.ones(n), np.ones(n))
            c = _costs(load_robot(path), repeat)
            c["robot"] = f"chain{n}"
            points.append(c)
    for name in ("ur5", "panda"):
        c = _costs(load_robot(name), repeat)
        c["robot"] = name
        points.append(c)
    chains = [p for p in points if p["robot"].startswith("chain")]
    ns = [p["n"] for p in chains]
    keys = ["rhs_none_us", "rhs_rotor_bodies_us"]
    heads = ["rhs reduced", "rhs full"]
    for coupling, label in (("none", "reduced"), ("rotor_bodies", "full")):
        for backend in BACKENDS_MEASURED:
            keys.append(f"rk4_{coupling}_{backend}_us")
            heads.append(f"RK4 {label} {backend}")
    keys += ["step_none_us", "step_rotor_bodies_us"]
    heads += ["step reduced", "step full"]
    fits = {key: _exponent(ns, [p[key]["median"] for p in chains]) for key in keys}
    for p in points:
        rows.append([p["robot"], p["n"], *(p[k]["median"] for k in keys)])
    rows.append(["growth exponent (n >= 8)", "", *(fits[k] for k in keys)])
    print("µs per call; 'step' is one closed-loop control sample with the default stepper")
    print(table(["robot", "n", *heads], rows))
    return {
        "suite": "scaling",
        "repeat": repeat,
        "points": points,
        "exponents": fits,
        "step_backend": "native" if native_available() else "numpy",
        "notes": "rhs: one acceleration evaluation of the NumPy kernel (reduced (1)-(2): "
        "one ABA on n joints; full coupled model: one ABA on the 2n-joint rotor-body tree); "
        "rk4: one RK4 plant step per backend; step: "
        "one closed-loop control sample with DMSAC and a joint-space output "
        "(output, controller, one RK4 step, logging and checks, from the loop's "
        "timing profile), over a 3000-sample run",
    }
