"""The momentum observer: its residual is τ_ext through the designed first-order filter."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip.controllers.torque_feedback import TorqueFeedbackPBC
from fjmanip.errors import ParameterError
from fjmanip.loop import build_loop, run_loop
from fjmanip.loop.trajectories import CallableTrajectory
from fjmanip.observers import MomentumObserver, Observed
from fjmanip.outputs import JointSpaceOutput
from fjmanip.plant import flexible_arm

Q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
CAPTURE = fjmanip.PayloadCapture(time=0.3, mass=2.0, offset=[0.0, 0.0, 0.05])
GAIN = 25.0


def _reduced_ur5():
    arm = flexible_arm("ur5", gravity=True)
    return fjmanip.FlexibleJointPlant(arm.link, arm.motor.replace(coupling="none"))


@pytest.fixture(scope="module")
def held_run():
    """The UR5 held at q0 by joint-torque PBC; an unmodelled 2 kg payload captured at 0.3 s."""
    plant = _reduced_ur5()
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    im = fjmanip.IdealModel.second_order(6, 5.0, 0.9, 1.0)
    pbc = TorqueFeedbackPBC.design(plant, out, Q0, omega_c=8.0)
    ctrl = Observed(pbc, MomentumObserver(plant, GAIN))
    hold = CallableTrajectory(lambda t: (Q0, np.zeros(6)), 6)
    loop = build_loop(plant, ctrl, output=out, trajectory=hold, ideal_model=im, duration=3.0,
                      dt=2e-4, q0=Q0, qm0=plant.holding_motor_positions(Q0),
                      x_m0=np.concatenate((Q0, np.zeros(6))), events=[CAPTURE])  # fmt: skip
    return plant, run_loop(loop)


def test_the_residual_settles_on_the_payloads_weight(held_run):
    """At rest, r = g_n(q) − τ_J: minus the unmodelled payload's gravity torque."""
    plant, r = held_run
    res = r.controller_log["momentum.r"]
    carried = CAPTURE.link_model(plant.link)
    q = r.q[-1]
    expected = plant.link.gravity_torque(q) - carried.gravity_torque(q)
    print(f"residual {res[-1]}, payload torque {expected}")
    assert np.abs(expected).max() > 1.0  # the payload loads the shoulder and elbow
    assert np.abs(res[-1] - expected).max() < 1e-3 * np.abs(expected).max()
    before = res[: int(0.3 / 2e-4)]
    assert np.abs(before).max() < 1e-6 * np.abs(expected).max()  # no disturbance, no residual


def test_the_residual_is_the_external_torque_through_the_designed_filter(held_run):
    """r against τ_ext = M_n q̈ + C_n q̇ + g_n − τ_J (the true accelerations) filtered at K_O.

    The residual comes from momenta and torques alone; the prediction from the true plant's
    accelerations, through ṙ = K_O(τ_ext − r): the estimate lags τ_ext as designed.
    """
    plant, r = held_run
    carried = fjmanip.FlexibleJointPlant(CAPTURE.link_model(plant.link), plant.motor)
    z, tau, t = r.states(), r.tau, r.t
    n, link = plant.n, plant.link

    def external(k, true):  # the link's acceleration does not depend on τ (no coupling)
        q, dq = z[k, :n], z[k, 2 * n : 3 * n]
        ddq = true.rhs(z[k], tau[k])[2 * n : 3 * n]
        return (
            link.mass_matrix(q) @ ddq
            + link.nonlinear_effects(q, dq)
            - true.transmission_torques(z[k])
        )

    T = t[1] - t[0]
    a, b = (1 - 0.5 * GAIN * T) / (1 + 0.5 * GAIN * T), 0.5 * GAIN * T / (1 + 0.5 * GAIN * T)
    pred = np.zeros((len(t), n))  # ṙ = K_O(τ_ext − r) by the trapezoidal rule
    for k in range(1, len(t)):  # each interval with both ends on the plant that ran it
        true = carried if t[k - 1] >= CAPTURE.time - 1e-12 else plant
        pred[k] = a * pred[k - 1] + b * (external(k - 1, true) + external(k, true))
    res = r.controller_log["momentum.r"]
    scale = np.abs(res[-1]).max()
    err = np.abs(res - pred).max()
    print(f"max |r − filtered τ_ext| {err:.3g} N·m against |τ_ext| {scale:.3g} N·m")
    assert err < 1e-3 * scale


def test_bad_gains_and_a_missing_torque_reading_are_refused():
    plant = _reduced_ur5()
    with pytest.raises(ParameterError, match="K_O"):
        MomentumObserver(plant, [1.0, 1.0, 0.0, 1.0, 1.0, 1.0])
    with pytest.raises(ParameterError, match="observers"):
        Observed(fjmanip.FixedGainComposite([1.0] * 6, 1.0))
    ctrl = Observed(fjmanip.FixedGainComposite([1.0] * 6, 1.0), MomentumObserver(plant, 5.0))
    assert ctrl.measures_joint_torque  # the loop hands it the joint torques
