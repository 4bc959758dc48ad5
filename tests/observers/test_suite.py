"""The sensor suite: its words and rules, and a controller that gets only what it names."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip.controllers.base import Controller
from fjmanip.errors import ParameterError
from fjmanip.observers import Observed, Sensors
from fjmanip.observers.suite import ModelJointTorque, SensorMask
from fjmanip.paper import paper_controller, paper_output, paper_plant


class Recording(Controller):
    """The paper's DSAC, keeping every measurement it is handed."""

    def __init__(self, measures_torque: bool = False) -> None:
        self.law = paper_controller("dsac")
        self.name, self.sample_time = "recording", None
        self.measures_joint_torque = measures_torque
        self.seen: list = []

    def reset(self, dims):
        self.law.reset(dims)
        self.seen = []

    def __call__(self, t, meas):
        self.seen.append(meas)
        return self.law(t, meas)

    def log(self):
        return {}


def _run(sensors, duration=0.3, ctrl=None):
    ctrl = Recording() if ctrl is None else ctrl
    r = fjmanip.simulate("paper_two_link", ctrl, duration=duration, sensors=sensors)
    return r, ctrl


@pytest.mark.parametrize(
    "text",
    ["motor-encoders", "link-encoders", "motor-encoders+torque-sensors+kalman",
     "link-encoders+motor-encoders+differences", "link-encoders+motor-encoders+estimated"],
)  # fmt: skip
def test_a_suite_reads_back_as_written(text):
    suite = Sensors.parse(text)
    assert Sensors.parse(suite.spec()) == suite


def test_the_rules_are_checked_once_with_the_option_named():
    assert Sensors().full and not Sensors.parse("motor-encoders").full
    assert Sensors.parse("motor-encoders").rates == "estimated"
    with pytest.raises(ParameterError, match="--sensors"):
        Sensors.parse("motor-encoders+camera", option="--sensors")
    with pytest.raises(ParameterError, match="at least one encoder"):
        Sensors.parse("torque-sensors")
    with pytest.raises(ParameterError, match="both encoders"):
        Sensors.parse("motor-encoders+differences")
    with pytest.raises(ParameterError, match="at most one"):
        Sensors.parse("link-encoders+motor-encoders+differences+tachometers")
    with pytest.raises(ParameterError, match="estimator"):
        Sensors(link=False, estimator="luenberger")
    with pytest.raises(ParameterError, match="sensors"):
        fjmanip.simulate("paper_two_link", paper_controller("dsac"), sensors=3)


def test_the_whole_state_wraps_nothing_and_matches_the_default_run():
    ctrl = paper_controller("dsac")
    assert Sensors().wrap(ctrl, paper_plant(), None, np.zeros(2)) is ctrl
    a, _ = _run("link")
    b, _ = _run(Sensors())
    assert np.array_equal(a.q, b.q)
    assert a.summary()["sensors"]["spec"] == "whole state"
    assert b.summary()["sensors"]["spec"] == "link-encoders+motor-encoders+tachometers"


def test_the_mask_blanks_what_is_not_read_and_the_last_stage_refuses_a_blank():
    plant = paper_plant()
    _, ctrl = _run("link", duration=0.01)
    meas = ctrl.seen[3]._replace(tau_j=np.ones(2))
    masked = SensorMask(Sensors.parse("motor-encoders"), None, plant).update(0.0, meas)
    for f in ("q", "dq", "dqm", "x", "xdot", "jacobian", "y", "e_y"):
        assert np.all(np.isnan(getattr(masked, f))), f
    assert np.array_equal(masked.qm, meas.qm) and masked.tau_j is None
    last = ModelJointTorque(plant, active=False)
    with pytest.raises(ParameterError, match="unread and unestimated"):
        last.update(0.0, masked)
    assert last.update(0.0, meas) is meas


def test_differences_hand_the_controller_the_encoders_backward_differences():
    r, ctrl = _run("link-encoders+motor-encoders+differences")
    q, qm, dt = r.q, r.signal("qm"), r.metadata["dt"]
    for k in (1, 50, 200):
        seen = ctrl.seen[k]
        assert np.array_equal(seen.q, q[k])  # the angles as read
        assert np.allclose(seen.dq, (q[k] - q[k - 1]) / dt, rtol=0, atol=1e-9)
        assert np.allclose(seen.dqm, (qm[k] - qm[k - 1]) / dt, rtol=0, atol=1e-9)
        assert not np.allclose(seen.dq, r.signal("dq")[k], rtol=0, atol=1e-9)
    assert r.summary()["sensors"]["spec"] == "link-encoders+motor-encoders+differences"


@pytest.mark.parametrize("estimator", ["nicosia-tomei", "kalman"])
def test_on_motor_encoders_the_link_state_is_the_observers_not_the_robots(estimator):
    """Started at rest at the wrong angles, the observer's estimate is what the law sees."""
    plant = paper_plant()
    q_start = fjmanip.paper_initial_configuration()
    wrong = np.concatenate((q_start + 0.01, plant.holding_motor_positions(q_start),
                            np.zeros(4)))  # fmt: skip
    ctrl = Recording()
    out = paper_output()
    suite = Sensors(link=False, estimator=estimator)
    wrapped = suite.wrap(ctrl, plant, out, q_start, initial=wrong)
    assert isinstance(wrapped, Observed)
    r = fjmanip.simulate("paper_two_link", wrapped, duration=2.0)
    first = ctrl.seen[0]
    name = "nicosia_tomei" if estimator == "nicosia-tomei" else "kalman"
    est = r.controller_log[f"{name}.z"]
    assert np.array_equal(first.q, est[0, :2])  # the estimate, not the encoder it lacks
    assert np.abs(first.q - r.q[0]).max() > 1e-3
    assert np.array_equal(first.qm, r.signal("qm")[0])  # the encoder it has, as read
    gap = np.abs(est[:, :2] - r.q[: len(est)])
    print(f"largest link-angle error {gap[0].max():.3g} rad at 0 s, {gap[-1].max():.3g} at 2 s")
    assert gap[-1].max() < 0.05 * gap[0].max()  # the estimate converges to the robot


def test_the_suite_starts_the_observer_where_it_is_told_through_simulate():
    """Sensors(initial=z) through the front door: the law's first link angles are z's
    prediction corrected once, not the robot's, and the estimate converges; the engines
    agree."""
    plant = paper_plant()
    q_start = fjmanip.paper_initial_configuration()
    wrong = np.concatenate((q_start + 0.01, plant.holding_motor_positions(q_start),
                            np.zeros(4)))  # fmt: skip
    suite = Sensors(link=False, initial=wrong)
    runs = {}
    for engine in ("python", "compiled") if fjmanip.native_available() else ("python",):
        ctrl = Recording() if engine == "python" else paper_controller("dsac")
        runs[engine] = fjmanip.simulate("paper_two_link", ctrl, duration=2.0, sensors=suite,
                                        engine=engine)  # fmt: skip
    r = runs["python"]
    est = r.controller_log["nicosia_tomei.z"]
    gap = np.abs(est[:, :2] - r.q[: len(est)])
    assert gap[0].max() > 1e-3  # it started off, where it was told
    assert gap[-1].max() < 0.05 * gap[0].max()  # and converged to the robot
    assert r.metadata["sensors"]["observer_initial"] == wrong.tolist()
    default = fjmanip.simulate("paper_two_link", paper_controller("dsac"), duration=0.05,
                               sensors=Sensors(link=False), engine="python")  # fmt: skip
    first = default.controller_log["nicosia_tomei.z"][0, :2]
    assert np.abs(first - default.q[0]).max() < 1e-9  # by default it starts right
    if "compiled" in runs:
        c = runs["compiled"]
        assert c.metadata["engine"] == "compiled"
        assert np.abs(c.controller_log["nicosia_tomei.z"] - est).max() < 1e-12


def test_an_observer_start_is_checked_against_the_suite_and_the_arm():
    wrong = np.zeros(8)
    with pytest.raises(ParameterError, match=r"sensors.initial.*state observer"):
        Sensors(initial=wrong)  # both encoders and tachometers: no observer to start
    with pytest.raises(ParameterError, match=r"sensors.initial.*4n finite"):
        Sensors(link=False, initial=np.zeros(7))
    with pytest.raises(ParameterError, match=r"sensors.initial.*2-joint arm: 8 numbers"):
        fjmanip.simulate("paper_two_link", paper_controller("dsac"), duration=0.01,
                         sensors=Sensors(link=False, initial=np.zeros(12)))  # fmt: skip


def test_a_torque_law_without_torque_sensors_gets_the_models_torque_of_what_it_sees():
    ctrl = Recording(measures_torque=True)
    r, _ = _run("link-encoders+motor-encoders+differences", ctrl=ctrl)
    plant = paper_plant()
    for k in (5, 100):
        seen = ctrl.seen[k]
        z = np.concatenate((seen.q, seen.qm, seen.dq, seen.dqm))
        assert np.allclose(seen.tau_j, plant.transmission_torques(z), rtol=1e-12, atol=1e-12)
    assert "model_torque.tau_j" in r.controller_log


@pytest.mark.parametrize(
    "text", ["link-encoders+motor-encoders+tachometers+kalman",
             "link-encoders+motor-encoders+differences+nicosia-tomei"],
)  # fmt: skip
def test_an_estimator_where_no_observer_runs_is_refused_not_ignored(text):
    with pytest.raises(ParameterError, match=r"--sensors.*no state observer runs"):
        Sensors.parse(text, "--sensors")
