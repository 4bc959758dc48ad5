"""Reading logs as text: size checked before parsing, UTF-8 or refused by name.

A log is parsed into arrays that cost memory in proportion to its rows; a log of tens of
millions of rows would exhaust the machine with a raw ``MemoryError`` long after it was
opened. :func:`count_rows` counts a file's lines from its bytes (cheap, stopping past the
limit), so the readers refuse a log of more than :data:`MAX_ROWS` rows before they parse
it; :func:`open_text` decodes it (gzip too) and refuses a file that is not UTF-8 text,
naming the byte.
"""

from __future__ import annotations

import gzip
import io
from collections.abc import Iterator
from pathlib import Path

from ..errors import ParameterError

__all__ = ["MAX_ROWS", "count_rows", "open_text"]

#: The most rows a log may hold (refused before parsing beyond it): 2·10⁶ rows of a
#: dozen columns take a few hundred MB once parsed; decimate or split a longer log.
MAX_ROWS = 2_000_000


def open_text(p: Path) -> Iterator[str]:
    """The file's lines as text, gzip-decompressed for ``.gz``: UTF-8 or refused by name.

    Parameters
    ----------
    p : pathlib.Path
        The file.

    Raises
    ------
    ParameterError
        For an unreadable file, a bad gzip file, or bytes that are not UTF-8 (the message
        names the file and the byte).
    """
    opener = gzip.open if p.suffix == ".gz" else open
    try:
        with opener(p, "rb") as raw:
            data = raw.read()
    except gzip.BadGzipFile:
        raise ParameterError("log", str(p), "a gzip file (its name ends in .gz)") from None
    except OSError as exc:
        raise ParameterError("log", str(p), f"a readable file ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ParameterError(
            "log", f"{p} (byte {exc.start})", "UTF-8 or ASCII text: a CSV of numbers"
        ) from None
    return iter(io.StringIO(text, newline=""))


def count_rows(p: Path, limit: int) -> int:
    """Lines in the file, counting no further than ``limit + 1`` (cheap: bytes only).

    Parameters
    ----------
    p : pathlib.Path
        The file (gzip-decompressed for ``.gz``).
    limit : int
        The most rows of interest.
    """
    opener = gzip.open if p.suffix == ".gz" else open
    count = 0
    try:
        with opener(p, "rb") as fh:
            while chunk := fh.read(1 << 20):
                count += chunk.count(b"\n")
                if count > limit + 1:
                    break
    except gzip.BadGzipFile:
        raise ParameterError("log", str(p), "a gzip file (its name ends in .gz)") from None
    except OSError as exc:
        raise ParameterError("log", str(p), f"a readable file ({exc.strerror or exc})") from None
    return count
