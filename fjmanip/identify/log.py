"""Drive logs: what a lab records of a flexible-joint arm, read, checked and written.

A log is a CSV with a header row and one row per sample::

    t, q_<joint>, qm_<joint>, tau_<joint>[, tauj_<joint>]   (one column of each per joint)

in SI units and link-side quantities: t in s (increasing, evenly spaced), q the link
encoders (rad), qm the motor encoders divided by the gear ratio (rad), tau the torque the
motor applies through the gear (N·m, N τ_motor), and optionally tauj a joint-torque
sensor's reading (N·m). A log of the motor's own encoder (motor radians) and
torque is turned link-side by :meth:`DriveLog.to_link_side` (``fjmanip identify
--motor-side``). ``<joint>`` is the URDF's joint name. fjmanip's own results (``.npz``,
:class:`~fjmanip.result.SimulationResult`) are logs too (their q, qm, tau and, when a
controller sensed it, joint_torque_measured). :func:`log_from_result` turns a simulated
run into the log an instrumented arm would give: encoder counts, Gaussian noise on the
encoders and the torques, seeded.
"""

from __future__ import annotations

import csv
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import DimensionError, NonFiniteInputError, ParameterError
from ..io import atomic_write_text
from ..result.result import SimulationResult
from .text import MAX_ROWS, count_rows, open_text

__all__ = [
    "GAP_FACTOR",
    "MIN_PIECE",
    "DriveLog",
    "even_pieces",
    "gap_edges",
    "joint_column",
    "log_from_result",
    "read_drive_log",
    "read_drive_logs",
    "write_drive_log",
]

#: Relative spread allowed in the sample period before a log counts as unevenly sampled.
EVEN_TOLERANCE = 1e-6


@dataclass(frozen=True, eq=False)
class DriveLog:
    """A drive log: samples of the link and motor angles, the motor torque, a torque sensor.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times, shape (K,), s, evenly spaced.
    joints : tuple of str
        Joint names, n.
    q, qm, tau : numpy.ndarray
        Link angles, motor angles (link side) and motor torques (link side), (K, n).
    tauj : numpy.ndarray or None
        Joint-torque sensor readings, (K, n), N·m, when the arm has them.
    source : str
        Where it came from.
    gravity : numpy.ndarray or None
        The gravity it was taken under, (3,), m/s², when the log records it.
    """

    t: NDArray[np.float64]
    joints: tuple[str, ...]
    q: NDArray[np.float64]
    qm: NDArray[np.float64]
    tau: NDArray[np.float64]
    tauj: NDArray[np.float64] | None = None
    source: str = ""
    #: The gravity vector the log was taken under (m/s², (3,)), when the log says so (an
    #: fjmanip result's metadata); ``None`` when it does not.
    gravity: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        where = self.source or "drive log"
        t = np.asarray(self.t, float)
        if t.ndim != 1 or t.size < 10:
            raise DimensionError(f"{where}: t", ("K >= 10",), t.shape, "ten samples or more")
        for name in ("q", "qm", "tau", "tauj"):
            a = getattr(self, name)
            if a is not None:
                object.__setattr__(self, name, joint_column(where, name, a, t, self.joints))
        if not np.all(np.isfinite(t)):
            raise NonFiniteInputError(f"{where}: t", np.flatnonzero(~np.isfinite(t)).tolist())
        dt = np.diff(t)
        if np.any(dt <= 0):
            k = int(np.flatnonzero(dt <= 0)[0])
            raise ParameterError(
                f"{where}: t", f"t[{k + 1}] = {t[k + 1]:.9g} after t[{k}] = {t[k]:.9g}",
                "strictly increasing sample times (s)",
            )  # fmt: skip
        if np.ptp(dt) > EVEN_TOLERANCE * np.mean(dt) + 1e-12:
            raise ParameterError(
                f"{where}: t", f"periods from {dt.min():.6g} to {dt.max():.6g} s",
                "evenly spaced samples (fjmanip identify resamples a real logger's stamps: "
                "read_drive_logs(path))",
            )  # fmt: skip
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "joints", tuple(self.joints))

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def dt(self) -> float:
        """The sample period, s."""
        return float((self.t[-1] - self.t[0]) / (self.t.size - 1))

    def to_link_side(self, gear_ratio: ArrayLike) -> DriveLog:
        """The log with motor-side columns (θ = N q_m, τ_motor) turned link-side.

        For a log that records the motor encoder in motor radians and the motor's own
        torque: q_m = θ / N and τ = N τ_motor (the torque sensor, on the link side, is
        kept).

        Parameters
        ----------
        gear_ratio : array_like
            N per joint, shape (n,) or scalar, > 0.
        """
        ratio = np.broadcast_to(np.asarray(gear_ratio, float), (self.n,))
        if not np.all(np.isfinite(ratio) & (ratio > 0)):
            raise ParameterError("gear_ratio", ratio.tolist(), "finite and > 0 (--gear-ratio)")
        return DriveLog(self.t, self.joints, self.q, self.qm / ratio, self.tau * ratio,
                        self.tauj, self.source, self.gravity)  # fmt: skip

    def select(self, joints: list[str]) -> DriveLog:
        """The log reordered to ``joints`` (names of the arm, every one in the log).

        Parameters
        ----------
        joints : list of str
            The arm's joint names, in its order.
        """
        missing = [j for j in joints if j not in self.joints]
        if missing:
            raise ParameterError(
                f"{self.source or 'drive log'}: joints", missing,
                f"columns for every joint of the arm (the log has {', '.join(self.joints)})",
            )  # fmt: skip
        extra = [j for j in self.joints if j not in joints]
        if extra:
            raise ParameterError(
                f"{self.source or 'drive log'}: joints", extra,
                f"joints of the arm ({', '.join(joints)}): check the column names",
            )  # fmt: skip
        idx = [self.joints.index(j) for j in joints]
        return DriveLog(self.t, tuple(joints), self.q[:, idx], self.qm[:, idx], self.tau[:, idx],
                        None if self.tauj is None else self.tauj[:, idx], self.source,
                        self.gravity)  # fmt: skip


def joint_column(
    where: str,
    name: str,
    a: ArrayLike,
    t: NDArray[np.float64],
    joints: Sequence[str],
    *,
    vector_ok: bool = False,
) -> NDArray[np.float64]:
    """A log's signal checked: one finite column per joint, a row per stamp.

    Parameters
    ----------
    where : str
        The log, for messages.
    name : str
        The signal (its columns are ``<name>_<joint>``).
    a : array_like
        Its samples, (K, n); with ``vector_ok`` a one-joint log may give (K,).
    t : numpy.ndarray
        The stamps, (K,), s.
    joints : sequence of str
        The joints, n.
    vector_ok : bool, optional
        Accept (K,) for a one-joint log.

    Raises
    ------
    DimensionError
        For another shape.
    NonFiniteInputError
        For a NaN or infinite sample (the message names the column and the time).
    """
    n = len(joints)
    out = np.asarray(a, float)
    if vector_ok and out.ndim == 1 and n == 1:
        out = out[:, None]
    if out.shape != (t.size, n):
        raise DimensionError(f"{where}: {name}", (t.size, n), out.shape, "one column per joint")
    bad = ~np.isfinite(out)
    if np.any(bad):
        k, j = np.argwhere(bad)[0]
        raise NonFiniteInputError(
            f"{where}: column {name}_{joints[j]} (first at sample {k}, t = {t[k]:.6g} s)",
            [int(k)],
        )
    return out


def read_drive_log(path: str | Path, *, max_rows: int = MAX_ROWS) -> DriveLog:
    """Read a drive log: a CSV (module docstring) or an fjmanip result (``.npz``).

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    max_rows : int, optional
        The most data rows of a CSV log, checked before it is parsed
        (:mod:`fjmanip.identify.text`).

    Raises
    ------
    ParameterError
        For a missing file or column, a non-numeric cell, uneven or non-increasing times,
        bytes that are not UTF-8, or more rows than ``max_rows``.
    NonFiniteInputError
        For a NaN or infinite sample (the message names the column and the time).
    """
    p = Path(path)
    if not p.is_file():
        raise ParameterError("log", str(p), "an existing CSV or .npz file")
    if p.suffix == ".npz":
        res = SimulationResult.load(p)
        tauj = res.signals.get("joint_torque_measured")
        g = res.metadata.get("plant", {}).get("gravity")
        return DriveLog(res.t, tuple(res.joint_names), res.signal("q"), res.signal("qm"),
                        res.signal("tau"), tauj, str(p),
                        None if g is None else np.asarray(g, float))  # fmt: skip
    return DriveLog(*_read_csv(p, max_rows), source=str(p))


#: A CSV drive log's columns as read: t, the joints, q, qm, tau and tauj (or None).
_Columns = tuple[
    NDArray[np.float64], tuple[str, ...], NDArray[np.float64], NDArray[np.float64],
    NDArray[np.float64], NDArray[np.float64] | None,
]  # fmt: skip


def _read_csv(p: Path, max_rows: int) -> _Columns:
    """A CSV drive log's columns: t, the joints, q, qm, tau, tauj (None without sensors)."""
    count = count_rows(p, max_rows)
    if count > max_rows + 1:
        raise ParameterError("log", f"{p}: more than {max_rows} rows",
                             f"at most {max_rows} rows (decimate the log, or split it into "
                             "several logs)")  # fmt: skip
    reader = csv.reader(open_text(p))
    header = next(reader, None)
    if header is None:
        raise ParameterError("log", str(p), "a header row and samples")
    head = [h.strip() for h in header]
    if not head or head[0] != "t":
        raise ParameterError(f"{p}: header", head[:3], "'t' first, then q_, qm_, tau_ columns")
    joints = [h[2:] for h in head if h.startswith("q_")]
    if not joints:
        raise ParameterError(f"{p}: header", head, "q_<joint>, qm_<joint>, tau_<joint> columns")
    for prefix in ("qm_", "tau_"):
        missing = [j for j in joints if prefix + j not in head]
        if missing:
            raise ParameterError(
                f"{p}: columns", [prefix + j for j in missing], "present for every joint"
            )
    has_tauj = any(h.startswith("tauj_") for h in head)
    lacking = [f"tauj_{j}" for j in joints if f"tauj_{j}" not in head]
    if has_tauj and lacking:  # a sensor column for some joints only: named, not a KeyError
        raise ParameterError(f"{p}: columns", lacking, "present for every joint, or for none "
                             "(tauj_...)")  # fmt: skip
    data = np.empty((count, len(head)), float)  # filled row by row: no list of lists
    k = 0
    for line, row in enumerate(reader, start=2):
        if not row:
            continue
        if len(row) != len(head):
            raise ParameterError(f"{p}: row {line}", len(row), f"{len(head)} cells, as the header")
        try:
            data[k] = [float(c) for c in row]
        except ValueError as exc:
            raise ParameterError(f"{p}: row {line}", str(exc), "numbers in every cell") from None
        k += 1
    data = data[:k]
    if k < 1:
        raise ParameterError("log", str(p), "a header row and samples")

    def cols(prefix: str) -> NDArray[np.float64]:
        return data[:, [head.index(prefix + j) for j in joints]]

    tauj = cols("tauj_") if has_tauj else None
    return data[:, 0], tuple(joints), cols("q_"), cols("qm_"), cols("tau_"), tauj


def read_drive_logs(path: str | Path, *, max_rows: int = MAX_ROWS) -> list[DriveLog]:
    """Read a drive log as a real logger writes it: split at gaps, jitter resampled.

    :func:`read_drive_log`'s file formats; a CSV's stamps may jitter and miss samples
    (:func:`even_pieces`); an fjmanip result is one log.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    max_rows : int, optional
        As :func:`read_drive_log`'s.

    Returns
    -------
    list of DriveLog
        The evenly sampled pieces, in order.
    """
    if Path(path).suffix == ".npz":
        return [read_drive_log(path)]
    p = Path(path)
    if not p.is_file():
        raise ParameterError("log", str(p), "an existing CSV or .npz file")
    return even_pieces(*_read_csv(p, max_rows), source=str(p))


#: A step longer than this many median periods is a gap: the log is split there.
GAP_FACTOR = 5.0


def gap_edges(t: NDArray[np.float64]) -> list[int]:
    """The indices that split stamps at their gaps: [0, ..., K] (module constant GAP_FACTOR).

    Parameters
    ----------
    t : numpy.ndarray
        Strictly increasing stamps, (K,), s.
    """
    step = np.diff(t)
    cuts = np.flatnonzero(step > GAP_FACTOR * float(np.median(step))) + 1
    return [0, *cuts.tolist(), t.size]


#: Fewest samples a piece of a split log needs to be kept.
MIN_PIECE = 100


def _interp(
    grid: NDArray[np.float64], t: NDArray[np.float64], x: NDArray[np.float64]
) -> NDArray[np.float64]:
    return np.column_stack([np.interp(grid, t, x[:, j]) for j in range(x.shape[1])])


def even_pieces(
    t: NDArray[np.float64],
    joints: tuple[str, ...],
    q: NDArray[np.float64],
    qm: NDArray[np.float64],
    tau: NDArray[np.float64],
    tauj: NDArray[np.float64] | None = None,
    *,
    source: str = "",
) -> list[DriveLog]:
    """A real logger's samples as evenly sampled drive logs: split at gaps, then resampled.

    The drive fit's filter needs even samples. A step longer than :data:`GAP_FACTOR` median
    periods splits the log (nothing is interpolated across a gap; a piece shorter than
    :data:`MIN_PIECE` samples is dropped); each piece whose stamps jitter is interpolated
    linearly onto a grid at its median period from its first stamp (the angles are smooth
    at that scale; a torque held between samples is approximated by its interpolant).
    Stamps must increase strictly.

    Parameters
    ----------
    t : numpy.ndarray
        Stamps, (K,), s.
    joints : tuple of str
        The joints.
    q, qm, tau : numpy.ndarray
        (K, n) each, link side.
    tauj : numpy.ndarray, optional
        (K, n).
    source : str, optional
        The file; each piece is ``source#k``.

    Returns
    -------
    list of DriveLog
        One per piece, in order.
    """
    t = np.asarray(t, float)
    step = np.diff(t)
    if t.size < 2 or np.any(step <= 0) or not np.all(np.isfinite(t)):
        DriveLog(t, joints, q, qm, tau, tauj, source)  # raises, naming the row
    edges = gap_edges(t)
    out = []
    for k, (a, b) in enumerate(itertools.pairwise(edges)):
        if b - a < MIN_PIECE:
            continue
        tp = t[a:b]
        h = float(np.median(np.diff(tp)))
        name = source if len(edges) == 2 else f"{source}#{k}"
        cols = [x[a:b] if x is not None else None for x in (q, qm, tau, tauj)]
        if np.ptp(np.diff(tp)) > EVEN_TOLERANCE * h + 1e-12:
            grid = tp[0] + h * np.arange(int(np.floor((tp[-1] - tp[0]) / h)) + 1)
            cols = [None if x is None else _interp(grid, tp, x) for x in cols]
            tp = grid
        out.append(DriveLog(tp, joints, cols[0], cols[1], cols[2], cols[3], name))  # type: ignore[arg-type]
    if not out:
        raise ParameterError(
            f"{source}: t", f"no gap-free stretch of {MIN_PIECE} samples",
            "a log with stretches of at least that many samples between its gaps",
        )  # fmt: skip
    return out


def write_drive_log(log: DriveLog, path: str | Path) -> Path:
    """Write a log as CSV (atomically), in the format :func:`read_drive_log` reads.

    Parameters
    ----------
    log : DriveLog
        The log.
    path : str or pathlib.Path
        The file.
    """
    head = ["t", *(f"{p}_{j}" for p in ("q", "qm", "tau") for j in log.joints)]
    blocks = [log.t[:, None], log.q, log.qm, log.tau]
    if log.tauj is not None:
        head += [f"tauj_{j}" for j in log.joints]
        blocks.append(log.tauj)
    data = np.hstack(blocks)
    lines = [",".join(head)] + [",".join(f"{v:.17g}" for v in row) for row in data]
    p = Path(path)
    atomic_write_text(p, "\n".join(lines) + "\n")
    return p


def log_from_result(
    result: SimulationResult,
    *,
    encoder_resolution: float = 0.0,
    encoder_noise: float = 0.0,
    torque_noise: float = 0.0,
    gear_ratio: ArrayLike = 1.0,
    torque_sensor: bool = False,
    seed: int = 0,
) -> DriveLog:
    """The log an instrumented arm would give of a simulated run.

    Parameters
    ----------
    result : SimulationResult
        A run (its true q, q_m, τ and joint torque).
    encoder_resolution : float, optional
        One encoder count, rad (0: none); the motor encoder counts motor-side radians
        (q_m known to resolution / N).
    encoder_noise : float, optional
        Standard deviation of Gaussian noise on both encoders, rad.
    torque_noise : float, optional
        Standard deviation on the motor torque (and the sensor), N·m.
    gear_ratio : array_like, optional
        N per joint, for the motor encoder's counts.
    torque_sensor : bool, optional
        Log the joint-torque sensor (``tauj``) too.
    seed : int, optional
        Seed of the noise.
    """
    rng = np.random.default_rng(seed)
    q, qm, tau = (np.array(result.signal(k)) for k in ("q", "qm", "tau"))
    n = q.shape[1]
    ratio = np.broadcast_to(np.asarray(gear_ratio, float), (n,))

    def encode(x: NDArray[np.float64], scale: NDArray[np.float64] | float) -> Any:
        if encoder_noise:
            x = x + rng.normal(0.0, encoder_noise, x.shape)
        if encoder_resolution:
            r = encoder_resolution / scale
            x = np.round(x / r) * r
        return x

    def noisy(x: NDArray[np.float64]) -> Any:
        return x + rng.normal(0.0, torque_noise, x.shape) if torque_noise else x

    tauj = noisy(np.array(result.signal("joint_torque"))) if torque_sensor else None
    return DriveLog(result.t, tuple(result.joint_names), encode(q, 1.0), encode(qm, ratio),
                    noisy(tau), tauj, "simulated")  # fmt: skip
