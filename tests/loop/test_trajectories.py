"""Commanded trajectories: the paper's square, waypoints, callables."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip import CallableTrajectory, PolylineTrajectory, SquareTrajectory
from fjmanip.errors import DimensionError, NonFiniteInputError, ParameterError
from fjmanip.paper import paper_trajectory


def test_paper_square():
    tr = paper_trajectory()
    np.testing.assert_allclose(
        tr.vertices, [[6.3, -6.3], [6.3, 6.3], [-6.3, 6.3], [-6.3, -6.3], [6.3, -6.3]]
    )
    np.testing.assert_allclose(tr.vertex_times, [0, 15, 30, 45, 60])
    np.testing.assert_allclose(tr.change_times, [15, 30, 45])
    x, v = tr(0.0)
    np.testing.assert_allclose(x, [6.3, -6.3])
    np.testing.assert_allclose(v, [0.0, 0.84])  # velocity jumps at t = 0
    x, v = tr(20.0)
    np.testing.assert_allclose(x, [6.3 - 0.84 * 5, 6.3])
    np.testing.assert_allclose(v, [-0.84, 0.0])
    np.testing.assert_allclose(tr(61.0)[1], 0.0)


def test_square_options():
    tr = SquareTrajectory(2.0, 1.0, center=(1.0, 1.0), start_corner="ll", direction="cw")
    np.testing.assert_allclose(tr.vertices[:2], [[0, 0], [0, 2]])


def test_waypoints_with_durations():
    tr = PolylineTrajectory([[0, 0, 0], [1, 0, 0], [1, 2, 0]], durations=[1.0, 4.0])
    np.testing.assert_allclose(tr(3.0)[0], [1.0, 1.0, 0.0])
    np.testing.assert_allclose(tr(3.0)[1], [0.0, 0.5, 0.0])


def test_callable():
    tr = CallableTrajectory(lambda t: ([np.sin(t)], [np.cos(t)]), 1)
    assert tr(0.0)[1][0] == 1.0
    bad = CallableTrajectory(lambda t: ([np.nan], [0.0]), 1)
    with pytest.raises(NonFiniteInputError):
        bad(0.0)


def test_bad_input():
    with pytest.raises(ParameterError):
        PolylineTrajectory([[0, 0], [1, 1]])
    with pytest.raises(ParameterError):
        PolylineTrajectory([[0, 0], [0, 0]], speed=1.0)
    with pytest.raises(DimensionError):
        PolylineTrajectory([[0, 0]], speed=1.0)
    with pytest.raises(ParameterError):
        SquareTrajectory(-1.0, 1.0)


@pytest.mark.parametrize("order", ["increasing", "shuffled"])
def test_polyline_evaluate_many_matches_single_calls(order):
    """Both paths of evaluate_many (by segment for a run's times, by search otherwise)
    give __call__'s values, at the vertices, before t = 0 and after the last waypoint."""
    tr = PolylineTrajectory([[0, 0], [1, 0], [1, 2], [3, 2]], durations=[0.5, 2.0, 1.25])
    ts = np.concatenate([[-1.0, -0.25, 0.0], np.linspace(0, 4, 401), tr.vertex_times, [9.0]])
    ts = np.sort(ts) if order == "increasing" else np.random.default_rng(3).permutation(ts)
    X, V = tr.evaluate_many(ts)
    np.testing.assert_array_equal(tr.command_many(ts), np.hstack([X, V]))
    for t, x, v in zip(ts, X, V, strict=True):
        x1, v1 = tr(float(t))
        np.testing.assert_allclose(x, x1, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(v, v1)
