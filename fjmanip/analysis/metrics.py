"""Performance metrics of the paper's benchmark (BENCHMARK.md, "Metrics").

All functions are plain array functions; :func:`polyline_metrics` gathers them for a
result tracked along a :class:`~fjmanip.trajectories.PolylineTrajectory`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import DimensionError
from ..loop.trajectories import PolylineTrajectory
from ..result.result import SimulationResult

__all__ = [
    "corner_overshoots",
    "distance_to_polyline",
    "gain_peaks",
    "peak_torques",
    "polyline_errors",
    "polyline_metrics",
    "segment_errors",
    "settled",
]

#: :func:`settled`: the error allowed at the end of a run, as a share of the path's size.
SETTLE_SHARE = 0.05


def distance_to_polyline(
    points: ArrayLike, vertices: ArrayLike, closed: bool = False
) -> NDArray[np.float64]:
    """Euclidean distance from each point to a polyline.

    Parameters
    ----------
    points : array_like
        Shape (N, d).
    vertices : array_like
        Shape (K, d); consecutive vertices are joined by segments.
    closed : bool, optional
        Also join the last vertex to the first.

    Returns
    -------
    numpy.ndarray
        Shape (N,).
    """
    P = np.atleast_2d(np.asarray(points, float))
    V = np.asarray(vertices, float)
    if V.ndim != 2 or V.shape[1] != P.shape[1]:
        raise DimensionError("vertices", f"(K, {P.shape[1]})", V.shape)
    if closed and not np.allclose(V[0], V[-1]):
        V = np.vstack([V, V[:1]])
    A, B = V[:-1], V[1:]
    AB = B - A  # (S, d)
    L2 = np.einsum("sd,sd->s", AB, AB)
    L2 = np.where(L2 > 0, L2, 1.0)
    best: NDArray[np.float64] | None = None
    for k in range(A.shape[0]):  # one segment at a time: (N, d) temporaries, not (N, S, d)
        s = np.clip(np.einsum("nd,d->n", P - A[k], AB[k]) / L2[k], 0.0, 1.0)
        diff = P - (A[k] + s[:, None] * AB[k])
        d2 = np.add.reduce(diff * diff, axis=1)
        best = d2 if best is None else np.minimum(best, d2)
    if best is None:  # a single vertex
        diff = P - V[0]
        best = np.add.reduce(diff * diff, axis=1)
    return np.asarray(np.sqrt(best), float)


def corner_overshoots(
    t: ArrayLike,
    path: ArrayLike,
    vertices: ArrayLike,
    change_times: ArrayLike,
    window: float | None = None,
    closed: bool = True,
    distance: ArrayLike | None = None,
) -> list[float]:
    """Positioning overshoot at each direction change.

    The largest distance from the achieved path to the desired polyline over
    t ∈ [t_c, t_c + window) (BENCHMARK.md). ``window`` defaults to the time to the
    next change (or to the end of the run for the last one).

    ``distance``, the path's distance to the polyline at each sample (shape (N,), m),
    saves computing it again where the caller has it.

    Returns
    -------
    list of float
        One value per change time, m (NaN where the window holds no sample).
    """
    tt = np.asarray(t, float)
    d = (
        distance_to_polyline(path, vertices, closed)
        if distance is None
        else np.asarray(distance, float)
    )
    tc = np.asarray(change_times, float)
    out = []
    for i, c in enumerate(tc):
        if window is not None:
            end = c + window
        else:
            end = tc[i + 1] if i + 1 < tc.size else np.inf
        sel = (tt >= c) & (tt < end)
        out.append(float(d[sel].max()) if np.any(sel) else float("nan"))
    return out


def peak_torques(t: ArrayLike, tau: ArrayLike, after: float | None = None) -> list[float]:
    """Max |τ_i| per joint, over the whole run or over t > ``after`` (s); N·m."""
    tt = np.asarray(t, float)
    T = np.asarray(tau, float)
    sel = np.ones(tt.shape, bool) if after is None else tt > after
    if not np.any(sel):
        return [float("nan")] * T.shape[1]
    return np.abs(T[sel]).max(axis=0).tolist()


def segment_errors(
    t: ArrayLike, path: ArrayLike, trajectory: PolylineTrajectory
) -> list[dict[str, float]]:
    """RMS and maximum distance to each side of a polyline, over that side's time window.

    Returns
    -------
    list of dict
        Per segment: ``{"t0", "t1", "rms_m", "max_m"}``.
    """
    tt = np.asarray(t, float)
    P = np.asarray(path, float)
    V, T = trajectory.vertices, trajectory.vertex_times
    out = []
    for i in range(V.shape[0] - 1):
        sel = (tt >= T[i]) & (tt < T[i + 1])
        if not np.any(sel):
            continue
        d = distance_to_polyline(P[sel], V[i : i + 2])
        out.append(
            {
                "t0": float(T[i]),
                "t1": float(T[i + 1]),
                "rms_m": float(np.sqrt(np.mean(d**2))),
                "max_m": float(d.max()),
            }
        )
    return out


def gain_peaks(log: dict[str, NDArray[np.float64]]) -> dict[str, float]:
    """Largest magnitude reached by each logged adaptive gain (K_e, K_x, K_u)."""
    return {k: float(np.abs(v).max()) for k, v in log.items() if k.startswith("K_") and v.size}


def polyline_metrics(
    result: SimulationResult, trajectory: PolylineTrajectory, torque_after: float = 1.0
) -> dict[str, Any]:
    """The benchmark's metrics for a result that tracked ``trajectory``.

    Parameters
    ----------
    result : SimulationResult
        The run.
    trajectory : PolylineTrajectory
        The path it was commanded to follow.
    torque_after : float, optional
        Peak torques are also taken over t > torque_after, s.


    Returns
    -------
    dict
        ``overshoot_m`` (per direction change), ``peak_torque_Nm``,
        ``peak_torque_after_1s_Nm``, ``rms_error_m`` and ``max_error_m`` (distance of
        the path to the desired polyline over the whole run), ``segments`` (per side),
        ``ideal_model_error_rms_m`` and ``..._max_m`` (path against the ideal model's
        path x_rm), ``time_error_rms_m`` (against x_rd(t)), ``gain_peaks``.
    """
    t, path = result.t, result.x
    m = trajectory.dim
    errors = polyline_errors(t, path, trajectory)
    d = errors.pop("distance")
    ideal = result.x_m[:, :m]
    e_ideal = np.linalg.norm(path - ideal, axis=1)
    e_time = np.linalg.norm(path - result.u_m[:, :m], axis=1)
    return {
        "overshoot_m": errors["overshoot_m"],
        "peak_torque_Nm": peak_torques(t, result.tau),
        "peak_torque_after_1s_Nm": peak_torques(t, result.tau, after=torque_after),
        "rms_error_m": errors["rms_error_m"],
        "max_error_m": errors["max_error_m"],
        "segments": segment_errors(t, path, trajectory),
        "ideal_model_error_rms_m": float(np.sqrt(np.mean(e_ideal**2))) if d.size else None,
        "ideal_model_error_max_m": float(e_ideal.max()) if d.size else None,
        "time_error_rms_m": float(np.sqrt(np.mean(e_time**2))) if d.size else None,
        "gain_peaks": gain_peaks(result.controller_log),
        "settled": errors["settled"],
    }


def polyline_errors(
    t: ArrayLike, path: ArrayLike, trajectory: PolylineTrajectory
) -> dict[str, Any]:
    """The path's errors against a polyline, its distance computed once.

    Parameters
    ----------
    t : array_like
        Sample times, shape (N,), s.
    path : array_like
        The achieved path, shape (N, m).
    trajectory : PolylineTrajectory
        The commanded polyline.

    Returns
    -------
    dict
        ``overshoot_m`` (per direction change), ``rms_error_m``, ``max_error_m``,
        ``settled`` (:func:`settled`) and ``distance`` (per sample, shape (N,)), as in
        :func:`polyline_metrics`.
    """
    tt = np.asarray(t, float)
    d = distance_to_polyline(path, trajectory.vertices, trajectory.closed)
    return {
        "overshoot_m": corner_overshoots(
            tt,
            path,
            trajectory.vertices,
            trajectory.change_times,
            closed=trajectory.closed,
            distance=d,
        ),
        "rms_error_m": float(np.sqrt(np.mean(d**2))) if d.size else float("nan"),
        "max_error_m": float(d.max()) if d.size else float("nan"),
        "settled": _settled_on(trajectory, tt, d) if d.size else False,
        "distance": d,
    }


def _settled_on(trajectory: PolylineTrajectory, t: NDArray[np.float64], d: Any) -> bool:
    """:func:`settled` over the last third of the final side, against the longest side."""
    v = np.asarray(trajectory.vertices, float)
    sides = np.linalg.norm(np.diff(v, axis=0), axis=1)
    times = np.asarray(trajectory.vertex_times, float)
    start = times[-1] - (times[-1] - times[-2]) / 3.0
    return settled(t, d, float(sides.max()), start=start)


def settled(
    t: ArrayLike,
    distance: ArrayLike,
    size: float,
    *,
    start: float,
    share: float = SETTLE_SHARE,
) -> bool:
    """Whether a stable run has settled onto its path by the end.

    A run that neither diverges nor converges (a bounded oscillation, possibly chaotic)
    has no reproducible error metric: its digits depend on the processor's rounding. It is
    told apart by this test, which is robust: from ``start`` to the end, the largest
    distance from the commanded path must be at most ``share`` of the path's size. On
    the paper's square (the last third of the final side, 5 % of a side) converged runs
    stay within ~0.3 % of the side there, a bounded oscillation reaches half of it.

    Parameters
    ----------
    t : array_like
        Sample times, shape (N,), s.
    distance : array_like
        Distance to the commanded path per sample, shape (N,), output units.
    size : float
        The commanded path's size (e.g. its longest side), output units, > 0.
    start : float
        Start of the judged window, s (after the last transient the path asks for).
    share : float, optional
        Largest distance allowed there, as a share of ``size``.
    """
    tv, dv = np.asarray(t, float), np.asarray(distance, float)
    if tv.size == 0 or not np.all(np.isfinite(dv)):
        return False
    window = tv >= min(start, tv[-1])
    return bool(dv[window].max() <= share * size)
