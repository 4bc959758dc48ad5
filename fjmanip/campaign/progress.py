"""A progress bar for long campaigns: done/total, rate and time left, on one line."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress"]


class Progress:
    """Prints ``[####....] done/total runs, rate runs/s, time left`` as runs finish.

    On a terminal the line is redrawn in place; elsewhere (a log file, CI) a line is
    printed about every 10 % so logs stay short.

    Parameters
    ----------
    total : int
        Runs in the campaign.
    done : int, optional
        Runs already finished (a resumed campaign).
    stream : file, optional
        Where to write (standard error by default).
    enabled : bool, optional
        ``False`` prints nothing.
    """

    def __init__(
        self, total: int, done: int = 0, stream: TextIO | None = None, enabled: bool = True
    ) -> None:
        self.total, self.done, self._start_done = total, done, done
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled and total > 0
        self._t0 = time.perf_counter()
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._next = done + max(1, total // 10)

    def line(self) -> str:
        """The current progress line."""
        width = 24
        fill = int(width * self.done / self.total) if self.total else width
        elapsed = time.perf_counter() - self._t0
        new = self.done - self._start_done
        rate = new / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        eta = f"{left:.0f} s left" if left == left else "time left unknown"
        bar = "#" * fill + "." * (width - fill)
        return f"[{bar}] {self.done}/{self.total} runs, {rate:.2f} runs/s, {eta}"

    def update(self, n: int = 1) -> None:
        """Count ``n`` more finished runs and redraw.

        Parameters
        ----------
        n : int, optional
            Runs just finished.
        """
        self.done += n
        if not self.enabled:
            return
        if self._tty:
            self.stream.write("\r" + self.line())
            if self.done >= self.total:
                self.stream.write("\n")
        elif self.done >= self._next or self.done >= self.total:
            self.stream.write(self.line() + "\n")
            self._next = self.done + max(1, self.total // 10)
        self.stream.flush()
