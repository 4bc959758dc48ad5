"""Metrics on synthetic paths with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip.analysis.metrics import (
    corner_overshoots,
    distance_to_polyline,
    gain_peaks,
    peak_torques,
    polyline_metrics,
    segment_errors,
)
from fjmanip.loop.trajectories import SquareTrajectory
from fjmanip.result import SimulationResult

SQUARE = np.array([[1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0]])


def test_distance_to_closed_square():
    pts = np.array([[0.0, 0.0], [1.5, 0.0], [1.0, 0.3], [2.0, 2.0], [0.0, -1.2]])
    d = distance_to_polyline(pts, SQUARE, closed=True)
    np.testing.assert_allclose(d, [1.0, 0.5, 0.0, np.sqrt(2), 0.2], atol=1e-15)


def test_open_polyline_excludes_closing_side():
    d = distance_to_polyline([[0.0, -1.0]], SQUARE, closed=False)
    assert d[0] == pytest.approx(1.0)  # nearest is the side x = 1 or y = 1 -> 1.0


def test_corner_overshoot_windows():
    t = np.linspace(0, 4, 401)
    path = np.zeros((t.size, 2))
    path[:, 0] = 1.0  # on the right side ...
    path[:, 1] = -1.0 + t / 2
    path[(t >= 1.0) & (t < 1.1)] = [1.2, 0.0]  # ... a 0.2 m bulge after change 1
    path[(t >= 2.5) & (t < 2.6)] = [1.0, 0.0]
    path[(t >= 2.5) & (t < 2.6), 0] = 1.35  # 0.35 m after change 2
    out = corner_overshoots(t, path, SQUARE, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(out, [0.2, 0.35, 0.0], atol=1e-12)


def test_peak_torques():
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    tau = np.array([[10, -20], [1, 2], [3, 4], [-7, 1], [2, -5]], float)
    assert peak_torques(t, tau) == [10, 20]
    assert peak_torques(t, tau, after=1.0) == [7, 5]


def test_segment_errors_and_gain_peaks():
    tr = SquareTrajectory(2.0, 1.0, start_corner="lr")
    t = np.array([0.5, 1.0, 2.5])
    path = np.array([[1.1, -0.5], [1.3, 0.0], [0.0, 1.0]])
    segs = segment_errors(t, path, tr)
    assert segs[0]["max_m"] == pytest.approx(0.3)
    assert segs[0]["rms_m"] == pytest.approx(np.sqrt((0.01 + 0.09) / 2))
    assert segs[1]["max_m"] == pytest.approx(0.0)
    assert gain_peaks({"K_e": np.array([[1, -3.0]]), "u": np.ones(3)}) == {"K_e": 3.0}


def test_polyline_metrics_of_perfect_tracking():
    tr = SquareTrajectory(2.0, 1.0)
    t = np.linspace(0, 8, 801)[:-1]
    xd = tr.sample(t)
    vd = np.array([tr(s)[1] for s in t])
    sig = {
        "t": t,
        "x": xd,
        "x_m": np.hstack([xd, vd]),
        "u_m": np.hstack([xd, vd]),
        "tau": np.ones((t.size, 2)),
    }
    m = polyline_metrics(SimulationResult(sig), tr)
    np.testing.assert_allclose(m["overshoot_m"], 0.0, atol=1e-12)
    assert m["rms_error_m"] == pytest.approx(0.0, abs=1e-12)
    assert m["ideal_model_error_max_m"] == 0.0
