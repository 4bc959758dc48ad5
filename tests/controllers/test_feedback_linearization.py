"""Exact feedback linearisation: its jerk-level terms, its designed error dynamics, tracking."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

import fjmanip
from fjmanip.controllers.feedback_linearization import (
    FeedbackLinearization,
    chain_gains,
    coupling_depth,
    jerk_level_terms,
    output_jet,
    pole_gains,
)
from fjmanip.errors import DimensionError, ModelCouplingWarning, ParameterError
from fjmanip.loop import build_loop, run_loop
from fjmanip.loop.trajectories import CallableTrajectory
from fjmanip.outputs import JointSpaceOutput, TaskSpaceOutput
from fjmanip.plant import flexible_arm
from fjmanip.steppers import native_available

Q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
ENGINE = "compiled" if native_available() else "python"


def _reduced_ur5(gravity=False):
    """The UR5 with the reduced model's drive: linear springs, no friction, coupling none."""
    arm = flexible_arm("ur5", gravity=gravity)
    return fjmanip.FlexibleJointPlant(arm.link, arm.motor.replace(coupling="none"))


def test_pole_gains_are_the_characteristic_polynomial():
    w = 7.0
    np.testing.assert_allclose(pole_gains([-w] * 4), [w**4, 4 * w**3, 6 * w**2, 4 * w])
    k = pole_gains([-1 + 2j, -1 - 2j, -3, -4])  # (s² + 2s + 5)(s² + 7s + 12)
    np.testing.assert_allclose(k, [60.0, 59.0, 31.0, 9.0])
    for bad in ([-1, -2, -3], [-1, -2, -3, 0.5], [-1 + 1j, -1 + 2j, -2, -3]):
        with pytest.raises(ParameterError, match="poles"):
            pole_gains(bad)


def test_chain_gains_are_the_characteristic_polynomial():
    np.testing.assert_allclose(chain_gains([-2.0] * 6), [64, 192, 240, 160, 60, 12])
    np.testing.assert_allclose(chain_gains([-1 + 2j, -1 - 2j]), [5.0, 2.0])
    for bad in ([], [-1, 0.5], [-1 + 1j, -2 + 1j]):
        with pytest.raises(ParameterError, match="poles"):
            chain_gains(bad)


def test_jerk_level_terms_are_the_plants_own_derivatives():
    """q⃛ and h₂ from the model against the plant's flow: M q⁽⁴⁾ + h₂ = K(q̈_m − q̈)."""
    plant = _reduced_ur5(gravity=True)
    n, rng = plant.n, np.random.default_rng(3)
    q, dq = Q0 + 0.1 * rng.normal(size=n), 0.5 * rng.normal(size=n)
    qm, dqm = q + 0.01 * rng.normal(size=n), dq + 0.3 * rng.normal(size=n)
    tau = rng.normal(size=n)
    z0 = np.concatenate((q, qm, dq, dqm))
    K = plant.motor.stiffness.tangent_stiffness(np.zeros(n))
    ddq, dddq, M, h2 = jerk_level_terms(plant.link, K, q, dq, qm, dqm)

    def flow(t, z):
        return plant.rhs(z, tau)

    h = 1e-4  # the joints ring at ~200 rad/s: the differences' error is ~(200 h)²/6
    ends = [solve_ivp(flow, (0.0, s), z0, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
            for s in (-h, h)]  # fmt: skip
    acc = [plant.rhs(z, tau)[2 * n : 3 * n] for z in (ends[0], z0, ends[1])]
    z_dot = plant.rhs(z0, tau)
    np.testing.assert_allclose(ddq, z_dot[2 * n : 3 * n], rtol=1e-10, atol=1e-10)
    jerk = (acc[2] - acc[0]) / (2 * h)
    snap = (acc[2] - 2 * acc[1] + acc[0]) / h**2
    np.testing.assert_allclose(dddq, jerk, rtol=1e-3, atol=1e-4 * np.abs(jerk).max())
    lhs, rhs = M @ snap + h2, K * (z_dot[3 * n :] - z_dot[2 * n : 3 * n])
    assert np.abs(lhs - rhs).max() < 1e-3 * np.abs(rhs).max(), (lhs, rhs)


def _pose(link, q):
    """The 6-D pose output of the UR5's tool, its rotation relative to that at q."""
    rot = link.frame_kinematics(q, np.zeros(link.n)).rotation
    return TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"), reference_rotation=rot)


def test_the_output_jet_is_the_outputs_own_derivatives_along_the_path():
    """ẋ … x⁽⁴⁾ of x(q(s)) against a polynomial fitted to x over a wider stencil."""
    plant = _reduced_ur5()
    link, rng = plant.link, np.random.default_rng(5)
    q = Q0 + 0.1 * rng.normal(size=6)
    dq, ddq, dddq = rng.normal(size=6), 3 * rng.normal(size=6), 10 * rng.normal(size=6)
    out = _pose(link, Q0)
    jet, J = output_jet(link, out, q, dq, ddq, dddq)
    s = np.linspace(-0.04, 0.04, 41)
    xs = np.array([out.position(link, link.integrate(q, t * (dq + t * (ddq / 2 + t * dddq / 6))))
                   for t in s])  # fmt: skip
    coef = np.polynomial.polynomial.polyfit(s, xs, 10)  # x(s) = Σ c_k s^k
    for k in range(5):
        exact = coef[k] * float(np.prod(np.arange(1, k + 1)))
        scale = np.abs(exact).max()
        assert np.abs(jet[k] - exact).max() < 1e-4 * scale, (k, jet[k], exact)
    np.testing.assert_allclose(jet[1], J @ dq, rtol=1e-12, atol=1e-14)
    joint = JointSpaceOutput(alpha=1.0).bind(link)  # the identity output: q's own, drift 0
    jq, Jq = output_jet(link, joint, q, dq, ddq, dddq)
    np.testing.assert_allclose(jq[:4], [q, dq, ddq, dddq], rtol=1e-6, atol=1e-6)
    assert np.abs(jq[4]).max() < 1e-3 and np.array_equal(Jq, np.eye(6))


def _task_regulation(dt, engine=ENGINE, duration=0.4):
    """From an initial pose error, the task-space law's error against the designed decay."""
    plant = _reduced_ur5()
    out = _pose(plant.link, Q0)
    im = fjmanip.IdealModel.second_order(6, 10.0, 0.9, 1.0)
    ctrl = FeedbackLinearization.design(plant, out, im, omega_c=20.0)
    off = 1e-3 * np.array([1.0, -1.0, 0.5, 0.5, -1.0, 1.0])
    x_d = out.position(plant.link, Q0)
    hold = CallableTrajectory(lambda t: (x_d, np.zeros(6)), 6)
    loop = build_loop(plant, ctrl, output=out, trajectory=hold, ideal_model=im,
                      duration=duration, dt=dt, q0=Q0 + off, qm0=Q0 + off)  # fmt: skip
    r = run_loop(loop, engine)
    e0 = np.zeros((4, 6))
    e0[0] = x_d - out.position(plant.link, Q0 + off)
    return np.abs((x_d - r.x) - _predicted(ctrl.gains, e0, r.t)).max(), r


def test_in_task_space_the_pose_error_decays_as_designed():
    """The 6-D pose's error follows the placed poles (to the hold's O(dt)), both engines."""
    (coarse, _), (fine, _) = _task_regulation(2e-5), _task_regulation(1e-5)
    print(f"deviation from the designed decay: {coarse:.3g} (dt 2e-5), {fine:.3g} (dt 1e-5)")
    assert fine < 1e-6
    assert 1.6 < coarse / fine < 2.4  # first order in dt: the zero-order hold, not the law
    if ENGINE == "compiled":  # the engines agree (on the first 2000 steps)
        (_, py), (_, cc) = (_task_regulation(1e-5, e, duration=0.02) for e in ("python", ENGINE))
        assert cc.metadata["engine"] == "compiled" and py.metadata["engine"] == "python"
        assert np.abs(py.q - cc.q).max() < 1e-12 and np.abs(py.x - cc.x).max() < 1e-12


def _predicted(gains, e0, t):
    """The designed error e(t) of e⁽⁴⁾ + k₃e⃛ + k₂ë + k₁ė + k₀e = 0, per joint; e0 (4, n)."""
    k0, k1, k2, k3 = gains
    A = np.array([[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [-k0, -k1, -k2, -k3]])
    return np.array([(expm(A * s) @ e0)[0] for s in t])


def _regulation(dt):
    plant = _reduced_ur5()
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    im = fjmanip.IdealModel.second_order(6, 10.0, 0.9, 1.0)
    ctrl = FeedbackLinearization.design(plant, out, im, omega_c=20.0)
    off = 1e-3 * np.array([1.0, -1.0, 0.5, 0.5, -1.0, 1.0])
    hold = CallableTrajectory(lambda t: (Q0, np.zeros(6)), 6)
    loop = build_loop(plant, ctrl, output=out, trajectory=hold, ideal_model=im, duration=0.4,
                      dt=dt, q0=Q0 + off, qm0=Q0 + off)  # fmt: skip
    r = run_loop(loop, ENGINE)
    e0 = np.zeros((4, 6))
    e0[0] = -off
    return np.abs((Q0 - r.q) - _predicted(ctrl.gains, e0, r.t)).max()


def test_the_error_decays_as_designed_on_the_exact_reduced_model():
    """From an initial error, each joint's error follows the placed poles (to the hold's O(dt))."""
    coarse, fine = _regulation(2e-5), _regulation(1e-5)
    print(f"deviation from the designed decay: {coarse:.3g} (dt 2e-5), {fine:.3g} (dt 1e-5)")
    assert fine < 1e-6
    assert 1.6 < coarse / fine < 2.4  # first order in dt: the zero-order hold, not the law


def _step_response(dt):
    """A step command through the ideal model: e starts at ë(0), e⃛(0) and decays as designed."""
    plant = _reduced_ur5(gravity=True)
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    im = fjmanip.IdealModel.second_order(6, 5.0, 0.9, 1.0)
    ctrl = FeedbackLinearization.design(plant, out, im, omega_c=25.0)
    target = Q0 + np.array([0.05, -0.04, 0.03, 0.05, -0.05, 0.04])
    step = CallableTrajectory(lambda t: (target, np.zeros(6)), 6)
    qm0 = plant.holding_motor_positions(Q0)
    x_m0 = np.concatenate((Q0, np.zeros(6)))  # the ideal model starts at rest at q0
    loop = build_loop(plant, ctrl, output=out, trajectory=step, ideal_model=im, duration=0.3,
                      dt=dt, q0=Q0, qm0=qm0, x_m0=x_m0)  # fmt: skip
    r = run_loop(loop, ENGINE)
    ref0 = ctrl.reference(x_m0, np.concatenate((target, np.zeros(6))))
    e0 = ref0[:4] - np.array([Q0, np.zeros(6), np.zeros(6), np.zeros(6)])  # at rest: q̈ = q⃛ = 0
    e = r.x_m[:, :6] - r.q
    return np.abs(e - _predicted(ctrl.gains, e0, r.t)).max(), np.abs(e).max()


def test_a_smooth_reference_under_gravity_is_tracked_with_the_designed_dynamics():
    (coarse, _), (fine, peak) = _step_response(8e-6), _step_response(4e-6)
    print(f"deviation {coarse:.3g} (dt 8e-6), {fine:.3g} rad (dt 4e-6); error up to {peak:.3g}")
    assert fine < 1e-6 and peak > 1e-3  # the error is there, and as designed
    assert 1.6 < coarse / fine < 2.4


def test_a_square_output_and_positive_gains():
    plant = _reduced_ur5()
    im = fjmanip.IdealModel.second_order(6, 10.0, 0.9, 1.0)
    task = TaskSpaceOutput(["x", "y", "z"], "tool0")
    with pytest.raises(DimensionError, match="square"):
        FeedbackLinearization(plant, task, im, [1.0, 1.0, 1.0, 1.0])
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    for unstable in ([1.0, -1.0, 1.0, 1.0], [1.0, 1.0, 1.0, 1.0]):  # the second: Routh fails
        assert np.roots([1.0, *unstable[::-1]]).real.max() > 0
        with pytest.raises(ParameterError, match="Hurwitz"):
            FeedbackLinearization(plant, out, im, unstable)
    with pytest.raises(ParameterError, match="omega_c"):
        FeedbackLinearization.design(plant, out, im, omega_c=0.0)
    ctrl = FeedbackLinearization.design(plant, out, im)
    with pytest.raises(DimensionError, match="second-order ideal model"):
        ctrl.reset(fjmanip.LoopDimensions(n=6, m=6, n_m=6, p_m=6, dt=1e-3, samples=1))
    assert ctrl.describe()["gains"] == pole_gains([-10.0] * 4).tolist()


def _axis_depth(link, q):
    """d from the joint axes (coupling.py's rule, S_jk = J_mk a_j · a_k for each ancestor j
    of the link carrying rotor k), independent of the plant's inertia matrix."""
    from fjmanip.motor.coupling import ancestors

    axes, n = link.joint_axes_world(q), link.n
    coupled = np.zeros((n, n), dtype=bool)
    for k, above in enumerate(ancestors(link)):
        for j in above:
            coupled[j, k] = abs(float(axes[j] @ axes[k])) > 1e-9
    depth = [0] * n
    for j in reversed(range(n)):
        depth[j] = max((1 + depth[k] for k in range(n) if coupled[j, k]), default=0)
    return max(depth)


@pytest.mark.parametrize(
    ("arm", "lock", "expected"),
    # 2 → 3 → 4 → 6 (UR5), 1 → 3 → 5 → 7 (Panda), 1 → 3 → 5 (Panda, joint 7 locked)
    [("ur5", (), 3), ("panda", (), 3), ("panda", ("panda_joint7",), 2)],
)
def test_coupling_depth_follows_the_joint_axes_of_a_rotor_body_arm(arm, lock, expected):
    plant = flexible_arm(arm, lock=list(lock)) if lock else flexible_arm(arm)
    assert plant.motor.coupling == "rotor_bodies"
    q = np.sin(1.0 + 0.7 * np.arange(plant.n))
    assert coupling_depth(plant) == _axis_depth(plant.link, q) == expected
    reduced = fjmanip.FlexibleJointPlant(plant.link, plant.motor.replace(coupling="none"))
    assert coupling_depth(reduced) == 0


def test_coupling_depth_of_the_appendix_constant_coupling_is_one_less_than_the_joints():
    """Planar arm, S = J_mk for every j < k (all axes parallel): the chain 1 → 2 → … → n."""
    from fjmanip.paper.preset import paper_plant

    assert coupling_depth(paper_plant("nonlinear")) == 1  # S = [[0, J_m2], [0, 0]]
    assert coupling_depth(paper_plant("nominal")) == 0


def test_designed_on_a_coupled_plant_the_law_warns_and_records_what_it_leaves_out():
    plant, out = flexible_arm("ur5"), JointSpaceOutput()
    ideal = fjmanip.IdealModel.second_order(plant.n, 5.0, 1.0, 1.0)
    with pytest.warns(ModelCouplingWarning, match=r"rotor_bodies.*d = 3.*2d \+ 4 = 10") as w:
        law = FeedbackLinearization.design(plant, out, ideal)
    assert w[0].message.coupling == "rotor_bodies"
    assert law.describe()["coupling_ignored"] == "rotor_bodies"
    reduced = fjmanip.FlexibleJointPlant(plant.link, plant.motor.replace(coupling="none"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModelCouplingWarning)
        assert (
            FeedbackLinearization.design(reduced, out, ideal).describe()["coupling_ignored"] is None
        )
