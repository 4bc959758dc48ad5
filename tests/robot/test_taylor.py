"""Taylor series arithmetic and the inverse dynamics along a jet, against Pinocchio."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from fjmanip.errors import ParameterError
from fjmanip.motor.coupling import rotor_body_model
from fjmanip.plant import flexible_arm
from fjmanip.robot.taylor import TaylorModel, derivative, series_product, sin_cos

FACT = np.array([math.factorial(k) for k in range(12)], dtype=float)


def _jet(rng, order, nv):
    """A random jet: q⁽ᵏ⁾ ~ N(0, 1), as Taylor coefficients q⁽ᵏ⁾/k!."""
    return rng.normal(size=(order + 1, nv)) / FACT[: order + 1, None]


def test_products_sines_and_derivatives_are_the_series_of_the_functions():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(7, 3)), rng.normal(size=(7, 3))
    # against numpy's polynomial product, truncated
    for j in range(3):
        exact = np.polynomial.polynomial.polymul(a[:, j], b[:, j])[:7]
        np.testing.assert_allclose(series_product(a, b)[:, j], exact)
    u = rng.normal(size=7) / FACT[:7]
    s, c = sin_cos(u)
    for t in (0.05, 0.025):  # the truncation is O(t⁷): the residual falls by 2⁷
        pw = t ** np.arange(7)
        err = [abs(np.sin(u @ pw) - s @ pw), abs(np.cos(u @ pw) - c @ pw)]
        assert max(err) < 5 * t**7, (t, err)
    np.testing.assert_allclose(derivative(u), np.polynomial.polynomial.polyder(u))


@pytest.mark.parametrize("tree", ["links", "rotor bodies"])
def test_the_jet_of_the_inverse_dynamics_is_pinocchios_rnea_along_the_path(tree):
    """Coefficient 0 is ``pin.rnea``; the series sums to RNEA(q(t), q̇(t), q̈(t)) to O(t^L)."""
    arm = flexible_arm("ur5", gravity=True)
    model = arm.link.model
    if tree == "rotor bodies":
        model = rotor_body_model(arm.link, np.asarray(arm.motor.rotor_inertia))[0]
    rnea, data = TaylorModel(model).rnea, model.createData()
    rng = np.random.default_rng(1)
    c = _jet(rng, 10, model.nv)
    dc = derivative(c)
    ddc = derivative(dc)
    L = ddc.shape[0]
    tau = rnea(c[:L], dc[:L], ddc)
    np.testing.assert_allclose(tau[0], pin.rnea(model, data, c[0], dc[0], ddc[0]),
                               rtol=1e-12, atol=1e-12)  # fmt: skip
    residuals = []
    for t in (0.1, 0.05):
        pw = t ** np.arange(c.shape[0])
        exact = pin.rnea(model, data, pw @ c, pw[:-1] @ dc, pw[:-2] @ ddc)
        residuals.append(np.abs(exact - pw[:L] @ tau).max())
    ratio = residuals[0] / residuals[1]
    assert 0.5 * 2**L < ratio < 2 * 2**L, (residuals, ratio)  # the first term left out, t^L


def test_a_batch_is_evaluated_member_by_member_and_the_model_is_left_alone():
    arm = flexible_arm("ur5")
    model = arm.link.model
    before = (model.nv, [np.array(y.inertia) for y in model.inertias])
    rnea = TaylorModel(model).rnea
    rng = np.random.default_rng(2)
    jets = np.stack([_jet(rng, 6, 6) for _ in range(3)], axis=1)  # (7, 3, 6)
    d = derivative(jets)
    dd = derivative(d)
    L = dd.shape[0]
    whole = rnea(jets[:L], d[:L], dd)
    for b in range(3):
        np.testing.assert_allclose(whole[:, b], rnea(jets[:L, b], d[:L, b], dd[:, b]), atol=1e-13)
    assert model.nv == before[0]
    after = [np.array(y.inertia) for y in model.inertias]
    assert all(np.array_equal(a, b) for a, b in zip(after, before[1], strict=True))


def test_a_model_with_a_free_joint_is_refused():
    model = pin.Model()
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    with pytest.raises(ParameterError, match="nq = 7"):
        TaylorModel(model)
    model = pin.Model()
    model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "slide3")
    with pytest.raises(ParameterError, match="revolute or prismatic"):
        TaylorModel(model)


def test_unaligned_and_prismatic_joints_and_the_placement_are_pinocchios():
    """A tree of a tilted revolute, a tilted slider and a y slider, and a frame on it."""
    model = pin.Model()
    rng = np.random.default_rng(5)
    parent = 0
    tilt = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    for name, joint in (("tilted", pin.JointModelRevoluteUnaligned(tilt)),
                        ("slider", pin.JointModelPrismaticUnaligned(np.array([0.8, 0.6, 0.0]))),
                        ("py", pin.JointModelPY())):  # fmt: skip
        pl = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))
        parent = model.addJoint(parent, joint, pl, name)
        model.appendBodyToJoint(parent, pin.Inertia.Random(), pin.SE3.Identity())
    data, taylor = model.createData(), TaylorModel(model)
    c = _jet(rng, 7, 3)
    dc = derivative(c)
    ddc = derivative(dc)
    tau = taylor.rnea(c[:6], dc[:6], ddc)
    np.testing.assert_allclose(tau[0], pin.rnea(model, data, c[0], dc[0], ddc[0]), atol=1e-12)
    offset = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))
    R, p = taylor.placement(c, 3, offset)
    residuals = []
    for t in (0.1, 0.05):
        pw = t ** np.arange(8)
        pin.forwardKinematics(model, data, pw @ c)
        exact = data.oMi[3] * offset
        rot = np.tensordot(pw, R, axes=1)
        residuals.append(max(np.abs(exact.translation - pw @ p).max(),
                             np.abs(exact.rotation - rot).max()))  # fmt: skip
    assert 0.5 * 2**8 < residuals[0] / residuals[1] < 2 * 2**8, residuals
