"""An output's Taylor series along q's jet against the output evaluated along the path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fjmanip.errors import ParameterError
from fjmanip.outputs import JointSpaceOutput, TaskSpaceOutput
from fjmanip.outputs.series import OutputSeries, log_rate_coefficients
from fjmanip.paper import paper_robot
from fjmanip.plant import flexible_arm
from fjmanip.robot.taylor import derivative

Q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])


def test_the_log_rate_series_is_beta_in_closed_form():
    """Σ b_m θ²ᵐ against β(θ²) = 1/θ² − (1 + cos θ)/(2θ sin θ), to the chart's edge."""
    b = log_rate_coefficients()
    assert b[0] == pytest.approx(1 / 12) and b[1] == pytest.approx(1 / 720)
    for th in (1e-3, 0.5, 2.0, 3.0):
        closed = 1 / th**2 - (1 + np.cos(th)) / (2 * th * np.sin(th))
        series = float(np.polynomial.polynomial.polyval(th * th, b))
        assert series == pytest.approx(closed, rel=1e-9, abs=1e-12), th


@pytest.mark.parametrize("comps", [("x", "y", "z"), ("x", "y", "z", "rx", "ry", "rz"), ("rz", "x")])
@pytest.mark.parametrize("reference", ["at the start", "identity"])
def test_the_series_sums_to_the_output_along_the_path(comps, reference):
    """Coefficients 0 and 1 are x and ẋ; the series sums to x(q(t)) to O(t^L)."""
    link = flexible_arm("ur5").link
    rot = link.frame_kinematics(Q0, np.zeros(6)).rotation if reference == "at the start" else None
    out = TaskSpaceOutput(comps, reference_rotation=rot)
    series = OutputSeries(out, link)
    rng = np.random.default_rng(0)
    L = 9
    jet = rng.normal(size=(L, 6)) / np.array([math.factorial(k) for k in range(L)])[:, None]
    jet[0] = Q0 + 0.1 * rng.normal(size=6)
    x = series(jet)
    now = out.evaluate(link, jet[0], jet[1])
    np.testing.assert_allclose(x[0], now.x, atol=1e-13)
    np.testing.assert_allclose(x[1], now.xdot, atol=1e-12)
    residuals = []
    for t in (0.1, 0.05):
        pw = t ** np.arange(L)
        residuals.append(np.abs(out.evaluate(link, pw @ jet, pw[:-1] @ derivative(jet)).x
                                - pw @ x).max())  # fmt: skip
    assert 0.5 * 2**L < residuals[0] / residuals[1] < 2 * 2**L, residuals


def test_joint_space_is_q_itself_and_a_batch_is_taken_member_by_member():
    link = paper_robot()
    jet = np.random.default_rng(1).normal(size=(5, 3, 2))
    np.testing.assert_array_equal(OutputSeries(JointSpaceOutput(1.0).bind(link), link)(jet), jet)
    planar = OutputSeries(TaskSpaceOutput(("x", "y")), link)
    whole = planar(jet)
    for b in range(3):
        np.testing.assert_allclose(whole[:, b], planar(jet[:, b]), atol=1e-13)


def test_an_output_without_a_known_series_is_refused():
    with pytest.raises(ParameterError, match="JointSpaceOutput or a TaskSpaceOutput"):
        OutputSeries(object(), paper_robot())  # type: ignore[arg-type]
