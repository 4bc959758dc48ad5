"""The flexible UR5 and Panda with gravity against the same arms built in MuJoCo.

An independent check of the spatial rotor-body plant (skipped without mujoco): MuJoCo
builds the arm from the Pinocchio model's bodies with its own dynamics (a rotor hinge
body per joint on the link that carries it, tendon springs, its gravity), and both
integrate the same torque law (a gravity hold plus a motor PD around a moving set point,
fed each side's own state) with RK4 at the same step.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

import fjmanip
from benchmarks.mujoco_spatial import run_both


def _case(name: str, q0: list[float]):
    link = fjmanip.load_robot(name, gravity=True)
    motor = fjmanip.flexible_arm(name, link=link).motor
    q = np.array(q0)
    g = link.gravity_torque(q)
    qm0 = q + g / motor.stiffness.tangent_stiffness(np.zeros(link.n))
    n = link.n
    diag = np.diag(link.mass_matrix(q)) + motor.rotor_inertia
    kp, kd = 4.0 * diag, 2.8 * diag  # a motor PD of about 2 rad/s around a moving set point
    w = 1.3 + 0.8 * np.arange(n)

    def torque(t: float, z: np.ndarray) -> np.ndarray:
        target = qm0 + 0.3 * np.sin(w * t)
        return g + kp * (target - z[n : 2 * n]) - kd * z[3 * n :]

    return link, motor, torque, q, qm0


@pytest.mark.parametrize(
    ("name", "q0"),
    [
        ("ur5", [0.0, -1.2, 1.5, -1.9, -1.57, 0.0]),
        ("panda", [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8]),
    ],
)
def test_same_trajectory_as_mujoco_over_5_s(name, q0):
    link, motor, torque, q, qm0 = _case(name, q0)
    r = run_both(link, motor, torque, q, qm0, 5.0)
    err = np.abs(r["q_fjmanip"] - r["q_mujoco"]).max()
    motion = np.abs(r["q_fjmanip"] - q).max()
    print(f"{name}: max |q_fjmanip - q_mujoco| over 5 s = {err:.2e} rad (motion {motion:.2f} rad)")
    assert motion > 0.2  # the torques move the arm well away from its start
    assert err <= 1e-9


def test_the_check_sees_a_missing_rotor_coupling():
    """Without rotor-link coupling fjmanip's trajectory leaves MuJoCo's: the check can fail."""
    from fjmanip.motor.layer import MotorLayer

    link, motor, torque, q, qm0 = _case("ur5", [0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    uncoupled = MotorLayer(motor.rotor_inertia, motor.stiffness, coupling="none")
    r = run_both(link, uncoupled, torque, q, qm0, 2.0)
    mj = run_both(link, motor, torque, q, qm0, 2.0)["q_mujoco"]
    assert np.abs(r["q_fjmanip"] - mj).max() > 1e-4
