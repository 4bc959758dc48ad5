"""Bundled flexible arms, inertia-scaled tuning, inverse kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip import JointSpaceOutput, TaskSpaceOutput, inverse_kinematics
from fjmanip.controllers.tuning import effective_inertia, fast_damping, scaled_dsac_gains
from fjmanip.errors import JointNotFoundError, RobotLoadError, WorkspaceError
from fjmanip.paper import paper_initial_configuration, paper_plant
from fjmanip.plant import arm_names, flexible_arm


@pytest.mark.parametrize("name", ["planar_three_link", "ur5", "panda"])
def test_every_arm_builds(name):
    assert name in arm_names()
    plant = flexible_arm(name)
    assert plant.n == plant.link.n and plant.n in (3, 6, 7)


def test_locked_joints_keep_the_right_motor_entries():
    full = flexible_arm("panda")
    six = flexible_arm("panda", actuated_joints=[f"panda_joint{i}" for i in range(2, 8)])
    np.testing.assert_array_equal(six.motor.rotor_inertia, full.motor.rotor_inertia[1:])
    with pytest.raises(JointNotFoundError):
        flexible_arm("panda", actuated_joints=["panda_finger_joint1"])
    with pytest.raises(RobotLoadError):
        flexible_arm("paper_two_link")


def test_effective_inertia_and_damping():
    plant = paper_plant("nominal")
    q = paper_initial_configuration()
    out = TaskSpaceOutput(alpha=0.5)
    J = plant.link.frame_kinematics(q, np.zeros(2)).jacobian[:2]
    H = plant.link.mass_matrix(q) + np.eye(2)
    lam = np.linalg.inv(J @ np.linalg.solve(H, J.T))
    np.testing.assert_allclose(effective_inertia(plant, out, q), np.diag(lam))
    np.testing.assert_allclose(fast_damping(plant, 0.5), np.sqrt(500.0))
    ur = flexible_arm("ur5")
    g = scaled_dsac_gains(ur, JointSpaceOutput().bind(ur.link), np.zeros(6), 10, 20, 1, 2)
    assert g.gamma_px.shape == (12,) and g.gamma_pe.shape == (6,)


def test_inverse_kinematics_and_unreachable_start():
    plant = paper_plant("nominal")
    out = TaskSpaceOutput(alpha=0.5)
    q = inverse_kinematics(plant.link, out, [6.3, -6.3], q_seed=[-1.0, 0.5])
    np.testing.assert_allclose(q, paper_initial_configuration(), atol=1e-9)
    with pytest.raises(WorkspaceError, match="out of reach"):
        inverse_kinematics(plant.link, out, [9.5, 0.0])
