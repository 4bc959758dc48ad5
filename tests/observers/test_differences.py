"""Rates from the encoders' differences, handed to a controller in place of measured ones."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip.controllers.tuning import fast_damping
from fjmanip.errors import ParameterError
from fjmanip.loop import build_loop, run_loop
from fjmanip.loop.trajectories import CallableTrajectory
from fjmanip.observers import DifferencedRates, Observed
from fjmanip.outputs import JointSpaceOutput
from fjmanip.plant import flexible_arm

Q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
DT = 1e-3


def _run(ctrl, plant, out, im, target):
    hold = CallableTrajectory(lambda t: (target, np.zeros(6)), 6)
    loop = build_loop(plant, ctrl, output=out, trajectory=hold, ideal_model=im, duration=3.0,
                      dt=DT, q0=Q0, qm0=plant.holding_motor_positions(Q0),
                      x_m0=np.concatenate((target, np.zeros(6))))  # fmt: skip
    return run_loop(loop)


def test_a_controller_on_differenced_rates():
    """The handed rates are the angles' backward differences, and the law still tracks."""
    arm = flexible_arm("ur5", gravity=True)
    plant = fjmanip.FlexibleJointPlant(arm.link, arm.motor.replace(coupling="none"))
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    im = fjmanip.IdealModel.second_order(6, 5.0, 0.9, 1.0)
    target = Q0 + np.array([0.05, -0.04, 0.03, 0.05, -0.05, 0.04])

    def law():
        return fjmanip.ModelBasedComposite.design(plant, out, im, fast_damping(plant))

    full = _run(law(), plant, out, im, target)
    r = _run(Observed(law(), DifferencedRates(out, plant.link)), plant, out, im, target)
    rates = r.controller_log["differences.rates"]
    n = plant.n
    np.testing.assert_allclose(rates[1:, :n], np.diff(r.q[: len(rates)], axis=0) / DT,
                               rtol=1e-9, atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(rates[1:, n:], np.diff(r.qm[: len(rates)], axis=0) / DT,
                               rtol=1e-9, atol=1e-12)  # fmt: skip
    assert np.all(rates[0] == 0.0)
    travel = np.abs(target - Q0).max()
    gap, end = np.abs(r.q - full.q).max(), np.abs(r.q[-1] - target).max()
    print(f"gap to the measured rates' run {gap:.3g} rad, final error {end:.3g} rad")
    assert end < 0.01 * travel and gap < 0.05 * travel


def test_bad_sides_are_refused():
    link = fjmanip.load_robot("ur5")
    out = JointSpaceOutput(alpha=1.0).bind(link)
    with pytest.raises(ParameterError, match="sides"):
        DifferencedRates(out, link, sides=("wheel",))
