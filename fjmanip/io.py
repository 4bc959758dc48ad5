"""Atomic file writes and JSON conversion, shared by every stage that writes files.

A file is written to a temporary file in its folder, flushed to disk and renamed over
the target, so a crash never leaves a half-written file (POSIX ``rename`` is atomic).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = ["atomic_write_bytes", "atomic_write_text", "to_jsonable"]


def _atomic_write(path: Path, write: Callable[[IO[Any]], object], mode: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp makes the file private (0600); give it the mode an ordinary write would
        # (an existing file's mode, else rw-r--r--)
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o644)
        with os.fdopen(fd, mode) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path: str | Path, write: Callable[[IO[bytes]], object]) -> None:
    """Write a binary file atomically.

    Parameters
    ----------
    path : str or pathlib.Path
        The target file; its folder is created if needed.
    write : callable
        ``write(fh)`` fills the open temporary file ``fh``.
    """
    _atomic_write(Path(path), write, "wb")


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write a text file atomically.

    Parameters
    ----------
    path : str or pathlib.Path
        The target file; its folder is created if needed.
    text : str
        Its whole content.
    """
    _atomic_write(Path(path), lambda fh: fh.write(text), "w")


def to_jsonable(obj: Any) -> Any:
    """Turn arrays, NumPy scalars and tuples into JSON types; non-finite floats → None.

    Parameters
    ----------
    obj : Any
        Nested dicts, lists, tuples, arrays and scalars.
    """
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj
