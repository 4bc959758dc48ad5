"""Commanded trajectories t ↦ (x_rd(t), ẋ_rd(t)) for the output's position part.

All trajectories implement :class:`Trajectory`. Piecewise-linear paths
(:class:`PolylineTrajectory`, and the paper's square :class:`SquareTrajectory`) also
expose their vertices and direction-change times, which the metrics use.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_matrix, as_vector, readonly
from ..errors import DimensionError, ParameterError

__all__ = [
    "CallableTrajectory",
    "HarmonicTrajectory",
    "PolylineTrajectory",
    "SquareTrajectory",
    "Trajectory",
]


class Trajectory(ABC):
    """Family interface: a commanded position and velocity at each time."""

    @property
    @abstractmethod
    def dim(self) -> int:
        """Dimension m of the commanded position."""

    @abstractmethod
    def __call__(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(x_rd(t), ẋ_rd(t)), each shape (m,), in the output's units (m, m/s, ...)."""

    def sample(self, times: ArrayLike) -> NDArray[np.float64]:
        """Commanded positions at ``times``, shape (len(times), m).

        Parameters
        ----------
        times : array_like
            Times, shape (K,), s.
        """
        return self.evaluate_many(times)[0]

    def command_many(self, times: ArrayLike) -> NDArray[np.float64]:
        """The ideal model's input u_m = [x_rd; ẋ_rd] at many times, shape (len(times), 2m).

        Parameters
        ----------
        times : array_like
            Times, shape (K,), s.
        """
        return np.hstack(self.evaluate_many(times))

    def evaluate_many(self, times: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Positions and velocities at many times, each of shape (len(times), m).

        Parameters
        ----------
        times : array_like
            Times, shape (K,), s.
        """
        ts = np.asarray(times, float)
        X = np.empty((ts.shape[0], self.dim))
        V = np.empty((ts.shape[0], self.dim))
        for i, t in enumerate(ts):
            X[i], V[i] = self(float(t))
        return X, V

    def describe(self) -> dict[str, object]:
        """A JSON-serialisable description."""
        return {"type": type(self).__name__, "dim": self.dim}


@dataclass(frozen=True, init=False, eq=False)
class PolylineTrajectory(Trajectory):
    """Constant-speed motion through waypoints, at rest before the first one.

    The commanded velocity jumps at t = 0 and at every vertex (as in the paper's
    square) and is zero after the last waypoint.

    Parameters
    ----------
    waypoints : array_like
        Shape (K, m), K ≥ 2; units of the output (m for positions).
    speed : float, optional
        Constant speed along the path (units/s). Exactly one of ``speed`` and
        ``durations`` must be given.
    durations : array_like, optional
        Time of each of the K − 1 segments, s.
    closed : bool, optional
        Whether the path is a closed loop (the last waypoint equals the first); used by
        the path-error metrics.
    """

    waypoints: NDArray[np.float64]
    speed: float | None
    durations: NDArray[np.float64]
    closed: bool
    _times: NDArray[np.float64] = field(repr=False)

    def __init__(
        self,
        waypoints: ArrayLike,
        speed: float | None = None,
        durations: ArrayLike | None = None,
        closed: bool = False,
    ) -> None:
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "closed", bool(closed))
        w = as_matrix("waypoints", waypoints)
        if w.shape[0] < 2:
            raise DimensionError("waypoints", "(K >= 2, m)", w.shape)
        seg = np.linalg.norm(np.diff(w, axis=0), axis=1)
        if np.any(seg <= 0):
            raise ParameterError("waypoints", w.tolist(), "free of repeated consecutive points")
        if (speed is None) == (durations is None):
            raise ParameterError(
                "speed/durations", (speed, durations), "given exactly one of the two"
            )
        if speed is not None:
            if np.ndim(speed) != 0 or not (np.isfinite(speed) and speed > 0):
                raise ParameterError(
                    "speed", speed, "one finite number > 0 (per-segment times go in durations=)"
                )
            d = seg / float(speed)
        else:
            assert durations is not None
            d = as_vector("durations", durations, w.shape[0] - 1)
            if np.any(d <= 0):
                raise ParameterError("durations", d.tolist(), "> 0")
        object.__setattr__(self, "waypoints", readonly(w))
        object.__setattr__(self, "durations", readonly(np.asarray(d, float)))
        object.__setattr__(self, "_times", readonly(np.concatenate([[0.0], np.cumsum(d)])))

    @property
    def dim(self) -> int:
        """Dimension of the waypoints."""
        return int(self.waypoints.shape[1])

    @property
    def vertices(self) -> NDArray[np.float64]:
        """The waypoints, shape (K, m)."""
        return self.waypoints

    @property
    def vertex_times(self) -> NDArray[np.float64]:
        """Time at which each waypoint is commanded, shape (K,), s."""
        return self._times

    @property
    def change_times(self) -> NDArray[np.float64]:
        """Times of the direction changes at the inner vertices, shape (K − 2,), s."""
        return self._times[1:-1]

    @property
    def duration(self) -> float:
        """Time to the last waypoint, s."""
        return float(self._times[-1])

    def __call__(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Commanded position and velocity at time t (s)."""
        T = self._times
        w = self.waypoints
        if t < 0.0:
            return w[0].copy(), np.zeros(self.dim)
        if t >= T[-1]:
            return w[-1].copy(), np.zeros(self.dim)
        i = int(np.searchsorted(T, t, side="right") - 1)
        v = (w[i + 1] - w[i]) / (T[i + 1] - T[i])
        return w[i] + v * (t - T[i]), v

    def evaluate_many(self, times: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Vectorised :meth:`__call__` over many times.

        Increasing times (a run's samples) are filled segment by segment; any others by
        a search per time. Both give :meth:`__call__`'s values.
        """
        ts = np.asarray(times, float)
        T, w = self._times, self.waypoints
        if ts.ndim == 1 and np.all(ts[1:] >= ts[:-1]):
            U = self._command_sorted(ts)
            return U[:, : self.dim], U[:, self.dim :]
        i = np.clip(np.searchsorted(T, ts, side="right") - 1, 0, len(T) - 2)
        v = (w[i + 1] - w[i]) / (T[i + 1] - T[i])[:, None]
        X = w[i] + v * (ts - T[i])[:, None]
        before, after = ts < 0.0, ts >= T[-1]
        X[before], X[after] = w[0], w[-1]
        v[before | after] = 0.0
        return X, v

    def command_many(self, times: ArrayLike) -> NDArray[np.float64]:
        """u_m = [x_rd; ẋ_rd] at many times, shape (len(times), 2m), filled in place."""
        ts = np.asarray(times, float)
        if ts.ndim == 1 and np.all(ts[1:] >= ts[:-1]):
            return self._command_sorted(ts)
        return super().command_many(ts)

    def _command_sorted(self, ts: NDArray[np.float64]) -> NDArray[np.float64]:
        """[x_rd, ẋ_rd] for non-decreasing times, shape (N, 2m): one slice a segment."""
        T, w, m = self._times, self.waypoints, self.dim
        U = np.zeros((ts.size, 2 * m))
        X, V = U[:, :m], U[:, m:]
        cuts = np.searchsorted(ts, T, side="left")  # T[0] = 0: before it, at rest at w[0]
        X[: cuts[0]] = w[0]
        for i in range(len(T) - 1):
            a, b = cuts[i], cuts[i + 1]
            if a < b:
                V[a:b] = (w[i + 1] - w[i]) / (T[i + 1] - T[i])
                X[a:b] = w[i] + (ts[a:b] - T[i])[:, None] * V[a]
        X[cuts[-1] :] = w[-1]
        return U

    def describe(self) -> dict[str, object]:
        """Waypoints and timing."""
        return {
            "type": type(self).__name__,
            "dim": self.dim,
            "waypoints": self.waypoints.tolist(),
            "vertex_times": self._times.tolist(),
            "closed": self.closed,
        }


_CORNERS = {"ll": (-1, -1), "lr": (1, -1), "ur": (1, 1), "ul": (-1, 1)}


def SquareTrajectory(
    side: float,
    speed: float,
    center: Sequence[float] = (0.0, 0.0),
    start_corner: str = "lr",
    direction: str = "ccw",
) -> PolylineTrajectory:
    """A square traced once at constant speed, as in the paper's Sec. VI.

    Parameters
    ----------
    side : float
        Side length, m.
    speed : float
        Constant speed, m/s.
    center : sequence of float, optional
        Centre (x, y), m.
    start_corner : {"lr", "ur", "ul", "ll"}, optional
        Starting corner (lower/upper, left/right); the paper starts at "lr",
        (6.3, −6.3) m.
    direction : {"ccw", "cw"}, optional
        Travel direction; the paper goes counter-clockwise (first along +y).

    Returns
    -------
    PolylineTrajectory
        Closed, five waypoints (the start repeated at the end).
    """
    if not (np.isfinite(side) and side > 0):
        raise ParameterError("side", side, "finite and > 0")
    if start_corner not in _CORNERS:
        raise ParameterError("start_corner", start_corner, f"one of {sorted(_CORNERS)}")
    if direction not in ("ccw", "cw"):
        raise ParameterError("direction", direction, "'ccw' or 'cw'")
    c = as_vector("center", center, 2)
    order = ["lr", "ur", "ul", "ll"]
    if direction == "cw":
        order = order[::-1]
    k = order.index(start_corner)
    seq = order[k:] + order[:k] + [start_corner]
    h = 0.5 * side
    pts = np.array([c + h * np.array(_CORNERS[s], float) for s in seq])
    return PolylineTrajectory(pts, speed=speed, closed=True)


@dataclass(frozen=True, init=False, eq=False)
class HarmonicTrajectory(Trajectory):
    """Smooth excursions from a start point, at rest at t = 0: a closed Lissajous figure.

    x_rd,j(t) = c_j + a_j s_j(t)² with s_j = (1 − cos(ω_j t)) / 2 and ω_j = 2π h_j / T, so
    every component starts at c_j with zero velocity and zero acceleration (a controller
    whose gains start at zero is not asked for a jump), reaches c_j + a_j and comes back
    once per T / h_j, and the whole path repeats every T. Its travel (max − min) is |a_j|
    per component.

    Parameters
    ----------
    center : array_like
        Start point c, shape (m,), output units (m, rad).
    amplitude : array_like
        Signed excursions a, shape (m,), output units.
    period : float
        T, s, > 0.
    harmonics : array_like of int, optional
        h_j ≥ 1 per component; 1 for even and 2 for odd components by default (so two
        components trace a figure, not a line).
    """

    center: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    period: float
    harmonics: NDArray[np.float64]

    def __init__(
        self,
        center: ArrayLike,
        amplitude: ArrayLike,
        period: float,
        harmonics: ArrayLike | None = None,
    ) -> None:
        c = as_vector("center", center)
        a = as_vector("amplitude", amplitude, c.shape[0])
        if not (np.isfinite(period) and period > 0):
            raise ParameterError("period", period, "finite and > 0 (s)")
        h: NDArray[np.float64] = (
            1.0 + (np.arange(c.shape[0]) % 2).astype(float)
            if harmonics is None
            else as_vector("harmonics", harmonics, c.shape[0])
        )
        if np.any(h < 1) or np.any(h != np.round(h)):
            raise ParameterError("harmonics", h.tolist(), "integers >= 1")
        object.__setattr__(self, "center", readonly(c))
        object.__setattr__(self, "amplitude", readonly(a))
        object.__setattr__(self, "period", float(period))
        object.__setattr__(self, "harmonics", readonly(h))

    @property
    def dim(self) -> int:
        """Dimension m."""
        return int(self.center.shape[0])

    @property
    def travel(self) -> NDArray[np.float64]:
        """Travel (max − min) of each component over a period, shape (m,)."""
        return np.abs(self.amplitude)

    def __call__(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Commanded position and velocity at time t (s); at rest at c before t = 0."""
        X, V = self.evaluate_many([t])
        return X[0], V[0]

    def evaluate_many(self, times: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Vectorised :meth:`__call__` over many times."""
        ts = np.maximum(np.asarray(times, float), 0.0)[:, None]
        w = 2.0 * np.pi * self.harmonics / self.period
        s = 0.5 * (1.0 - np.cos(w * ts))
        X = self.center + self.amplitude * s**2
        V = self.amplitude * s * w * np.sin(w * ts)
        return X, V

    def describe(self) -> dict[str, object]:
        """Start point, amplitudes, period and harmonics."""
        return {
            "type": type(self).__name__,
            "dim": self.dim,
            "center": self.center.tolist(),
            "amplitude": self.amplitude.tolist(),
            "period": self.period,
            "harmonics": self.harmonics.tolist(),
        }


class CallableTrajectory(Trajectory):
    """Wrap a user function t ↦ (x_rd, ẋ_rd).

    Parameters
    ----------
    fn : callable
        ``fn(t) -> (x_rd, xdot_rd)``, two arrays of shape (dim,).
    dim : int
        Dimension m.
    """

    def __init__(self, fn: Callable[[float], tuple[ArrayLike, ArrayLike]], dim: int) -> None:
        if not callable(fn):
            raise ParameterError("fn", fn, "callable as fn(t) -> (x_rd, xdot_rd)")
        if int(dim) != dim or dim < 1:
            raise ParameterError("dim", dim, "a positive integer")
        self._fn = fn
        self._dim = int(dim)

    @property
    def dim(self) -> int:
        """Dimension m."""
        return self._dim

    def __call__(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Call the wrapped function and check its result."""
        x, v = self._fn(t)
        return (
            as_vector("trajectory position", x, self._dim),
            as_vector("trajectory velocity", v, self._dim),
        )
