"""The command's and the reference's derivatives (fjmanip.controllers.differences; the file name
keeps clear of tests/observers/test_differences.py)."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip.controllers.differences import (
    CommandRate,
    central_difference,
    command_derivatives,
    reference_derivatives,
)


@pytest.mark.parametrize("with_acceleration", [False, True])
def test_reference_derivatives_are_the_powers_of_the_augmented_flow(with_acceleration):
    """With the command's jerk zero, w = [x_m; u_m; ẍ_rd] obeys ẇ = F w exactly: w⁽ᵏ⁾ = Fᵏ w."""
    rng = np.random.default_rng(3)
    n = 3
    # the ideal model's form (7): the position's rate is the rate state
    A, B = np.zeros((2 * n, 2 * n)), np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:], B[n:] = rng.normal(size=(n, 2 * n)), rng.normal(size=(n, 2 * n))
    x_m, u_m = rng.normal(size=2 * n), rng.normal(size=2 * n)
    acc = rng.normal(size=n) if with_acceleration else np.zeros(n)
    F = np.zeros((5 * n, 5 * n))
    F[: 2 * n, : 2 * n], F[: 2 * n, 2 * n : 4 * n] = A, B
    F[2 * n : 3 * n, 3 * n : 4 * n] = np.eye(n)  # d/dt x_rd = ẋ_rd
    F[3 * n : 4 * n, 4 * n :] = np.eye(n)  # d/dt ẋ_rd = ẍ_rd (constant)
    w = np.concatenate([x_m, u_m, acc])
    order = 7
    rows = reference_derivatives(A, B, x_m, u_m, order, acc if with_acceleration else None)
    assert rows.shape == (order + 1, n)
    np.testing.assert_allclose(rows[0], x_m[:n])
    power = np.eye(5 * n)
    for k in range(1, order + 1):
        power = F @ power
        expected = (power @ w)[:n]  # the k-th derivative of x_rm
        np.testing.assert_allclose(rows[k], expected, rtol=1e-10, atol=1e-9 * abs(expected).max())


def test_command_derivatives_and_rate():
    u_m = np.array([1.0, 2.0, 3.0, 4.0])
    du, ddu = command_derivatives(u_m, np.array([5.0, 6.0]))
    np.testing.assert_array_equal(du, [3.0, 4.0, 5.0, 6.0])
    np.testing.assert_array_equal(ddu, [5.0, 6.0, 0.0, 0.0])
    rate = CommandRate()
    rate.reset(0.01)
    assert rate.acceleration(u_m) is None  # the first call has no rate before it
    np.testing.assert_allclose(rate.acceleration(np.array([1.0, 2.0, 3.5, 3.0])), [50.0, -100.0])


@pytest.mark.parametrize("order", [1, 2, 3])
def test_central_difference_of_a_polynomial(order):
    """Exact on cubics for the first two derivatives; on a quadratic-free cubic for the third."""
    h = 0.1
    s = np.arange(-2, 3) * h
    samples = 1.0 + 2.0 * s - 3.0 * s**2 + 0.5 * s**3
    expected = {1: 2.0, 2: -6.0, 3: 3.0}[order]
    assert central_difference(list(samples), h, order) == pytest.approx(expected, rel=1e-9)
