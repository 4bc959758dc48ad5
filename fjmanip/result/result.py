"""Simulation results: named signals, metadata, atomic save and load."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ResultFileError
from ..io import atomic_write_bytes, atomic_write_text, to_jsonable

__all__ = ["SIGNALS", "SimulationResult"]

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
