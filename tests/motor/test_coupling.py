"""The coupling matrix S of (A1)–(A2) and the rotor-body model."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip import FlexibleJointPlant, LinearStiffness, MotorLayer
from fjmanip.errors import ParameterError
from fjmanip.motor.coupling import constant_coupling_matrix, rotor_body_model
from fjmanip.paper import paper_motor_layer


def test_paper_S_matrix(paper_robot):
    plant = FlexibleJointPlant(paper_robot, paper_motor_layer("nonlinear"))
    np.testing.assert_array_equal(plant.coupling_matrix, [[0.0, 1.0], [0.0, 0.0]])
    S = constant_coupling_matrix(paper_robot, np.array([0.3, 0.7]))
    np.testing.assert_array_equal(S, [[0.0, 0.7], [0.0, 0.0]])  # S = [[0, J_m2], [0, 0]]


def test_S_refused_for_spatial_arms(ur5):
    with pytest.raises(ParameterError, match="rotor_bodies"):
        FlexibleJointPlant(
            ur5, MotorLayer(np.ones(6), LinearStiffness(np.ones(6)), coupling="constant")
        )


def test_rotor_body_block_equals_S_on_planar_arm(paper_robot, rng):
    plant = FlexibleJointPlant(
        paper_robot,
        MotorLayer([1.0, 2.0], LinearStiffness([500.0, 500.0]), coupling="rotor_bodies"),
    )
    H = plant.inertia_matrix(rng.normal(size=2))
    np.testing.assert_allclose(H[:2, 2:], [[0.0, 2.0], [0.0, 0.0]], atol=1e-14)
    M = paper_robot.mass_matrix(np.zeros(2))
    Hq = plant.inertia_matrix(np.zeros(2))
    np.testing.assert_allclose(Hq[:2, :2] - M, [[2.0, 0.0], [0.0, 0.0]], atol=1e-12)


def test_rotor_body_model_ordering_is_depth_first(ur5):
    model, li, ri = rotor_body_model(ur5, np.full(6, 0.1))
    assert model.nv == 12
    assert sorted(np.concatenate([li, ri]).tolist()) == list(range(12))
    # each rotor sits directly before its joint in the depth-first order
    np.testing.assert_array_equal(li - ri, 1)


def test_rotor_body_model_keeps_unaligned_axes(tmp_path):
    from fjmanip import load_robot

    axes = [(0.0, 0.6, 0.8), (0.8, 0.0, -0.6)]
    body = ['<robot name="u"><link name="l0"/>']
    for i, a in enumerate(axes, 1):
        body.append(
            f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 0.3"/><axis xyz="{a[0]} {a[1]} {a[2]}"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            f'<link name="l{i}"><inertial><mass value="1"/>'
            '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>'
        )
    path = tmp_path / "unaligned.urdf"
    path.write_text("".join(body) + "</robot>")
    link = load_robot(path)
    model, li, ri = rotor_body_model(link, np.array([0.2, 0.3]))
    for j in range(2):
        rotor, joint = model.joints[int(ri[j]) + 1], model.joints[int(li[j]) + 1]
        assert rotor.shortname() == joint.shortname() == "JointModelRevoluteUnaligned"
        np.testing.assert_allclose(rotor.extract().axis, axes[j], atol=1e-12)
        np.testing.assert_allclose(joint.extract().axis, axes[j], atol=1e-12)
