"""Pinocchio link model against the closed-form two-link formulas; loading; bad input."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from fjmanip import load_robot
from fjmanip.errors import (
    FjmanipError,
    FrameNotFoundError,
    JointNotFoundError,
    ParameterError,
    RobotLoadError,
    UnsupportedJointError,
)
from fjmanip.robot.link_model import LinkModel
from fjmanip.robot.resources import bundled_urdf_path

N_STATES = 100
RTOL = 1e-10


def _rel(a, b):
    return np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b)))


def test_cross_validation_against_closed_form(paper_robot, closed_form, rng):
    worst = {}
    for _ in range(N_STATES):
        q = rng.uniform(-np.pi, np.pi, 2)
        dq = rng.uniform(-3, 3, 2)
        k = paper_robot.frame_kinematics(q, dq)
        checks = {
            "M": (paper_robot.mass_matrix(q), closed_form.M(q)),
            "C": (paper_robot.coriolis_matrix(q, dq), closed_form.C(q, dq)),
            "Cqdot": (paper_robot.nonlinear_effects(q, dq), closed_form.C(q, dq) @ dq),
            "x_r": (k.position[:2], closed_form.fk(q)),
            "xdot_r": (k.velocity[:2], closed_form.xdot(q, dq)),
            "J": (k.jacobian[:2], closed_form.J(q)),
            "Jdot_qdot": (k.bias_acceleration[:2], closed_form.jdot_qdot(q, dq)),
        }
        for name, (a, b) in checks.items():
            worst[name] = max(worst.get(name, 0.0), _rel(a, b))
    print("max relative error over", N_STATES, "states:", worst)
    assert all(v < RTOL for v in worst.values()), worst


def test_planar_arm_motion_stays_in_plane(paper_robot, rng):
    q = rng.uniform(-1, 1, 2)
    k = paper_robot.frame_kinematics(q, rng.uniform(-1, 1, 2))
    assert k.position[2] == pytest.approx(0.0, abs=1e-14)
    np.testing.assert_allclose(k.jacobian[2:5], 0.0, atol=1e-14)


def test_forward_dynamics_inverts_mass_matrix(paper_robot, rng):
    q, dq, tau = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
    ddq = paper_robot.forward_dynamics(q, dq, tau)
    M = paper_robot.mass_matrix(q)
    np.testing.assert_allclose(M @ ddq + paper_robot.nonlinear_effects(q, dq), tau, atol=1e-10)


def test_inverse_dynamics_and_its_derivatives_on_a_spatial_arm(rng):
    """RNEA against M q̈ + n, its analytical derivatives against central differences."""
    ur5 = load_robot("ur5", gravity=True)
    q, dq, ddq = rng.normal(size=6), rng.normal(size=6), rng.normal(size=6)
    tau = ur5.inverse_dynamics(q, dq, ddq)
    np.testing.assert_allclose(tau, ur5.mass_matrix(q) @ ddq + ur5.nonlinear_effects(q, dq),
                               atol=1e-10)  # fmt: skip
    d_q, d_v, M = ur5.inverse_dynamics_derivatives(q, dq, ddq)
    np.testing.assert_allclose(M, ur5.mass_matrix(q), atol=1e-12)
    h = 1e-6
    for j in range(6):
        e = np.eye(6)[j] * h
        fd_q = (ur5.inverse_dynamics(q + e, dq, ddq) - ur5.inverse_dynamics(q - e, dq, ddq)) / (
            2 * h
        )
        fd_v = (ur5.inverse_dynamics(q, dq + e, ddq) - ur5.inverse_dynamics(q, dq - e, ddq)) / (
            2 * h
        )
        np.testing.assert_allclose(d_q[:, j], fd_q, atol=1e-6)
        np.testing.assert_allclose(d_v[:, j], fd_v, atol=1e-6)
    np.testing.assert_allclose(ur5.integrate(q, dq), q + dq, atol=1e-15)  # revolute joints
    G = ur5.gravity_torque_derivative(q)
    fd_g = np.array([(ur5.gravity_torque(q + e) - ur5.gravity_torque(q - e)) / (2 * h)
                     for e in np.eye(6) * h]).T  # fmt: skip
    np.testing.assert_allclose(G, fd_g, atol=1e-6)
    np.testing.assert_allclose(G, G.T, atol=1e-9)  # the Hessian of the potential


def test_paper_urdf_encodes_the_benchmark_arm(paper_robot):
    model = paper_robot.model
    masses = [model.inertias[j].mass for j in range(1, model.njoints)]
    np.testing.assert_allclose(masses, [1.5075, 1.5075])
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        np.testing.assert_allclose(inertia.lever, [2.25, 0, 0])
        assert inertia.inertia[2, 2] == pytest.approx(1.5075 * 4.5**2 / 12)
    assert np.all(np.asarray(model.armature) == 0.0)
    assert paper_robot.joint_types == ["JointModelRZ", "JointModelRZ"]
    np.testing.assert_allclose(paper_robot.frame_position(np.zeros(2)), [9.0, 0, 0])


def test_gravity_off_by_default_and_settable(paper_robot):
    np.testing.assert_array_equal(paper_robot.gravity, 0.0)
    ur = load_robot("ur5", gravity=True)
    assert np.linalg.norm(ur.gravity_torque(np.full(6, 0.3))) > 1.0
    assert np.linalg.norm(load_robot("ur5").gravity_torque(np.full(6, 0.3))) == 0.0


def test_sources_path_name_erd_and_model(tmp_path):
    p = bundled_urdf_path("paper_two_link")
    by_path = load_robot(p)
    by_str = load_robot(str(p))
    assert by_path.n == by_str.n == 2
    model = pin.buildModelFromUrdf(str(p))
    before = model.nv, list(model.armature), model.gravity.linear.copy()
    wrapped = load_robot(model, end_effector="end_effector")
    assert wrapped.n == 2
    assert (model.nv, list(model.armature)) == before[:2]
    np.testing.assert_array_equal(model.gravity.linear, before[2])  # user's model untouched


def test_panda_fingers_locked_by_default(panda):
    assert panda.n == 7
    assert all("finger" not in j for j in panda.joint_names)


def test_actuated_joints_lock_the_rest(ur5):
    r = load_robot(
        "ur5",
        actuated_joints=["shoulder_pan_joint", "shoulder_lift_joint"],
        locked_configuration={"elbow_joint": 0.5},
    )
    assert r.n == 2 and r.joint_names == ["shoulder_pan_joint", "shoulder_lift_joint"]


def test_user_armature_is_refused():
    model = pin.buildModelFromUrdf(str(bundled_urdf_path("paper_two_link")))
    model.armature = np.array([0.5, 0.5])
    with pytest.raises(ParameterError, match="armature"):
        LinkModel(model)
    assert np.all(model.armature == 0.5)


# ---------------------------------------------------------------- bad input
def test_missing_file():
    with pytest.raises(RobotLoadError, match="no such file") as ei:
        load_robot("/nonexistent/arm.urdf")
    assert isinstance(ei.value, OSError) and isinstance(ei.value, FjmanipError)


def test_malformed_xml(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(RobotLoadError, match="malformed XML"):
        load_robot(p)


def test_not_a_robot_document(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text("<html/>")
    with pytest.raises(RobotLoadError, match="expected <robot>"):
        load_robot(p)


def test_unknown_name_lists_known():
    with pytest.raises(RobotLoadError, match="ur5"):
        load_robot("no_such_robot")


def test_missing_frame():
    with pytest.raises(FrameNotFoundError, match="end_effector") as ei:
        load_robot("paper_two_link", end_effector="gripper")
    assert isinstance(ei.value, KeyError)
    assert "end_effector" in ei.value.available


def test_missing_joint():
    with pytest.raises(JointNotFoundError) as ei:
        load_robot("paper_two_link", actuated_joints=["joint1", "joint9"])
    assert ei.value.name == "joint9"


def _urdf_with_joint(tmp_path, jtype: str) -> str:
    p = tmp_path / f"{jtype}.urdf"
    p.write_text(
        f"""<robot name="r"><link name="base"/>
        <joint name="j1" type="{jtype}"><parent link="base"/><child link="l1"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <link name="l1"><inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"""
    )
    return str(p)


@pytest.mark.parametrize("jtype", ["floating", "planar"])
def test_unsupported_joint_types(tmp_path, jtype):
    with pytest.raises(UnsupportedJointError, match="JointModelRZ") as ei:
        load_robot(_urdf_with_joint(tmp_path, jtype))
    assert isinstance(ei.value, ValueError)


@pytest.mark.parametrize("jtype", ["revolute", "prismatic", "continuous"])
def test_supported_joint_types(tmp_path, jtype):
    assert load_robot(_urdf_with_joint(tmp_path, jtype)).n == 1


def test_continuous_joints_become_angle_coordinates_with_the_same_dynamics(rng):
    """Kinova's joints 1, 4 and 6 are continuous: (cos, sin) in Pinocchio, one angle here."""
    import pinocchio as pin

    from fjmanip.robot.resources import example_robot_urdf_path

    path, _ = example_robot_urdf_path("kinova")
    full = pin.buildModelFromUrdf(str(path))
    full.gravity = pin.Motion.Zero()
    link = load_robot("kinova")
    assert link.n == 6 and link.continuous_joints == ["j2s6s200_joint_1", "j2s6s200_joint_4",
                                                      "j2s6s200_joint_6"]  # fmt: skip
    assert set(link.joint_types) == {"JointModelRZ"}
    assert np.all(np.isinf(link.model.upperPositionLimit[[0, 3, 5]]))
    data = full.createData()
    for _ in range(5):
        th, dth = rng.uniform(-3, 3, 6), rng.normal(size=6)
        qf = np.concatenate(
            [
                [np.cos(a), np.sin(a)] if full.joints[j + 1].nq == 2 else [a]
                for j, a in enumerate(th)
            ]
        )
        M = pin.crba(full, data, qf)
        np.testing.assert_allclose(np.triu(M) + np.triu(M, 1).T, link.mass_matrix(th), atol=1e-12)
        nle = pin.rnea(full, data, qf, dth, np.zeros(6))
        np.testing.assert_allclose(nle, link.nonlinear_effects(th, dth), atol=1e-12)
        pin.forwardKinematics(full, data, qf)
        fid = full.getFrameId(link.end_effector)
        X = pin.updateFramePlacement(full, data, fid).translation
        np.testing.assert_allclose(X, link.frame_position(th), atol=1e-12)
