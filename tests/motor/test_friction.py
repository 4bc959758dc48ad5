"""Friction models against eq. (A5)."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip import NoFriction, TanhFriction, ViscousFriction
from fjmanip.errors import DimensionError, ParameterError
from fjmanip.paper import PAPER


def test_tanh_friction_equals_eq_A5():
    f = TanhFriction(np.array(PAPER.gamma_friction))
    g1, g2, g3, g4, g5, g6 = PAPER.gamma_friction
    for v in np.linspace(-1, 1, 81):
        dq = np.array([v, -2 * v])
        exp = g1 * (np.tanh(g2 * dq) - np.tanh(g3 * dq)) + g4 * np.tanh(g5 * dq) + g6 * dq
        np.testing.assert_allclose(f.torque(dq), exp, rtol=1e-14, atol=1e-15)


def test_tanh_friction_is_odd_and_dissipative():
    f = TanhFriction(np.array(PAPER.gamma_friction))
    v = np.linspace(-2, 2, 401)
    np.testing.assert_allclose(f.torque(-v), -f.torque(v))
    assert np.all(f.torque(v) * v >= 0) and f.dissipative


def test_per_joint_parameters():
    g = np.array([PAPER.gamma_friction, [1, 10, 5, 1, 10, 1]]).T
    f = TanhFriction(g)
    assert f.n == 2
    t = f.torque(np.array([0.1, 0.1]))
    assert t[0] != t[1]


def test_bad_parameters():
    with pytest.raises(DimensionError):
        TanhFriction([1.0, 2.0])
    with pytest.raises(ParameterError):
        TanhFriction([0.5, 150, 50, 2, 100, -0.5])
    with pytest.raises(ParameterError):
        ViscousFriction([0.0])


def test_no_friction():
    np.testing.assert_array_equal(NoFriction().torque(np.ones(3)), 0.0)
