"""The composite controllers: the first step by hand from eqs. (19)–(24), logs, validation."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip import DMSAC, DSAC, DMSACGains, DSACGains, LoopDimensions, Measurement
from fjmanip.errors import DimensionError, ParameterError
from fjmanip.paper import (
    PAPER,
    paper_controller,
    paper_initial_configuration,
)


def _paper_t0_measurement(closed_form):
    q = paper_initial_configuration()
    J = closed_form.J(q)
    x = closed_form.fk(q)
    a = PAPER.alpha
    x_m = np.array([6.3, -6.3, 0.0, 0.84])
    y = a * x
    y_m = a * x_m[:2] + x_m[2:]
    z = np.zeros(2)
    return Measurement(0.0, q, z, q.copy(), z, x, z, J, y, x_m, x_m.copy(), y_m, y_m - y), J


def _dims():
    return LoopDimensions(n=2, m=2, n_m=4, p_m=4, dt=1e-3, samples=10)


def test_initial_configuration_is_the_first_corner(closed_form):
    q = paper_initial_configuration()
    np.testing.assert_allclose(closed_form.fk(q), [6.3, -6.3], atol=1e-12)
    assert q[1] > 0


def test_dmsac_first_step_by_hand(closed_form):
    meas, J = _paper_t0_measurement(closed_form)
    np.testing.assert_allclose(meas.e_y, [0.0, 0.84], atol=1e-12)
    c = paper_controller("dmsac")
    c.reset(_dims())
    tau = c(0.0, meas)
    # eq. (39a): K_Pe = diag(e^2) * 15, K_Ie(0) = 0; eq. (24) with q̇ = q̇_m = 0
    u = np.array([0.0, 0.84**2 * 15 * 0.84])
    np.testing.assert_allclose(tau, J.T @ u, rtol=1e-12)
    print("DMSAC first-step torque (N·m):", tau)


def test_dsac_first_step_by_hand(closed_form):
    meas, J = _paper_t0_measurement(closed_form)
    c = paper_controller("dsac")
    c.reset(_dims())
    tau = c(0.0, meas)
    e = 0.84
    ke = e * e * 15 * e
    # eq. (40a)/(40c): axis y owns entries 2 and 4 of x_m and u_m: Γ_P = 0.1
    kx = 0.1 * e * (6.3 * 6.3 + 0.84 * 0.84)
    ku = kx  # u_m = x_m at t = 0
    np.testing.assert_allclose(tau, J.T @ np.array([0.0, ke + kx + ku]), rtol=1e-12)
    print("DSAC first-step torque (N·m):", tau)


def test_fast_term_sign_and_value(closed_form):
    meas, _ = _paper_t0_measurement(closed_form)
    zero_e = meas._replace(e_y=np.zeros(2), dq=np.array([1.0, 0.0]), dqm=np.array([0.0, 0.5]))
    c = paper_controller("dmsac")
    c.reset(_dims())
    np.testing.assert_allclose(c(0.0, zero_e), 35.0 * np.array([1.0, -0.5]))  # K_v(q̇ − q̇_m)


def test_logs_hold_gain_histories(closed_form):
    meas, _ = _paper_t0_measurement(closed_form)
    c = DSAC(DSACGains(1, 1, 1, 1, 1, 1, 0, 0, 0, 1), log_every=2)
    c.reset(_dims())
    for k in range(5):
        c(k * 1e-3, meas)
    log = c.log()
    assert log["K_e"].shape == (3, 2)
    assert log["K_x"].shape == (3, 2, 4) and log["K_u"].shape == (3, 2, 4)
    assert log["K_e"][2, 1] > log["K_e"][0, 1]  # the integral part grew
    assert set(c.integral_state()) == {"K_Ie", "K_Ix", "K_Iu"}


def test_gain_validation():
    with pytest.raises(ParameterError):
        DMSACGains(-1.0, 1.0, 0.0, 1.0)
    with pytest.raises(ParameterError):
        DSAC(DMSACGains(1, 1, 0, 1))  # type: ignore[arg-type]
    c = DMSAC(DMSACGains([1, 2, 3], 1, 0, 1))
    with pytest.raises(DimensionError):
        c.reset(_dims())
    with pytest.raises(DimensionError, match="square"):
        DMSAC(DMSACGains(1, 1, 0, 1)).reset(LoopDimensions(3, 2, 4, 4, 1e-3, 1))
