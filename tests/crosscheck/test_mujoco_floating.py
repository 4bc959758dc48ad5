"""The free-floating flexible arm against the same mechanism on MuJoCo's free joint.

An independent check of the free-floating plant and its Lie-group stepper (skipped
without mujoco): MuJoCo builds the spacecraft as a body with a free joint, the arm's
links and a rotor hinge body per joint on it, tendon springs, and integrates with its
RK4; both sides run the same motor PD around a moving set point, fed their own state.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

import fjmanip
from benchmarks.mujoco_spatial import run_both_floating
from fjmanip.motor import LinearStiffness, MotorLayer
from fjmanip.plant import Spacecraft


def _pd(link, motor, q0):
    n = link.n
    diag = np.diag(link.mass_matrix(q0)) + motor.rotor_inertia
    kp, kd, w = 4.0 * diag, 2.8 * diag, 1.3 + 0.8 * np.arange(n)

    def torque(t, z):
        return kp * (q0 + 0.3 * np.sin(w * t) - z[n : 2 * n]) - kd * z[3 * n : 4 * n]

    return torque


def test_same_free_floating_trajectory_as_mujoco_over_3_s():
    """UR5 with rotor bodies on a light spacecraft, mounted off-centre and turned."""
    name = "ur5"
    link, q0 = fjmanip.load_robot(name), np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    k = np.full(6, 800.0)
    motor = MotorLayer(np.full(link.n, 0.05), LinearStiffness(k), coupling="rotor_bodies")
    # a light, tilted mounting: the base turns and moves in 3-D
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    sc = Spacecraft(5.0 * link.n, np.diag([2.0, 3.0, 4.0]), (0.3, 0.1, -0.2), rot)
    r = run_both_floating(link, motor, sc, _pd(link, motor, q0), q0, 3.0)
    err_q = np.abs(r["q_fjmanip"] - r["q_mujoco"]).max()
    err_p = np.abs(r["base_fjmanip"] - r["base_mujoco"]).max()
    err_R = np.abs(r["R_fjmanip"] - r["R_mujoco"]).max()
    moved = np.abs(r["base_fjmanip"] - r["base_fjmanip"][0]).max()
    turned = np.abs(r["R_fjmanip"] - r["R_fjmanip"][0]).max()
    print(f"{name}: |dq| {err_q:.1e} rad, |dp_base| {err_p:.1e} m, |dR_base| {err_R:.1e}; "
          f"base moved {moved:.3f} m, turned {turned:.3f}")  # fmt: skip
    assert moved > 1e-3 and turned > 1e-3  # the base reacts
    assert err_q <= 1e-8 and err_p <= 1e-8 and err_R <= 1e-8
