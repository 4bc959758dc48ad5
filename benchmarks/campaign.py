"""Campaign throughput: runs per second with 1 and 2 local workers and on Dask.

Runs per second on 1 and 2 local workers and a Dask local
cluster, the overhead per run against a plain simulate loop, and a cluster estimate.
"""

from __future__ import annotations

import time
from typing import Any

from fjmanip.campaign import PaperStudy, ParameterSpace, campaign
from fjmanip.loop.engine import run_loop

from .common import stats, table

RUNS = 24
DURATION = 20.0  # s of simulated time per run (20 000 samples)


def _space() -> ParameterSpace:
    k = [300.0 + 50.0 * i for i in range(RUNS // 2)]  # all stable: every run is full length
    return ParameterSpace(grid={"controller": ["dsac", "dmsac"], "stiffness": k})


def run(repeat: int) -> dict[str, Any]:
    space = _space()
    study = PaperStudy(duration=DURATION).prepare(space)
    plain = []
    for _ in range(repeat):  # the same runs, one after the other, no campaign machinery
        t0 = time.perf_counter()
        for i, p in enumerate(space.points()):
            run_loop(study.build(p, i))
        plain.append(time.perf_counter() - t0)
    modes: list[tuple[str, dict[str, Any]]] = [
        ("local, 1 worker", {"workers": 1}),
        ("local, 2 workers", {"workers": 2}),
    ]
    try:
        import distributed  # noqa: F401

        modes.append(("dask LocalCluster, 2 workers", {"executor": "dask", "workers": 2}))
    except ImportError:
        print("(dask not installed: pip install 'fjmanip[dask]'; its row is skipped)")
    results: dict[str, Any] = {"plain loop": stats(plain)}
    for name, kw in modes:
        walls = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            campaign(study, space, None, progress=False, **kw)
            walls.append(time.perf_counter() - t0)
        results[name] = stats(walls)
    base = results["plain loop"]["median"]
    rows = []
    for name, s in results.items():
        rate = RUNS / s["median"]
        overhead = (s["median"] - base) / RUNS if name == "local, 1 worker" else None
        rows.append([name, s["median"], f"{s['min']:.2f}-{s['max']:.2f}", rate, base / s["median"],
                     "—" if overhead is None else f"{1e3 * overhead:.1f} ms"])  # fmt: skip
    print(f"{RUNS} runs of {DURATION:g} s (paper arm, DSAC and DMSAC, k swept)")
    print(table(["mode", "wall s", "range", "runs/s", "speed-up", "overhead / run"], rows))
    per_run = base / RUNS
    dask_s = results.get("dask LocalCluster, 2 workers", {}).get("median")
    setup = dask_s - RUNS * per_run / 2 if dask_s else None
    print(
        f"\nper-run cost {per_run:.3f} s; a cluster of W workers runs N such runs in about "
        f"N x {per_run:.3f} s / W"
        + (f" + {setup:.1f} s of cluster start and scheduling measured here" if setup else "")
    )
    return {
        "runs": RUNS,
        "duration_s": DURATION,
        "modes": results,
        "per_run_s": per_run,
        "dask_fixed_cost_s": setup,
    }
