"""Optional dependencies, imported where needed with an install hint when missing (private)."""

from __future__ import annotations

import importlib
from typing import Any

from .errors import OptionalDependencyError

__all__ = ["optional_import"]


def optional_import(module: str, extra: str) -> Any:
    """Import ``module``, or raise :class:`OptionalDependencyError` naming the pip extra.

    Parameters
    ----------
    module : str
        The module (e.g. ``"pandas"``).
    extra : str
        The fjmanip extra that installs it (e.g. ``"data"``).
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise OptionalDependencyError(module, extra) from exc
