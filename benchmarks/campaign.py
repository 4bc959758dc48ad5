"""Campaign throughput and cost per run, beside the bare loops of the same runs.

The same 24 loops: one after the other with no campaign machinery (``run_loop``), through
``simulate_many`` on 1 and 2 threads, and as a campaign inline (1 worker) without and with
a folder (the SQLite run store, one synced transaction per run), on 2 local processes and
on a Dask local cluster of 2 workers. The last column is the cost of a run against the
bare loop's (a campaign of 1 worker: its wall time over the bare loops').
"""

from __future__ import annotations

import tempfile
import time
from typing import Any

import numpy as np

from fjmanip.api import simulate_many
from fjmanip.campaign import PaperStudy, ParameterSpace, Uniform, campaign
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
    many: dict[str, list[float]] = {"simulate_many, 1 thread": [], "simulate_many, 2 threads": []}
    for _ in range(repeat):
        for name, threads in (("simulate_many, 1 thread", 1), ("simulate_many, 2 threads", 2)):
            t0 = time.perf_counter()
            loops = [study.build(p, i) for i, p in enumerate(space.points())]
            simulate_many(loops, workers=threads)
            many[name].append(time.perf_counter() - t0)
    modes: list[tuple[str, dict[str, Any]]] = [
        ("campaign, 1 worker", {"workers": 1}),
        ("campaign, 1 worker, folder", {"workers": 1, "folder": True}),
        ("campaign, 2 workers", {"workers": 2}),
    ]
    try:
        import distributed  # noqa: F401

        modes.append(("campaign, Dask LocalCluster, 2 workers", {"executor": "dask", "workers": 2}))
    except ImportError:
        print("(dask not installed: pip install 'fjmanip[dask]'; its row is skipped)")
    results: dict[str, Any] = {"bare loops (run_loop)": stats(plain)}
    results.update({name: stats(w) for name, w in many.items()})
    for name, kw in modes:
        walls = []
        for _ in range(repeat):
            folder = kw.pop("folder", False) or None
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                campaign(study, space, tmp if folder else None, progress=False, **kw)
                walls.append(time.perf_counter() - t0)
            if folder:
                kw["folder"] = True
        results[name] = stats(walls)
    base = results["bare loops (run_loop)"]["median"]
    rows = []
    for name, s in results.items():
        rate = RUNS / s["median"]
        single = name in ("campaign, 1 worker", "campaign, 1 worker, folder")
        rows.append([name, s["median"], f"{s['min']:.2f}-{s['max']:.2f}", rate, base / s["median"],
                     f"{s['median'] / base:.3f}" if single else "—"])  # fmt: skip
    print(f"{RUNS} runs of {DURATION:g} s (paper arm, DSAC and DMSAC, k swept)")
    print(table(["mode", "wall s", "range", "runs/s", "speed-up", "cost / bare loop"], rows))
    per_run = base / RUNS
    dask_s = results.get("campaign, Dask LocalCluster, 2 workers", {}).get("median")
    setup = dask_s - RUNS * per_run / 2 if dask_s else None
    print(
        f"\nper-run cost {per_run:.3f} s; a cluster of W workers runs N such runs in about "
        f"N x {per_run:.3f} s / W"
        + (f" + {setup:.1f} s of cluster start and scheduling measured here" if setup else "")
    )
    scale = _at_scale() if "campaign, Dask LocalCluster, 2 workers" in results else None
    return {
        "runs": RUNS,
        "duration_s": DURATION,
        "modes": results,
        "per_run_s": per_run,
        "dask_fixed_cost_s": setup,
        "at_scale": scale,
    }


SHORT_RUNS, SHORT_DURATION, HUGE = 2000, 0.5, 100_000


def _at_scale() -> dict[str, Any]:
    """Many short runs, 2 local processes beside a running 2-worker Dask cluster.

    And the time a 100 000-run campaign on that cluster takes to return its first row.
    """
    import distributed

    from fjmanip.campaign.executors import iter_dask
    from fjmanip.campaign.runner import _todo

    study = PaperStudy(duration=SHORT_DURATION).prepare()
    short = ParameterSpace(random={"stiffness_scale": Uniform(0.7, 1.3)}, samples=SHORT_RUNS)
    t0 = time.perf_counter()
    campaign(study, short, None, workers=2, progress=False)
    local = time.perf_counter() - t0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:  # fmt: skip
        t0 = time.perf_counter()
        campaign(study, short, None, executor="dask", scheduler=cluster.scheduler_address,
                 progress=False)  # fmt: skip
        dask = time.perf_counter() - t0
        huge = ParameterSpace(random={"stiffness_scale": Uniform(0.7, 1.3)}, samples=HUGE)
        t0 = time.perf_counter()
        rows = iter_dask(_todo(huge.iter_points(), np.empty(0, np.int64)), (study, 0, None), 2,
                         cluster.scheduler_address, HUGE)  # fmt: skip
        next(rows)
        first = time.perf_counter() - t0
        rows.close()
    print(f"\n{SHORT_RUNS} runs of {SHORT_DURATION:g} s on 2 workers (a running cluster):")
    print(table(["mode", "wall s", "runs/s"], [
        ["campaign, 2 local processes", local, SHORT_RUNS / local],
        ["campaign, Dask cluster (batched)", dask, SHORT_RUNS / dask],
    ]))  # fmt: skip
    print(f"a {HUGE}-run campaign on that cluster returned its first row after {first:.2f} s")
    return {"runs": SHORT_RUNS, "duration_s": SHORT_DURATION, "local_s": local, "dask_s": dask,
            "huge_runs": HUGE, "first_row_s": first}  # fmt: skip
