"""What compiling the optional C++ module costs: a fresh build, one job beside all the cores.

Each row is a fresh CMake build of ``fjmanip/steppers/_native`` into a temporary folder,
through ``setup.build_native`` (what ``pip install`` runs), timed from outside; the units'
columns are when each object file was written, in seconds from the build's start. It needs
the build requirements in the running environment (CMake, nanobind, ``libpinocchio[build]``:
``pip install cmake nanobind "libpinocchio[build]>=4,<5"``), which ``pip install`` otherwise
fetches into an isolated build environment; without them the suite says so and times
nothing. ``--repeat`` is ignored: one build per row takes minutes.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path
from typing import Any

from .common import table

ROOT = Path(__file__).resolve().parents[1]
UNITS = ("module.cpp", "algorithms_dynamics.cpp", "algorithms_kinematics.cpp")

_BUILD = """
import json, sys
from pathlib import Path
import setup
lines = []
ok = setup.build_native(Path(sys.argv[1]), Path(sys.argv[2]), log=lines.append,
                        jobs=int(sys.argv[3]))
print(json.dumps({"ok": ok, "log": lines}))
"""


def _setup_module() -> Any:
    """The project's ``setup.py`` as a module (``setup()`` itself only runs as __main__)."""
    spec = importlib.util.spec_from_file_location("fjmanip_setup", ROOT / "setup.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _build(jobs: int) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
        target, build_dir = Path(tmp) / f"_core{suffix}", Path(tmp) / "build"
        t0 = time.time()
        done = subprocess.run(
            [sys.executable, "-c", _BUILD, str(target), str(build_dir), str(jobs)],
            cwd=ROOT, capture_output=True, text=True, check=True,
        )  # fmt: skip
        wall = time.time() - t0
        outcome = json.loads(done.stdout.strip().splitlines()[-1])
        units = {}
        for unit in UNITS:
            found = list(build_dir.rglob(f"{unit}.o"))
            units[unit] = found[0].stat().st_mtime - t0 if found else None
        size = target.stat().st_size if target.is_file() else None
    return {"jobs": jobs, "ok": outcome["ok"], "log": outcome["log"], "wall_s": wall,
            "units_done_s": units, "module_bytes": size}  # fmt: skip


def run(repeat: int) -> dict[str, Any]:
    del repeat  # one build per row (see the module docstring)
    setup = _setup_module()  # the install's own lookups of the build requirements
    missing = [name for name, found in (
        ("cmake", setup.cmake_executable()),
        ("nanobind", setup.nanobind_cmake_dir()),
        ("libpinocchio[build]", [p for p in setup.cmeel_prefixes()
                                 if (Path(p) / "lib" / "cmake" / "pinocchio").is_dir()]),
    ) if not found]  # fmt: skip
    if missing:
        print(f"skipped: the build requirements {missing} are not installed here; "
              'pip install cmake nanobind "libpinocchio[build]>=4,<5"')  # fmt: skip
        return {"skipped": missing}
    cores = os.cpu_count() or 1
    records = [_build(1), _build(max(1, min(4, cores)))]
    rows = []
    for r in records:
        if not r["ok"]:
            print(f"the build with {r['jobs']} job(s) failed:", *r["log"], sep="\n")
        done = [r["units_done_s"][u] for u in UNITS]
        size = r["module_bytes"] / 1e6 if r["module_bytes"] else None
        rows.append([r["jobs"], r["wall_s"], *done, size])
    print(table(["jobs", "build (s)", *(f"{u} done (s)" for u in UNITS), "module (MB)"], rows))
    return {"cores": cores, "builds": records}
