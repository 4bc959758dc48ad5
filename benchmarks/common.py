"""Timing, machine description, tables and JSON output shared by the suites."""

from __future__ import annotations

import json
import os
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from fjmanip.io import atomic_write_text
from fjmanip.versions import versions


def machine() -> dict[str, Any]:
    """Where the numbers were measured."""
    info: dict[str, Any] = {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "versions": versions(),
    }
    try:
        import mujoco

        info["versions"]["mujoco"] = mujoco.__version__
    except ImportError:
        info["versions"]["mujoco"] = None
    return info


def stats(samples: Sequence[float]) -> dict[str, float]:
    """Median and spread of repeated measurements."""
    s = sorted(samples)
    return {
        "median": statistics.median(s),
        "min": s[0],
        "max": s[-1],
        "stdev": statistics.stdev(s) if len(s) > 1 else 0.0,
        "repeats": len(s),
    }


def time_call(fn: Callable[[], Any], repeat: int) -> tuple[dict[str, float], Any]:
    """Wall time of ``fn()`` over ``repeat`` calls; returns (stats, last result)."""
    out = None
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        samples.append(time.perf_counter() - t0)
    return stats(samples), out


def per_call(fn: Callable[[], Any], number: int, repeat: int) -> dict[str, float]:
    """Seconds per call of ``fn``, from ``repeat`` blocks of ``number`` calls."""
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - t0) / number)
    return stats(samples)


def table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A plain-text table."""
    cells = [[str(h) for h in headers]] + [[_fmt(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def write_json(path: Path, payload: dict[str, Any]) -> None:
    """Write a suite's results (with the machine description) atomically."""
    payload = {"machine": machine(), **payload}
    atomic_write_text(path, json.dumps(payload, indent=2))
