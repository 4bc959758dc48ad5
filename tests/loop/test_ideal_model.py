"""Ideal model (7): validation and exact zero-order-hold discretisation."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from fjmanip import IdealModel
from fjmanip.errors import DimensionError, ParameterError
from fjmanip.paper import paper_ideal_model
from fjmanip.steppers.native import native_ideal_states


def test_paper_matrices_as_printed():
    im = paper_ideal_model()
    wn, z, a = 10.0, 0.9, 0.5
    A = np.array(
        [[0, 0, 1, 0], [0, 0, 0, 1], [-(wn**2), 0, -2 * z * wn, 0], [0, -(wn**2), 0, -2 * z * wn]]
    )
    B = np.zeros((4, 4))
    B[2, 0] = B[3, 1] = wn**2
    C = np.array([[a, 0, 1, 0], [0, a, 0, 1]])
    np.testing.assert_array_equal(im.A, A)
    np.testing.assert_array_equal(im.B, B)
    np.testing.assert_array_equal(im.C, C)


def test_discretisation_against_matrix_exponential():
    im = paper_ideal_model()
    dt = 1e-3
    d = im.discretize(dt)
    np.testing.assert_allclose(d.Phi, scipy.linalg.expm(im.A * dt), rtol=1e-13, atol=1e-15)
    # Gamma = A^-1 (Phi - I) B (A invertible here)
    np.testing.assert_allclose(
        d.Gamma, np.linalg.solve(im.A, (d.Phi - np.eye(4)) @ im.B), rtol=1e-9, atol=1e-14
    )


def test_discrete_step_equals_continuous_solution_with_held_input():
    im = paper_ideal_model()
    d = im.discretize(0.05)
    x0 = np.array([6.3, -6.3, 0.0, 0.84])
    u = np.array([6.0, -5.0, 0.0, 0.84])
    sol = solve_ivp(lambda t, x: im.derivative(x, u), (0, 0.05), x0, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(d.step(x0, u), sol.y[:, -1], rtol=1e-9, atol=1e-10)


def test_ramp_lag_is_two_zeta_over_omega_times_speed():
    im = paper_ideal_model(1)
    d = im.discretize(1e-3)
    x = np.zeros(2)
    v = 0.84
    for k in range(5000):
        t = k * 1e-3
        x = d.step(x, np.array([v * t, v]))
    lag = v * 5.0 - x[0]
    # continuous lag 2 zeta / omega_n v = 0.1512 m (BENCHMARK.md), plus half a sample of
    # the zero-order-held ramp, v dt / 2
    assert lag == pytest.approx(v * (2 * 0.9 / 10 + 0.5e-3), rel=1e-6)


def test_validation():
    with pytest.raises(DimensionError, match="multiple"):
        IdealModel(-np.eye(3), np.eye(3), np.ones((2, 3)))
    with pytest.raises(DimensionError):
        IdealModel(-np.eye(2), np.eye(3), np.eye(2))
    with pytest.raises(ParameterError, match="Hurwitz"):
        IdealModel(np.eye(2), np.eye(2), np.eye(2))
    with pytest.raises(ParameterError):
        IdealModel.second_order(2, -1.0, 0.9, 0.5)


@pytest.mark.parametrize("N", [1, 2, 7, 63, 64, 65, 1000])
@pytest.mark.parametrize("m", [1, 2, 6])
def test_block_states_equal_the_step_recursion(N, m, rng):
    d = IdealModel.second_order(m, 10.0, 0.7, 0.5).discretize(1e-3)
    U = rng.normal(size=(N, 2 * m))
    x0 = rng.normal(size=2 * m)
    X = d.states(x0, U)
    x, ref = x0, []
    for k in range(N):
        ref.append(x)
        x = d.step(x, U[k])
    assert X.shape == (N, 2 * m)
    np.testing.assert_allclose(X, np.array(ref), rtol=0, atol=1e-12)
    # another block length gives the same sequence
    np.testing.assert_allclose(d.states(x0, U, block=5), X, rtol=0, atol=1e-12)
    # and so does the compiled recursion, with y_m = C_m x_m
    compiled = native_ideal_states(d.Phi, d.Gamma, d.C, x0, U)
    if compiled is not None:
        np.testing.assert_allclose(compiled[0], X, rtol=0, atol=1e-12)
        np.testing.assert_allclose(compiled[1], X @ d.C.T, rtol=0, atol=1e-12)


def test_block_states_refuse_mismatched_shapes():
    d = IdealModel.second_order(2, 10.0, 0.7, 0.5).discretize(1e-3)
    with pytest.raises(DimensionError, match="ideal-model initial state"):
        d.states(np.zeros(3), np.zeros((5, 4)))
    with pytest.raises(DimensionError):
        d.states(np.zeros(4), np.zeros((5, 3)))
