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


def test_coulomb_viscous_steady_curve_has_each_directions_levels():
    """Far from zero (|v| >> v_eps, where tanh is exactly 1) f = ±F_c± + b± v."""
    from fjmanip.motor import CoulombViscousFriction

    f = CoulombViscousFriction([1.86, 0.5], [2.42, 0.7], [14.8, 1.0], [16.2, 2.0], 1e-4)
    for v in (0.05, 0.3, 2.0):
        np.testing.assert_allclose(f.torque(np.array([v, v])), [1.86 + 14.8 * v, 0.5 + v])
        np.testing.assert_allclose(f.torque(np.array([-v, -v])), [-2.42 - 16.2 * v, -0.7 - 2.0 * v])
    v = np.linspace(-1, 1, 2001)
    both = np.column_stack([v, v])
    assert np.all(np.array([f.torque(r) for r in both]) * both >= 0)  # dissipative
    assert f.torque(np.zeros(2)).tolist() == [0.0, 0.0] and f.n == 2


def test_stribeck_steady_curve_equals_its_formula():
    """Break-away F_s near rest, F_c + (F_s - F_c)/e at v_s, slope F_v far out."""
    from fjmanip.motor import StribeckFriction

    fc, fs, vs, fv = 1.0, 1.6, 0.05, 0.3
    f = StribeckFriction(fc, fs, vs, fv, delta=2.0, v_eps=1e-6)
    assert f.n is None  # shared by every joint
    at = lambda v: float(f.torque(np.array([v]))[0])  # noqa: E731
    assert at(1e-3) == pytest.approx(fs + fv * 1e-3, rel=1e-3)  # exp(-(0.02)^2) ≈ 1
    assert at(vs) == pytest.approx(fc + (fs - fc) / np.e + fv * vs, rel=1e-12)
    assert at(-vs) == pytest.approx(-at(vs), rel=1e-15)
    assert at(2.0) - at(1.0) == pytest.approx(fv, rel=1e-9)  # the Stribeck term is gone
    v = np.linspace(1e-4, 0.5, 500)
    curve = f.torque(v) - fv * v  # the dip: from F_s down to F_c, monotonically
    assert np.all(np.diff(curve) <= 1e-12) and curve[0] > fc + 0.99 * (fs - fc) > curve[-1]


def test_new_friction_models_read_their_toml_tables_and_refuse_bad_values():
    from fjmanip.motor import FRICTION_MODELS, CoulombViscousFriction, StribeckFriction

    cv = FRICTION_MODELS["coulomb_viscous"].from_table(
        {"coulomb_pos": 1.0, "coulomb_neg": [1.0, 2.0], "viscous_pos": 0.1, "viscous_neg": 0.2},
        2,
    )
    assert isinstance(cv, CoulombViscousFriction) and cv.coulomb_neg.tolist() == [1.0, 2.0]
    assert cv.v_eps.tolist() == [1e-3, 1e-3]
    st = FRICTION_MODELS["stribeck"].from_table(
        {"coulomb": 1.0, "static": 1.5, "v_stribeck": 0.1, "viscous": 0.2, "delta": 1.0}, 3
    )
    assert isinstance(st, StribeckFriction) and st.n == 3 and st.delta.tolist() == [1.0] * 3
    with pytest.raises(ParameterError, match="v_stribeck"):
        StribeckFriction(1.0, 1.5, 0.0, 0.2)
    with pytest.raises(ParameterError, match="coulomb_neg"):
        CoulombViscousFriction(1.0, -1.0, 0.1, 0.1)
    with pytest.raises(DimensionError, match="the same number of joints"):
        CoulombViscousFriction([1.0, 1.0], [1.0, 1.0, 1.0], 0.1, 0.1)
    with pytest.raises(ParameterError, match="table"):
        FRICTION_MODELS["stribeck"].from_table({"coulomb": 1.0}, 2)


def test_every_model_scaled_scales_its_torque_by_the_factor_per_joint():
    """Each model's torque is linear in its levels: scaled by s, f(v) is s f(v), per joint."""
    from fjmanip.motor.friction import (
        CoulombViscousFriction,
        LuGreFriction,
        NoFriction,
        StribeckFriction,
        TanhFriction,
        ViscousFriction,
    )

    models = [
        ViscousFriction([0.2, 0.3]),
        TanhFriction([3.0, 40.0, 1.0, 2.0, 30.0, 0.5]),
        CoulombViscousFriction(0.4, 0.3, 0.1, 0.2, 1e-3),
        StribeckFriction(0.5, 0.8, 0.1, 0.05),
        LuGreFriction(1e4, 50.0, 0.1, 0.5, 0.8, 0.1, 2.0),
    ]
    v = np.array([0.7, -0.4])
    s = np.array([0.5, 3.0])
    for model in models:
        before = model.torque(v)
        scaled = model.scaled(s)
        assert type(scaled) is type(model)
        np.testing.assert_allclose(scaled.torque(v), s * before, rtol=1e-12)
        np.testing.assert_array_equal(model.torque(v), before)  # the original is untouched
    assert isinstance(NoFriction().scaled(s), NoFriction)
    with pytest.raises(ParameterError, match="friction_scale"):
        ViscousFriction([0.2, 0.3]).scaled([1.0, -1.0])
