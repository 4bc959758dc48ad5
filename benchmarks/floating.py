"""What a free-floating base costs: the Lie-group step against the fixed-base steps, and runs.

Per arm and coupling, one plant step (1 ms) of the free-floating plant (RKMK4: the NumPy
:class:`fjmanip.steppers.LieRK4Stepper` and, when built, the compiled one) beside the same
arm's fixed-base RK4 (NumPy and compiled); then the paper's nominal DSAC case (60 s)
through ``fjmanip.simulate`` on the fixed base and on the representative spacecraft ×100,
each on the compiled and the Python engines, with the free base's cost against the fixed
base's on the same engine.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

import fjmanip
from fjmanip.paper import paper_controller, paper_plant
from fjmanip.plant import FreeFloatingPlant, representative_spacecraft
from fjmanip.steppers import LieRK4Stepper, make_stepper
from fjmanip.steppers.native import native_available, native_floating_plant

from .common import per_call, table, time_call

#: the fixed-base steppers timed beside the Lie-group one
FIXED_BACKENDS = ("numpy", "native") if native_available() else ("numpy",)


def _arms() -> list[tuple[str, Any]]:
    paper = paper_plant("nominal")
    ur5 = fjmanip.plant.flexible_arm("ur5")
    return [("paper's arm", paper), ("UR5", ur5)]


def _us(fn: Any, repeat: int) -> dict[str, float]:
    return {k: 1e6 * v for k, v in per_call(fn, 500, repeat).items()}


def _step_costs(repeat: int) -> list[dict[str, Any]]:
    rows = []
    rng = np.random.default_rng(0)
    for label, fixed in _arms():
        for coupling in ("none", "rotor_bodies"):
            motor = dataclasses.replace(fixed.motor, coupling=coupling)
            base = fjmanip.FlexibleJointPlant(fixed.link, motor)
            free = FreeFloatingPlant(fixed.link, motor)
            n = fixed.n
            q = rng.uniform(-0.5, 0.5, n)
            z_free = free.initial_state(q, 0.1 * rng.normal(size=n))
            z_fixed = z_free[: 4 * n].copy()
            tau = 0.1 * rng.normal(size=n)
            row: dict[str, Any] = {"arm": label, "n": n, "coupling": coupling}
            lie = LieRK4Stepper(free, 1e-3, 1)
            row["lie_us"] = _us(lambda s=lie, z=z_free, u=tau: s.step(z, u), repeat)
            if native_available():
                lc = native_floating_plant(free, 1e-3, 1)
                row["lie_compiled_us"] = _us(lambda s=lc, z=z_free, u=tau: s.step(z, u), repeat)
            for backend in FIXED_BACKENDS:
                st = make_stepper(base, 1e-3, 1, backend)
                row[f"{backend}_us"] = _us(lambda s=st, z=z_fixed, u=tau: s.step(z, u), repeat)
            rows.append(row)
    return rows


def _runs(repeat: int) -> list[dict[str, Any]]:
    fixed = paper_plant("nominal")
    craft = representative_spacecraft(fixed.link).scaled(100.0)
    free = FreeFloatingPlant(fixed.link, fixed.motor, craft)
    engines = ("compiled", "python") if native_available() else ("python",)
    cases = [
        *(("fixed base", e, fixed) for e in engines),
        *((f"free base ({craft.mass:.4g} kg)", e, free) for e in engines),
    ]
    out = []
    for label, engine, plant in cases:

        def one(p: Any = plant, e: str = engine) -> Any:
            return fjmanip.simulate(p, paper_controller("dsac"), engine=e)

        st, res = time_call(one, repeat)
        out.append(
            {
                "case": label,
                "engine": res.metadata["engine"],
                "backend": res.metadata["backend"],
                "wall_s": st,
            }
        )
    return out


def run(repeat: int) -> dict[str, Any]:
    """Step costs per arm and coupling, and the paper's 60 s case on each base."""
    steps = _step_costs(repeat)
    compiled = native_available()
    heads = ["arm", "n", "coupling", "free base: Lie RKMK4",
             *(["free base: RKMK4 compiled"] if compiled else []),
             *(f"fixed: RK4 {b}" for b in FIXED_BACKENDS), "Lie / fixed numpy"]  # fmt: skip
    rows = [[r["arm"], r["n"], r["coupling"], r["lie_us"]["median"],
             *([r["lie_compiled_us"]["median"]] if compiled else []),
             *(r[f"{b}_us"]["median"] for b in FIXED_BACKENDS),
             r["lie_us"]["median"] / r["numpy_us"]["median"]] for r in steps]  # fmt: skip
    print("µs per plant step (1 ms), median of the repeats")
    print(table(heads, rows))
    runs = _runs(repeat)
    print("\nthe paper's nominal DSAC case, 60 s, through fjmanip.simulate")
    fixed_s = {r["engine"]: r["wall_s"]["median"] for r in runs if r["case"] == "fixed base"}
    for r in runs:
        r["against_fixed_base"] = r["wall_s"]["median"] / fixed_s[r["engine"]]
    heads = ["case", "engine", "stepper", "wall s (median)", "real-time factor",
             "against the fixed base, same engine"]  # fmt: skip
    body = [[r["case"], r["engine"], r["backend"], r["wall_s"]["median"],
             60.0 / r["wall_s"]["median"], r["against_fixed_base"]] for r in runs]  # fmt: skip
    print(table(heads, body))
    return {
        "suite": "floating",
        "repeat": repeat,
        "steps": steps,
        "runs": runs,
        "notes": "lie: one RKMK4 step of the free-floating plant (ABA on the free-flyer tree "
        "per stage, SE(3) exponential and its Jacobian), NumPy and compiled; fixed: one RK4 "
        "step of the same arm on a fixed base; runs: wall time of fjmanip.simulate for the "
        "paper's 60 s case, and its ratio to the fixed base's on the same engine",
    }
