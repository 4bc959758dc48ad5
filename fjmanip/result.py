"""Simulation results: named signals, metadata, atomic save and load."""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import ResultFileError

__all__ = [
    "SIGNALS",
    "SimulationResult",
    "atomic_write_bytes",
    "atomic_write_text",
    "to_jsonable",
]

#: Names of the array signals of a :class:`SimulationResult`, with their shapes.
SIGNALS: dict[str, str] = {
    "t": "(N,) s, control sample times",
    "q": "(N, n) rad, link angles",
    "dq": "(N, n) rad/s, link rates",
    "qm": "(N, n) rad, motor angles",
    "dqm": "(N, n) rad/s, motor rates",
    "tau": "(N, n) N·m, motor torque held over each sample",
    "x": "(N, m) output position part (m for task space), the end-effector path",
    "xdot": "(N, m) its rate",
    "ee_position": "(N, 3) m, end-effector origin in the world",
    "y": "(N, m) plant output α x + ẋ (6)",
    "y_m": "(N, m) ideal-model output (7b)",
    "e_y": "(N, m) output error y_m − y (8)",
    "x_m": "(N, n_m) ideal-model state",
    "u_m": "(N, p_m) ideal-model input [x_rd; ẋ_rd]",
}


def _atomic_write(path: Path, write: Any, mode: str) -> None:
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


def atomic_write_bytes(path: Path, write: Any) -> None:
    """Write a file atomically: ``write(fh)`` fills a temporary file, then rename."""
    _atomic_write(path, write, "wb")


def atomic_write_text(path: Path, text: str) -> None:
    """Write a text file atomically."""
    _atomic_write(path, lambda fh: fh.write(text), "w")


def to_jsonable(obj: Any) -> Any:
    """Turn arrays, NumPy scalars and tuples into JSON types; non-finite floats → None."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


@dataclass
class SimulationResult:
    """The outcome of :func:`fjmanip.simulate`: one row per control sample.

    Attributes
    ----------
    signals : dict of str to numpy.ndarray
        The named arrays of :data:`SIGNALS`; also reachable as attributes
        (``result.q``, ``result.tau``, ...).
    controller_log : dict of str to numpy.ndarray
        The controller's logged internals (gain histories K_e, K_x, K_u, ...).
    metadata : dict
        Parameters of the plant, controller, output, ideal model and trajectory,
        integration settings, package versions, wall time.
    status : {"ok", "diverged"}
        Whether the run finished.
    diverged_at : float or None
        Time of divergence, s.
    """

    signals: dict[str, NDArray[np.float64]]
    controller_log: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    metadata: dict[str, Any] = field(default_factory=dict)
    status: str = "ok"
    diverged_at: float | None = None

    def __getattr__(self, name: str) -> NDArray[np.float64]:
        signals = self.__dict__.get("signals", {})
        if name in signals:
            return signals[name]
        raise AttributeError(f"SimulationResult has no signal or attribute {name!r}")

    def __len__(self) -> int:
        return int(self.signals["t"].shape[0])

    @property
    def path(self) -> NDArray[np.float64]:
        """The achieved output path x (end-effector path for task outputs), (N, m)."""
        return self.signals["x"]

    def save(self, path: str | Path) -> Path:
        """Save to ``path`` (``.npz``, arrays) and ``path`` with ``.json`` (metadata).

        Both files are written atomically (temporary file, then rename), so a crash
        never leaves a half-written result.

        Returns
        -------
        pathlib.Path
            The ``.npz`` path.
        """
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(".npz")
        arrays = {f"signal/{k}": v for k, v in self.signals.items()}
        arrays.update({f"log/{k}": v for k, v in self.controller_log.items()})
        atomic_write_bytes(p, lambda fh: np.savez_compressed(fh, **arrays))  # type: ignore[arg-type]
        meta = {
            "status": self.status,
            "diverged_at": self.diverged_at,
            "metadata": to_jsonable(self.metadata),
        }
        atomic_write_text(p.with_suffix(".json"), json.dumps(meta, indent=2))
        return p

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """Load a result written by :meth:`save`."""
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(".npz")
        if not p.is_file():
            raise ResultFileError(str(p), "no such file")
        with np.load(p) as z:
            signals = {k[7:]: z[k] for k in z.files if k.startswith("signal/")}
            log = {k[4:]: z[k] for k in z.files if k.startswith("log/")}
        meta = json.loads(p.with_suffix(".json").read_text())
        return cls(signals, log, meta["metadata"], meta["status"], meta["diverged_at"])
