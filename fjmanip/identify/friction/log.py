"""Friction logs: what a torque-controlled arm records of a joint, read and checked.

A friction log is a CSV (optionally gzip-compressed, ``.csv.gz``) with a header row and
one row per sample::

    t, q_<joint>[, dq_<joint>], tauf_<joint> | tauj_<joint>     (per joint)

in SI units, link side: t in s, q the link angle (rad), dq its rate as logged (rad/s,
optional: computed from q when absent), and either ``tauf`` — the friction torque, the
joint-torque sensor's reading with the rigid-body model torque already subtracted — or
``tauj`` — the raw joint-torque reading, from which
:func:`~fjmanip.identify.friction.rigid.friction_torque` subtracts Pinocchio's rigid-body
torque M(q) q̈ + C(q, q̇) q̇ + g(q) of the arm (``--robot`` and ``--gravity``). The sign
convention is the sensor's: the torque the drive applies to the link, so friction opposes
the motion (τ_f ≈ F_c sgn(q̇) for a joint sliding at q̇).

Real logs' headers rarely read so: ``--column NAME=HEADER`` maps a header of the file to
one of the names above (:func:`read_friction_log`'s ``columns``).

**Time stamps.** Real loggers jitter (the Franka logs here step by 1–4 ms around 2 ms) and
drop samples. A log's stamps must be strictly increasing (a duplicated or decreasing
stamp is refused, naming the row); the samples are used as logged, at their own stamps,
with no resampling of the torque. Where a gap exceeds :data:`GAP_FACTOR` times the median
period the log is split into segments there, and nothing is interpolated across a gap:
rates are differentiated within each segment, and the internal states of the dynamic
models (LuGre's and Dahl's bristles) start afresh at each segment's first sample. Rates
that are not logged are computed per segment on a uniform grid at the segment's median
period (linear interpolation of q onto it, a zero-phase low-pass at ``cutoff``, central
differences) and read back at the logged stamps.

**Size.** A log is refused before it is parsed when its file holds more than
:data:`MAX_ROWS` rows (``max_rows``): parsing costs memory in proportion, and a fit on
more samples than that gains nothing a decimated log would not give.
"""

from __future__ import annotations

import csv
import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ...errors import DimensionError, NonFiniteInputError, ParameterError
from ..log import GAP_FACTOR, gap_edges, joint_column
from ..text import MAX_ROWS, count_rows, open_text

__all__ = [
    "GAP_FACTOR",
    "MAX_ROWS",
    "FrictionLog",
    "Segment",
    "parse_columns",
    "read_friction_log",
]

#: Fewest samples a segment needs to be used (shorter ones are dropped, and said).
MIN_SEGMENT = 20


@dataclass(frozen=True)
class Segment:
    """A stretch of a log without gaps: the slice of samples ``start:stop``."""

    start: int
    stop: int

    @property
    def slice(self) -> slice:
        """The samples, as a slice of the log's arrays."""
        return slice(self.start, self.stop)


@dataclass(frozen=True, eq=False)
class FrictionLog:
    """A joint-torque-sensed log of one or more joints (module docstring).

    Attributes
    ----------
    t : numpy.ndarray
        Sample times, shape (K,), s, strictly increasing (jitter and gaps allowed).
    joints : tuple of str
        Joint names, n.
    q : numpy.ndarray
        Link angles, (K, n), rad.
    dq : numpy.ndarray or None
        Link rates as logged, (K, n), rad/s (``None``: computed from q).
    tauf : numpy.ndarray or None
        Friction torques (sensor minus rigid-body model), (K, n), N·m.
    tauj : numpy.ndarray or None
        Raw joint-torque readings, (K, n), N·m (one of ``tauf``, ``tauj`` is given).
    source : str
        Where it came from (a file name).
    """

    t: NDArray[np.float64]
    joints: tuple[str, ...]
    q: NDArray[np.float64]
    dq: NDArray[np.float64] | None = None
    tauf: NDArray[np.float64] | None = None
    tauj: NDArray[np.float64] | None = None
    source: str = ""

    def __post_init__(self) -> None:
        where = self.source or "friction log"
        t = np.asarray(self.t, float)
        if t.ndim != 1 or t.size < MIN_SEGMENT:
            raise DimensionError(
                f"{where}: t", (f"K >= {MIN_SEGMENT}",), t.shape, f"{MIN_SEGMENT} samples or more"
            )
        if not np.all(np.isfinite(t)):
            k = int(np.flatnonzero(~np.isfinite(t))[0])
            raise NonFiniteInputError(f"{where}: column t (row {k + 1})", [k])
        step = np.diff(t)
        if np.any(step <= 0):
            k = int(np.flatnonzero(step <= 0)[0])
            what = "duplicated" if step[k] == 0 else "decreasing"
            raise ParameterError(
                f"{where}: t",
                f"{what} stamp t[{k + 1}] = {t[k + 1]:.9g} after "
                f"t[{k}] = {t[k]:.9g} (data row {k + 2})",
                "strictly increasing time stamps (s): remove the repeated rows, or sort the log",
            )
        if (self.tauf is None) == (self.tauj is None):
            raise ParameterError(
                f"{where}: torque columns",
                "both" if self.tauf is not None else "neither",
                "tauf_<joint> (the friction torque) or tauj_<joint> (the raw joint-torque "
                "reading, with --robot), one of the two",
            )
        n = len(self.joints)
        if n == 0:
            raise ParameterError(f"{where}: joints", [], "one joint or more")
        for name in ("q", "dq", "tauf", "tauj"):
            a = getattr(self, name)
            if a is not None:
                column = joint_column(where, name, a, t, self.joints, vector_ok=True)
                object.__setattr__(self, name, column)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "joints", tuple(self.joints))

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def period(self) -> float:
        """The median sample period, s."""
        return float(np.median(np.diff(self.t)))

    @property
    def duration(self) -> float:
        """The logged time, s (gaps included)."""
        return float(self.t[-1] - self.t[0])

    def segments(self) -> list[Segment]:
        """The stretches between gaps longer than :data:`GAP_FACTOR` median periods.

        Segments shorter than :data:`MIN_SEGMENT` samples are left out.
        """
        edges = gap_edges(self.t)
        return [Segment(a, b) for a, b in itertools.pairwise(edges) if b - a >= MIN_SEGMENT]

    def timing(self) -> dict[str, float | int]:
        """The stamps' statistics: median, smallest and largest period, gaps, segments."""
        step = np.diff(self.t)
        segs = self.segments()
        return {
            "median_period_s": self.period,
            "min_period_s": float(step.min()),
            "max_period_s": float(step.max()),
            "jitter_s": float(np.std(step)),
            "gaps": int(np.sum(step > GAP_FACTOR * self.period)),
            "segments": len(segs),
            "samples_used": int(sum(s.stop - s.start for s in segs)),
            "samples": int(self.t.size),
        }

    def select(self, joint: str) -> FrictionLog:
        """The log of one of its joints.

        Parameters
        ----------
        joint : str
            A joint of the log.
        """
        if joint not in self.joints:
            raise ParameterError(
                f"{self.source or 'friction log'}: joint",
                joint,
                f"one of the log's joints ({', '.join(self.joints)})",
            )
        j = self.joints.index(joint)

        def col(a: NDArray[np.float64] | None) -> NDArray[np.float64] | None:
            return None if a is None else a[:, j : j + 1]

        return FrictionLog(
            self.t,
            (joint,),
            self.q[:, j : j + 1],
            col(self.dq),
            col(self.tauf),
            col(self.tauj),
            self.source,
        )


def parse_columns(spec: Mapping[str, str] | list[str] | None) -> dict[str, str]:
    """``NAME=HEADER`` pairs (``--column``) as a map from the file's header to NAME.

    Parameters
    ----------
    spec : mapping or list of str or None
        ``{"q_joint2": "q2"}`` or ``["q_joint2=q2", ...]``: the log's name (left) for a
        header of the file (right).
    """
    if spec is None:
        return {}
    pairs: list[tuple[str, str]] = []
    if isinstance(spec, Mapping):
        pairs = [(str(k), str(v)) for k, v in spec.items()]
    else:
        for item in spec:
            name, sep, header = str(item).partition("=")
            if not sep or not name.strip() or not header.strip():
                raise ParameterError("--column", item, "NAME=HEADER, e.g. q_joint2=q2")
            pairs.append((name.strip(), header.strip()))
    out: dict[str, str] = {}
    for name, header in pairs:
        if not (name == "t" or name.split("_", 1)[0] in ("q", "dq", "tauf", "tauj")) or (
            name != "t" and "_" not in name
        ):
            raise ParameterError(
                "--column",
                f"{name}={header}",
                "NAME one of t, q_<joint>, dq_<joint>, tauf_<joint>, tauj_<joint>",
            )
        if header in out:
            raise ParameterError("--column", header, "each header mapped once")
        out[header] = name
    return out


def read_friction_log(
    path: str | Path,
    *,
    columns: Mapping[str, str] | list[str] | None = None,
    max_rows: int = MAX_ROWS,
) -> FrictionLog:
    """Read a friction log (module docstring): CSV or gzip-compressed CSV.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    columns : mapping or list of str, optional
        Renames (:func:`parse_columns`): ``["t=time", "q_joint2=q2", ...]``; headers not
        named there or in the log format are ignored.
    max_rows : int, optional
        The most data rows accepted (checked before parsing).

    Raises
    ------
    ParameterError
        For a missing, unreadable or non-text file, a missing column, a non-numeric cell,
        duplicated or decreasing stamps, or more rows than ``max_rows``.
    NonFiniteInputError
        For a NaN or infinite sample (the message names the column and the time).
    """
    p = Path(path)
    if not p.is_file():
        raise ParameterError("log", str(p), "an existing CSV file (.csv or .csv.gz)")
    rows = count_rows(p, max_rows)
    if rows > max_rows + 1:
        raise ParameterError(
            "log",
            f"{p}: more than {max_rows} rows",
            f"at most {max_rows} rows (decimate the log, or split it into several logs)",
        )
    rename = parse_columns(columns)
    reader = csv.reader(open_text(p))
    try:
        header = next(reader)
    except StopIteration:
        raise ParameterError("log", str(p), "a header row and samples") from None
    head = [rename.get(h.strip(), h.strip()) for h in header]
    missing_maps = [h for h in rename if h not in [x.strip() for x in header]]
    if missing_maps:
        raise ParameterError(
            f"{p}: --column",
            missing_maps,
            f"headers of the file ({', '.join(h.strip() for h in header)})",
        )
    if "t" not in head:
        raise ParameterError(f"{p}: header", head[:6], "a 't' column (or --column t=HEADER)")
    joints = [h[2:] for h in head if h.startswith("q_") and len(h) > 2]
    if not joints:
        raise ParameterError(
            f"{p}: header", head[:8], "q_<joint> columns (or --column q_<joint>=HEADER)"
        )
    kinds: dict[str, list[str]] = {}
    for prefix in ("dq_", "tauf_", "tauj_"):
        have = [j for j in joints if prefix + j in head]
        if have and len(have) != len(joints):
            lack = [prefix + j for j in joints if j not in have]
            raise ParameterError(
                f"{p}: columns", lack, f"present for every joint, or for none ({prefix}...)"
            )
        kinds[prefix] = have
    if kinds["tauf_"] and kinds["tauj_"]:
        raise ParameterError(
            f"{p}: columns",
            "tauf_ and tauj_",
            "one of the two: the friction torque or the raw reading",
        )
    if not kinds["tauf_"] and not kinds["tauj_"]:
        raise ParameterError(
            f"{p}: columns",
            [f"tauf_{j}" for j in joints],
            "tauf_<joint> (friction torque) or tauj_<joint> (raw joint "
            "torque) for every joint (or --column tauf_<joint>=HEADER)",
        )
    wanted = [
        "t",
        *(pre + j for pre in ("q_", "dq_", "tauf_", "tauj_") for j in joints if pre + j in head),
    ]
    index = [head.index(w) for w in wanted]
    data = np.empty((rows, len(wanted)), float)
    k = 0
    for line, row in enumerate(reader, start=2):
        if not row or all(not c.strip() for c in row):
            continue
        try:
            data[k] = [float(row[i]) for i in index]
        except IndexError:
            raise ParameterError(
                f"{p}: row {line}", len(row), f"{len(header)} cells, as the header has"
            ) from None
        except ValueError as exc:
            raise ParameterError(f"{p}: row {line}", str(exc), "numbers in every cell") from None
        k += 1
    data = data[:k]

    def cols(prefix: str) -> NDArray[np.float64] | None:
        if not kinds.get(prefix, joints if prefix == "q_" else []):
            return None
        return data[:, [wanted.index(prefix + j) for j in joints]]

    return FrictionLog(
        data[:, 0],
        tuple(joints),
        data[:, [wanted.index("q_" + j) for j in joints]],
        cols("dq_"),
        cols("tauf_"),
        cols("tauj_"),
        str(p),
    )
