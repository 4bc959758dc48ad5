"""Stiffness models against eqs. (A3)–(A4), pointwise."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip import CubicSoftWindupStiffness, LinearStiffness
from fjmanip.errors import DimensionError, NonFiniteInputError, ParameterError
from fjmanip.paper import PAPER


@pytest.fixture
def cubic():
    return CubicSoftWindupStiffness([PAPER.a1] * 2, [PAPER.a2] * 2, [PAPER.k_sw] * 2, PAPER.a_sw)


def test_linear_torque_and_potential():
    s = LinearStiffness([500.0, 200.0])
    d = np.array([0.01, -0.02])
    np.testing.assert_allclose(s.torque(d), [5.0, -4.0])
    assert s.potential(d) == pytest.approx(0.5 * (500 * 1e-4 + 200 * 4e-4))


def test_cubic_soft_windup_equals_eq_A3_A4(cubic):
    for d1 in np.linspace(-0.2, 0.2, 41):
        d = np.array([d1, -0.5 * d1])
        expected = np.array([500 * x**3 + 500 * x - 10 * np.exp(-3000 * x**2) * x for x in d])
        np.testing.assert_allclose(cubic.torque(d), expected, rtol=1e-14, atol=1e-15)


def test_soft_windup_dip_near_zero(cubic):
    k0 = cubic.tangent_stiffness(np.zeros(2))
    np.testing.assert_allclose(k0, PAPER.a2 - PAPER.k_sw)  # 490 N·m/rad at δ = 0
    far = cubic.tangent_stiffness(np.full(2, 0.1))
    assert np.all(far > PAPER.a2)  # away from zero the dip has vanished, the cubic stiffens
    # the dip is confined to |δ| of order 1/sqrt(a_sw) ~ 0.018 rad
    np.testing.assert_allclose(
        cubic.tangent_stiffness(np.full(2, 0.06)), PAPER.a2 + 3 * PAPER.a1 * 0.06**2, rtol=1e-3
    )


def test_tangent_and_potential_are_consistent(cubic):
    d = np.array([0.013, -0.04])
    h = 1e-7
    fd = (cubic.torque(d + h) - cubic.torque(d - h)) / (2 * h)
    np.testing.assert_allclose(cubic.tangent_stiffness(d), fd, rtol=1e-6)
    e = np.eye(2) * h
    grad = [(cubic.potential(d + e[i]) - cubic.potential(d - e[i])) / (2 * h) for i in range(2)]
    np.testing.assert_allclose(grad, cubic.torque(d), rtol=1e-6)
    assert cubic.potential(np.zeros(2)) == 0.0


@pytest.mark.parametrize("k", [[0.0, 1.0], [-5.0, 500.0]])
def test_zero_or_negative_stiffness_rejected(k):
    with pytest.raises(ParameterError, match="> 0"):
        LinearStiffness(k)


def test_nan_rejected():
    with pytest.raises(NonFiniteInputError):
        LinearStiffness([np.nan, 1.0])


def test_wrong_shape_rejected():
    with pytest.raises(DimensionError):
        LinearStiffness([[1.0, 2.0]])
    with pytest.raises(DimensionError):
        CubicSoftWindupStiffness([1.0], [500.0, 500.0], [10.0, 10.0], 3000.0)


def test_windup_deeper_than_stiffness_rejected():
    with pytest.raises(ParameterError, match="k_sw"):
        CubicSoftWindupStiffness([1.0], [5.0], [10.0], 3000.0)


def test_frozen():
    s = LinearStiffness([1.0])
    with pytest.raises(AttributeError):
        s.k = np.array([2.0])  # type: ignore[misc]
    with pytest.raises(ValueError):
        s.k[0] = 3.0
