"""Atomic file writes and JSON conversion, shared by every stage that writes files.

A file is written to a temporary file in its folder, flushed to disk and renamed over
the target, so a crash never leaves a half-written file (POSIX ``rename`` is atomic).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np

from .errors import OutputPathError

__all__ = [
    "atomic_write_bytes",
    "atomic_write_stream",
    "atomic_write_text",
    "ensure_directory",
    "folder_lock",
    "to_jsonable",
]


def _reason(exc: OSError) -> str:
    if isinstance(exc, FileExistsError | NotADirectoryError):
        return "a file is in the way of the folder (give a folder path)"
    if isinstance(exc, PermissionError):
        return "no permission to write there (choose a folder you own)"
    where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
    return f"{exc.strerror or exc}{where}"


def ensure_directory(path: str | Path) -> Path:
    """Create the folder ``path`` if needed and check that files can be written in it.

    Parameters
    ----------
    path : str or pathlib.Path
        The folder.

    Raises
    ------
    OutputPathError
        If it is a file, cannot be created, or is not writable (e.g. under ``/proc``).
    """
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputPathError(str(p), _reason(exc)) from exc
    try:
        fd, probe = tempfile.mkstemp(prefix=".fjmanip-write-test.", dir=p)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        why = exc.strerror or str(exc)
        raise OutputPathError(str(p), f"files cannot be created in this folder ({why})") from exc
    return p


def _atomic_write(
    path: Path, write: Callable[[IO[Any]], object], mode: str, newline: str | None = None
) -> None:
    path = Path(path)
    if path.is_dir():
        raise OutputPathError(str(path), "it is a folder (give a file path)")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputPathError(str(path), _reason(exc)) from exc
    try:
        # mkstemp makes the file private (0600); give it the mode an ordinary write would
        # (an existing file's mode, else rw-r--r--)
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o644)
        binary = "b" in mode
        encoding = None if binary else "utf-8"
        with os.fdopen(fd, mode, encoding=encoding, newline=None if binary else newline) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise OutputPathError(str(path), _reason(exc)) from exc
        raise


def atomic_write_bytes(path: str | Path, write: Callable[[IO[bytes]], object]) -> None:
    """Write a binary file atomically.

    Parameters
    ----------
    path : str or pathlib.Path
        The target file; its folder is created if needed.
    write : callable
        ``write(fh)`` fills the open temporary file ``fh``.

    Raises
    ------
    OutputPathError
        If the file cannot be written there (the target is untouched).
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


def atomic_write_stream(path: str | Path, write: Callable[[IO[str]], object]) -> None:
    """Write a text file atomically, piece by piece (UTF-8, line ends as written).

    For a file too large to build as one string first, such as a campaign's table.

    Parameters
    ----------
    path : str or pathlib.Path
        The target file; its folder is created if needed.
    write : callable
        ``write(fh)`` writes the content to the open temporary file ``fh`` (opened with
        ``newline=""``, as the ``csv`` module wants).

    Raises
    ------
    OutputPathError
        If the file cannot be written there (the target is untouched).
    """
    _atomic_write(Path(path), write, "w", newline="")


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


@contextlib.contextmanager
def folder_lock(folder: Path, name: str, what: str, option: str = "--out") -> Iterator[None]:
    """Hold ``folder`` for one writer: a second one on it is refused at once while it runs.

    An advisory ``flock`` on ``folder/name`` (with the holder's process id in it), which
    the kernel releases when the holder exits, however it exits (SIGKILL included), so a
    folder is never left locked by a dead process.

    Parameters
    ----------
    folder : pathlib.Path
        The output folder.
    name : str
        The lock file's name (``.campaign.lock``, ``.simulate.lock``).
    what : str
        The kind of writer, for the message (``"campaign"``, ``"simulation"``).
    option : str, optional
        The option that names the folder.

    Raises
    ------
    OutputPathError
        If another process holds it (the message gives its process id).
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        yield
        return
    fd = os.open(folder / name, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            raise OutputPathError(
                str(folder), f"another {what} (process {holder}) is writing to it; wait for "
                f"it to finish, or give another folder ({option})",
            ) from None  # fmt: skip
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock
