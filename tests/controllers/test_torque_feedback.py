"""Joint-torque feedback with passivity-based control: storage, inertia shaping, tracking."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip.controllers.base import LoopDimensions, Measurement
from fjmanip.controllers.torque_feedback import (
    TorqueFeedbackImpedance,
    TorqueFeedbackPBC,
    static_link_angles,
    storage_function,
)
from fjmanip.errors import ParameterError
from fjmanip.loop import build_loop, run_loop
from fjmanip.loop.trajectories import CallableTrajectory
from fjmanip.outputs import JointSpaceOutput, TaskSpaceOutput
from fjmanip.plant import flexible_arm

Q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])


def _reduced_ur5(gravity=True):
    arm = flexible_arm("ur5", gravity=gravity)
    return fjmanip.FlexibleJointPlant(arm.link, arm.motor.replace(coupling="none"))


def _regulation(beta=0.5, dt=1e-4, duration=3.0, engine="python"):
    plant = _reduced_ur5()
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    im = fjmanip.IdealModel.second_order(6, 5.0, 0.9, 1.0)
    ctrl = TorqueFeedbackPBC.design(plant, out, Q0, omega_c=5.0, inertia_scale=beta)
    target = Q0 + np.array([0.2, -0.15, 0.1, 0.2, -0.2, 0.15])
    hold = CallableTrajectory(lambda t: (target, np.zeros(6)), 6)
    x_m0 = np.concatenate((target, np.zeros(6)))  # a set point: the reference is constant
    loop = build_loop(plant, ctrl, output=out, trajectory=hold, ideal_model=im,
                      duration=duration, dt=dt, q0=Q0, qm0=plant.holding_motor_positions(Q0),
                      x_m0=x_m0)  # fmt: skip
    return plant, ctrl, target, run_loop(loop, engine)


def test_the_static_link_angles_are_where_the_springs_hold_the_arm():
    plant = _reduced_ur5()
    K = plant.motor.stiffness.tangent_stiffness(np.zeros(6))
    theta = plant.holding_motor_positions(Q0)
    np.testing.assert_allclose(static_link_angles(plant.link, K, theta), Q0, atol=1e-12)


def test_the_storage_function_decreases_to_the_set_point():
    """V̇ = −θ̇ᵀD_θθ̇ (Ott 2008): V falls monotonically (to the hold's rounding) to its minimum."""
    plant, ctrl, target, r = _regulation()
    theta_d = ctrl.motor_set_point(target)
    V = np.array([storage_function(plant, z, ctrl, theta_d) for z in r.states()[::10]])
    rise = np.diff(V).max()
    print(f"V: {V[0]:.4g} J -> {V[-1]:.3g} J, largest rise {rise:.3g} J")
    assert V[-1] < 1e-3 * V[0] and rise < 1e-6 * V[0]
    np.testing.assert_allclose(r.q[-1], target, atol=1e-3)


def test_the_torque_loop_scales_the_apparent_rotor_inertia():
    """At every sample B_θ θ̈ + τ_J = u: the rotors move as if their inertia were β B."""
    beta = 0.3
    plant, ctrl, target, r = _regulation(beta=beta, duration=0.2)
    n = plant.n
    rows = range(0, len(r.t), 50)
    for i in rows:
        z, tau = r.states()[i], r.tau[i]
        tau_j = plant.transmission_torques(z)
        theta_dd = plant.rhs(z, tau)[3 * n :]
        u = ctrl.outer(target, np.zeros(n), z[n : 2 * n], z[3 * n :])
        apparent = (u - tau_j) / theta_dd
        np.testing.assert_allclose(apparent, beta * plant.motor.rotor_inertia, rtol=1e-7)


def test_the_paper_arm_and_a_spatial_arm_track_within_five_percent_of_travel():
    from fjmanip.arm_run import prepare_arm
    from fjmanip.design.refine import reference_travel

    for robot, output in (("ur5", "joint"), ("ur5", "task:x,y,z,rx,ry,rz"),
                          ("paper_two_link", "task:x,y")):  # fmt: skip
        run = prepare_arm(robot, law="dmsac", output=output)
        ctrl = TorqueFeedbackPBC.design(run.plant, run.output, run.q0, run.ideal_model.bandwidth)
        loop = build_loop(run.plant, ctrl, output=run.output, trajectory=run.trajectory,
                          ideal_model=run.ideal_model, duration=run.duration, q0=run.q0,
                          qm0=run.qm0)  # fmt: skip
        r = run_loop(loop)
        m = run.output.dim
        travel = reference_travel(np.ptp(r.x_m[:, :m], axis=0), run.output.labels)
        e = np.abs(r.x - r.x_m[:, :m]).max(axis=0)
        print(robot, output, e / travel)
        assert r.status == "ok"
        assert np.all(e <= 0.05 * travel), (robot, output)
        assert r.metadata["controller"]["joint_torque"].startswith("Measurement.tau_j")


def test_bad_gains_and_a_missing_torque_reading_are_refused():
    plant = _reduced_ur5()
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    for beta in (0.0, 1.5):
        with pytest.raises(ParameterError, match="inertia_scale"):
            TorqueFeedbackPBC(plant, out, 1.0, 1.0, inertia_scale=beta)
    with pytest.raises(ParameterError, match="non-negative"):
        TorqueFeedbackPBC(plant, out, -1.0, 1.0)
    ctrl = TorqueFeedbackPBC(plant, out, 1.0, 1.0)
    ctrl.reset(LoopDimensions(n=6, m=6, n_m=12, p_m=12, dt=1e-3, samples=1))
    z = np.zeros(6)
    meas = Measurement(0.0, Q0, z, Q0, z, Q0, z, np.eye(6), Q0, np.zeros(12), np.zeros(12), Q0, z)
    with pytest.raises(ParameterError, match="tau_j"):
        ctrl(0.0, meas)


def _pose_output(plant, q):
    rot = plant.link.frame_kinematics(q, np.zeros(6)).rotation
    return TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"), reference_rotation=rot, alpha=1.0)


def test_the_cartesian_impedances_storage_function_decreases_to_the_set_point():
    """In 6-D pose on x(q̄(θ)), with ∂q̄/∂θ under gravity: V̇ = −(J̄θ̇)ᵀD_x(J̄θ̇)."""
    plant = _reduced_ur5()
    out = _pose_output(plant, Q0)
    im = fjmanip.IdealModel.second_order(6, 5.0, 0.9, 1.0)
    ctrl = TorqueFeedbackImpedance.design(plant, out, Q0, omega_c=5.0)
    target = Q0 + np.array([0.1, -0.1, 0.1, 0.1, -0.1, 0.1])
    x_d = out.evaluate(plant.link, target, np.zeros(6)).x
    hold = CallableTrajectory(lambda t: (x_d, np.zeros(6)), 6)
    loop = build_loop(plant, ctrl, output=out, trajectory=hold, ideal_model=im, duration=10.0,
                      dt=1e-4, q0=Q0, qm0=plant.holding_motor_positions(Q0),
                      x_m0=np.concatenate((x_d, np.zeros(6))))  # fmt: skip
    r = run_loop(loop)
    V = np.array([storage_function(plant, z, ctrl, x_d) for z in r.states()[::10]])
    rise = np.diff(V).max()
    print(f"V: {V[0]:.4g} J -> {V[-1]:.3g} J, largest rise {rise:.3g} J")
    assert V[-1] < 1e-3 * V[0] and rise < 1e-6 * V[0]
    assert np.abs(r.x[-1] - x_d).max() < 0.1 * np.abs(r.x[0] - x_d).max()


def test_the_impedance_tracks_a_6d_pose_and_the_papers_square():
    from fjmanip.arm_run import prepare_arm
    from fjmanip.design.refine import reference_travel

    for robot, output in (("ur5", "task:x,y,z,rx,ry,rz"), ("paper_two_link", "task:x,y")):
        run = prepare_arm(robot, law="dmsac", output=output)
        ctrl = TorqueFeedbackImpedance.design(run.plant, run.output, run.q0,
                                              run.ideal_model.bandwidth)  # fmt: skip
        loop = build_loop(run.plant, ctrl, output=run.output, trajectory=run.trajectory,
                          ideal_model=run.ideal_model, duration=run.duration, q0=run.q0,
                          qm0=run.qm0)  # fmt: skip
        r, p = run_loop(loop, "compiled"), run_loop(loop, "python")
        assert r.metadata["engine"] == "compiled" and np.abs(r.q - p.q).max() < 1e-12
        m = run.output.dim
        travel = reference_travel(np.ptp(r.x_m[:, :m], axis=0), run.output.labels)
        e = np.abs(r.x - r.x_m[:, :m]).max(axis=0)
        print(robot, output, e / travel)
        assert r.status == "ok" and np.all(e <= 0.05 * travel), (robot, output)


def test_the_impedance_matrices_are_checked():
    plant = _reduced_ur5()
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    with pytest.raises(ParameterError, match="symmetric"):
        TorqueFeedbackImpedance(plant, out, np.triu(np.ones((6, 6))), np.eye(6))
    with pytest.raises(ParameterError, match="semi-definite"):
        TorqueFeedbackImpedance(plant, out, -np.eye(6), np.eye(6))
    ctrl = TorqueFeedbackImpedance(plant, out, np.full(6, 100.0), 10.0)
    assert ctrl.describe()["stiffness_x"] == (100.0 * np.eye(6)).tolist()
