"""The demo path: at rest at the start, inside the joint limits, reachable in task space."""

import numpy as np
import pytest

import fjmanip
from fjmanip.design import demo_trajectory, fitted_demo, joint_limits, start_configuration
from fjmanip.errors import ParameterError
from fjmanip.loop import HarmonicTrajectory
from fjmanip.outputs import JointSpaceOutput, TaskSpaceOutput


def test_harmonic_trajectory_starts_at_rest_and_its_velocity_is_the_derivative():
    traj = HarmonicTrajectory([0.2, -0.1], [0.3, -0.2], period=4.0)
    x0, v0 = traj(0.0)
    assert np.allclose(x0, [0.2, -0.1]) and np.allclose(v0, 0.0)
    t = np.linspace(0.0, 8.0, 8001)
    X, V = traj.evaluate_many(t)
    acc = np.gradient(V, t, axis=0)
    assert np.abs(acc[:3]).max() < 1e-3  # zero acceleration at the start, too
    assert np.allclose(np.gradient(X, t, axis=0)[1:-1], V[1:-1], atol=2e-5)
    assert np.allclose(X.max(0) - X.min(0), traj.travel, rtol=1e-6)
    assert np.allclose(X[-1], X[0])  # closed after a period
    with pytest.raises(ParameterError, match="harmonics"):
        HarmonicTrajectory([0.0], [1.0], 1.0, harmonics=[0.5])


@pytest.mark.parametrize("name", ["panda", "kinova", "ur10"])
def test_joint_space_demo_stays_inside_the_urdf_limits(name):
    link = fjmanip.load_robot(name)
    out = JointSpaceOutput().bind(link)
    q0 = start_configuration(link, out)
    lo, hi = joint_limits(link)
    assert np.all(q0 > lo) and np.all(q0 < hi)
    traj = demo_trajectory(link, out, q0)
    X = traj.sample(np.linspace(0.0, traj.period, 801))
    assert np.all(X >= lo - 1e-12) and np.all(X <= hi + 1e-12)
    assert np.all(traj.travel > 0.05) and np.all(traj.travel <= 0.3 + 1e-12)  # rad


def test_task_space_start_is_well_conditioned_and_the_demo_is_reachable():
    link = fjmanip.load_robot("ur5")
    out = TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"))
    q0 = start_configuration(link, out)
    assert np.array_equal(q0, start_configuration(link, out))  # deterministic
    cond = np.linalg.cond(out.evaluate(link, q0, np.zeros(6)).jacobian)
    neutral = np.linalg.cond(out.evaluate(link, link.neutral(), np.zeros(6)).jacobian)
    assert cond < 100 and cond < neutral  # the UR5's neutral pose is singular
    traj = demo_trajectory(link, out, q0)
    q = q0
    for x in traj.sample(np.linspace(0.0, traj.period, 21)):
        q = fjmanip.inverse_kinematics(link, out, x, q)


def test_fitted_demo_slows_down_for_a_slower_arm():
    link = fjmanip.load_robot("ur5")
    out = JointSpaceOutput().bind(link)
    q0 = start_configuration(link, out)
    fast, slow = fitted_demo(link, out, q0, 20.0), fitted_demo(link, out, q0, 2.0)
    assert slow.period > fast.period
