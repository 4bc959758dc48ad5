"""The installed fjmanip against another build of it: same cases, same machine, one run.

The paper's nominal DSAC case (60 s, compiled engine) on the fixed base and on the
representative spacecraft ×100 (the cases of the ``floating`` suite), timed in fresh
interpreters that alternate between this installation and a reference one (in the order
A B, then B A), so that both see the same machine load. The reference is a directory
holding another fjmanip with its
compiled core, named by the environment variable ``FJMANIP_REFERENCE``; e.g. for the
commit before a change::

    git worktree add /tmp/ref-src <commit>
    pip wheel --no-deps -w /tmp/ref-wheel /tmp/ref-src
    python -m zipfile -e /tmp/ref-wheel/fjmanip-*.whl /tmp/ref
    FJMANIP_REFERENCE=/tmp/ref python -m benchmarks against --repeat 5

Without it the suite says so and times nothing.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

from .common import stats, table

_CASE = """
import json, time, warnings
warnings.simplefilter("ignore")
import fjmanip
from fjmanip.paper import paper_controller, paper_plant
from fjmanip.plant import FreeFloatingPlant, representative_spacecraft
plant = paper_plant("nominal")
if {free!r}:
    craft = representative_spacecraft(plant.link).scaled(100.0)
    plant = FreeFloatingPlant(plant.link, plant.motor, craft)
fjmanip.simulate(plant, paper_controller("dsac"), engine="compiled", duration=1.0)
t0 = time.perf_counter()
r = fjmanip.simulate(plant, paper_controller("dsac"), engine="compiled")
wall = time.perf_counter() - t0
print(json.dumps({{"wall": wall, "file": fjmanip.__file__, "engine": r.metadata["engine"],
                  "version": fjmanip.__version__, "samples": len(r)}}))
"""


def _one(free: bool, reference: str | None) -> dict[str, Any]:
    env = dict(os.environ)
    if reference is not None:
        env["PYTHONPATH"] = os.pathsep.join([reference, env.get("PYTHONPATH", "")])
    out = subprocess.run(
        [sys.executable, "-c", _CASE.format(free=free)],
        env=env, capture_output=True, text=True, check=True, cwd=Path(reference or ".").parent,
    )  # fmt: skip
    got: dict[str, Any] = json.loads(out.stdout.strip().splitlines()[-1])
    if reference is not None and not got["file"].startswith(str(Path(reference).resolve())):
        raise RuntimeError(f"the reference did not load: fjmanip came from {got['file']}")
    return got


def run(repeat: int) -> dict[str, Any]:
    """Time both builds on both bases, alternating; print the table and return the JSON."""
    reference = os.environ.get("FJMANIP_REFERENCE")
    if not reference:
        print("FJMANIP_REFERENCE is not set: nothing to compare against (see the docstring)")
        return {"skipped": "FJMANIP_REFERENCE not set"}
    reference = str(Path(reference).resolve())
    builds = {"this installation": None, "reference": reference}
    walls: dict[tuple[str, bool], list[float]] = {(b, f): [] for b in builds for f in (False, True)}
    files: dict[str, str] = {}
    for r in range(repeat):
        order = list(builds.items())
        if r % 2:  # ABBA: neither build always runs first
            order.reverse()
        for free in (False, True):
            for label, path in order:
                got = _one(free, path)
                if got["engine"] != "compiled":
                    raise RuntimeError(f"{label}: ran on the {got['engine']} engine")
                walls[(label, free)].append(got["wall"])
                files[label] = got["file"]
    rows, payload = [], {"reference": reference, "files": files, "cases": []}
    for label in builds:
        fixed = stats(walls[(label, False)])
        free = stats(walls[(label, True)])
        rows.append([label, fixed["median"], free["median"], free["median"] / fixed["median"]])
        payload["cases"].append({"build": label, "fixed_s": fixed, "free_s": free})
    print("the paper's nominal DSAC case, 60 s, compiled engine, wall s (median)")
    print(table(["build", "fixed base", "free base (3015 kg)", "free / fixed"], rows))
    this, ref = (payload["cases"][i]["fixed_s"]["median"] for i in (0, 1))
    print(f"fixed base, this installation / reference: {this / ref:.3f}")
    payload["fixed_ratio_to_reference"] = this / ref
    return payload
