"""Versions of fjmanip and its main dependencies, recorded in every result."""

from __future__ import annotations

import functools
import importlib.metadata as md
import platform

import pinocchio as pin

__all__ = ["versions"]

_PACKAGES = ("fjmanip", "numpy", "scipy", "example-robot-data")


def versions() -> dict[str, str]:
    """Versions of Python, Pinocchio, fjmanip, NumPy, SciPy and example-robot-data."""
    return dict(_versions())


@functools.lru_cache(maxsize=1)
def _versions() -> dict[str, str]:
    """Looked up once per process (installed versions do not change while it runs)."""
    out = {"python": platform.python_version(), "pinocchio": str(pin.__version__)}
    for pkg in _PACKAGES:
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "unknown"
    return out
