"""Decentralised adaptation laws (39), (40), (52) and Tustin integration, by hand."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip.controllers import DecentralisedGain, axis_mask, proportional_gain
from fjmanip.controllers.adaptation import expand_compact


def test_axis_mask_assigns_each_entry_to_one_axis():
    np.testing.assert_array_equal(axis_mask(2, 4), [[1, 0, 1, 0], [0, 1, 0, 1]])
    np.testing.assert_array_equal(axis_mask(3, 3), np.eye(3))
    np.testing.assert_array_equal(axis_mask(3, 6).sum(axis=0), np.ones(6))


@pytest.mark.parametrize("m, b", [(1, 1), (2, 2), (3, 4)])
def test_expand_compact_puts_entry_a_j_at_column_a_plus_j_m(m, b):
    """The full gain of eq. (40) from its compact form, entry by entry, with leading axes."""
    K_c = np.random.default_rng(m + b).normal(size=(5, 3, m, b))
    full = expand_compact(K_c)
    assert full.shape == (5, 3, m, m * b)
    want = np.zeros_like(full)
    for a in range(m):
        for j in range(b):
            want[..., a, a + j * m] = K_c[..., a, j]
    np.testing.assert_array_equal(full, want)
    np.testing.assert_array_equal(full * (1 - axis_mask(m, m * b)), 0.0)


def test_proportional_law_matches_R_transpose_diag_formula():
    """R^T diag{R e rᵀ} Γ computed literally with R = [I; I]."""
    e = np.array([0.3, -0.7])
    r = np.array([6.3, -6.3, 0.1, 0.84])
    gamma = np.array([0.1, 0.2, 0.3, 0.4])
    R = np.vstack([np.eye(2), np.eye(2)])
    literal = R.T @ np.diag(np.diag(R @ np.outer(e, r))) @ np.diag(gamma)
    np.testing.assert_allclose(proportional_gain(axis_mask(2, 4), e, r, gamma), literal)
    # by hand: axis 1 (x) gets entries 1 and 3 (x_m, xdot_m); axis 2 gets 2 and 4
    K = proportional_gain(axis_mask(2, 4), e, r, gamma)
    assert K[0, 0] == pytest.approx(0.3 * 6.3 * 0.1)
    assert K[0, 2] == pytest.approx(0.3 * 0.1 * 0.3)
    assert K[1, 1] == pytest.approx(-0.7 * -6.3 * 0.2)
    assert K[1, 3] == pytest.approx(-0.7 * 0.84 * 0.4)
    assert K[0, 1] == K[0, 3] == K[1, 0] == K[1, 2] == 0.0


def test_ke_is_diag_of_e_squared_times_gamma():
    """Eq. (39a): K_Pe = diag{e eᵀ} Γ_Pe."""
    e = np.array([0.5, -2.0])
    K = proportional_gain(axis_mask(2, 2), e, e, np.array([15.0, 15.0]))
    np.testing.assert_allclose(K, np.diag([0.25 * 15, 4.0 * 15]))


def test_first_update_keeps_integral_zero_then_tustin():
    g = DecentralisedGain(1, 1, np.array([2.0]), np.array([10.0]), np.array([0.0]), dt=0.1)
    K0 = g.update(np.array([1.0]), np.array([1.0]))
    assert K0[0, 0] == pytest.approx(2.0)  # K_P only, K_I(0) = 0
    K1 = g.update(np.array([2.0]), np.array([2.0]))
    # Tustin: K_I[1] = 0 + dt/2 (G[1] + G[0]) = 0.05 * (40 + 10) = 2.5 ; K_P = 2 * 4 = 8
    assert g.K_I[0, 0] == pytest.approx(2.5)
    assert K1[0, 0] == pytest.approx(10.5)


def test_sigma_leakage_is_the_bilinear_solution():
    """K̇ = G − σK with G constant: Tustin gives K[k] = ((1 − a)K + T G) / (1 + a), a = σT/2."""
    dt, sigma, G = 0.01, 0.9, 3.0
    g = DecentralisedGain(1, 1, np.array([0.0]), np.array([G]), np.array([sigma]), dt)
    g.update(np.array([1.0]), np.array([1.0]))
    a = 0.5 * sigma * dt
    k = 0.0
    for _ in range(500):
        g.update(np.array([1.0]), np.array([1.0]))
        k = ((1 - a) * k + dt * G) / (1 + a)
        assert g.K_I[0, 0] == pytest.approx(k, rel=1e-13)
    # and it tends to the exact equilibrium G / σ of the continuous law
    for _ in range(5000):
        g.update(np.array([1.0]), np.array([1.0]))
    assert g.K_I[0, 0] == pytest.approx(G / sigma, rel=1e-6)


def test_leakage_only_touches_each_axis_own_entries():
    g = DecentralisedGain(2, 4, np.zeros(4), np.ones(4), np.array([0.9, 0.9, 0.4, 0.4]), dt=1e-3)
    g.update(np.array([1.0, 0.0]), np.ones(4))
    for _ in range(100):
        g.update(np.array([1.0, 0.0]), np.ones(4))
    K = g.K_I
    assert K[0, 0] > 0 and K[0, 2] > 0 and K[0, 0] < K[0, 2]  # σ = 0.9 leaks faster than 0.4
    np.testing.assert_array_equal(K[1], 0.0)
    np.testing.assert_array_equal(K[0, [1, 3]], 0.0)
