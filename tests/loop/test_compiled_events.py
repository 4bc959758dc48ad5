"""Off-nominal events on the compiled engine: the Python engine's run, event by event."""

from __future__ import annotations

import numpy as np
import pytest
from engine_agreement import same_run

import fjmanip
from fjmanip.loop import build_loop, run_loop
from fjmanip.loop.compiled import compiled_unsupported_reason
from fjmanip.loop.compiled_events import plant_event_samples
from fjmanip.loop.events import (
    ComputationDelay,
    EncoderQuantization,
    Event,
    MeasurementDelay,
    MeasurementNoise,
    PayloadCapture,
    StiffnessChange,
    TorqueSaturation,
)
from fjmanip.paper import (
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_trajectory,
)
from fjmanip.paper.compare import SCENARIOS, design_controllers
from fjmanip.steppers import native_available

pytestmark = pytest.mark.skipif(not native_available(), reason="compiled extension not built")


def _loop(events, law=None, scenario="nominal", duration=0.4, **kw):
    plant = SCENARIOS[scenario].build_plant() if isinstance(scenario, str) else scenario
    ctrl = paper_controller("dsac") if law is None else law()
    return build_loop(
        plant, ctrl, output=paper_output(), trajectory=paper_trajectory(),
        ideal_model=paper_ideal_model(), duration=duration, q0=paper_initial_configuration(),
        events=list(events), **kw,
    )  # fmt: skip


def _both(make):
    a, b = run_loop(make(), "python"), run_loop(make(), "compiled")
    assert a.metadata["engine"] == "python" and b.metadata["engine"] == "compiled"
    return a, b


def _same(a, b, tol=1e-12, tol_torque=1e-9):
    """The same run on both engines (:func:`engine_agreement.same_run`), with the same
    events and event log."""
    same_run(a, b, tol, tol_torque)
    assert a.metadata.get("event_log") == b.metadata.get("event_log")
    assert a.metadata["events"] == b.metadata["events"]


EVENTS = {
    "payload": [PayloadCapture(time=0.2, mass=2.0, offset=[0.1, 0.0, 0.0])],
    "stiffness_step": [StiffnessChange(time=0.1, factor=0.4, joints=[1])],
    "stiffness_ramp": [StiffnessChange(time=0.1, factor=0.5, ramp=0.1)],
    "saturation": [TorqueSaturation(limit=[20.0, 10.0], time=0.05)],
    "noise": [MeasurementNoise(std_q=1e-3, std_dq=1e-2, seed=7, time=0.1)],
    "noise_angles": [MeasurementNoise(std_q=1e-3, seed=3)],
    "noise_rates": [MeasurementNoise(std_dq=1e-2, seed=4, time=0.05)],
    "quantization": [EncoderQuantization(resolution=1e-3, time=0.1)],
    "reading_delay": [MeasurementDelay(samples=3, time=0.05)],
    "computation_delay": [ComputationDelay(samples=2, time=0.05)],
    "everything": [
        MeasurementNoise(std_q=1e-4, std_dq=1e-3, seed=1),
        MeasurementNoise(std_q=2e-4, seed=2, time=0.1),
        EncoderQuantization(resolution=2 * np.pi / 2**14, time=0.05),
        MeasurementDelay(samples=1, time=0.15),
        StiffnessChange(time=0.1, factor=0.6, ramp=0.05),
        PayloadCapture(time=0.25, mass=1.0),
        ComputationDelay(samples=1, time=0.2),
        TorqueSaturation(limit=40.0),
        TorqueSaturation(limit=[30.0, 60.0], time=0.3),
    ],
}


@pytest.mark.parametrize("name", list(EVENTS))
def test_each_event_runs_compiled_as_on_the_python_engine(name):
    loop = _loop(EVENTS[name])
    assert compiled_unsupported_reason(loop) is None
    a, b = _both(lambda: _loop(EVENTS[name]))
    _same(a, b)
    auto = run_loop(_loop(EVENTS[name]))
    assert auto.metadata["engine"] == "compiled"


def test_events_act_on_what_they_should_in_the_compiled_run():
    """Not only agreement: the compiled run's events do what they say."""
    free = run_loop(_loop([]))
    sat = run_loop(_loop([TorqueSaturation(limit=[20.0, 10.0])]))
    assert sat.metadata["engine"] == "compiled"
    assert np.abs(free.tau[0]).min() > 20.0  # DSAC's first torque: the limits bind
    np.testing.assert_array_equal(sat.tau[0], [np.sign(free.tau[0, 0]) * 20.0,
                                               np.sign(free.tau[0, 1]) * 10.0])  # fmt: skip
    assert np.all(np.abs(sat.tau[:, 0]) <= 20.0) and np.all(np.abs(sat.tau[:, 1]) <= 10.0)
    late = run_loop(_loop(EVENTS["computation_delay"]))
    np.testing.assert_array_equal(late.tau[:50], free.tau[:50])
    np.testing.assert_array_equal(late.tau[50:52], 0.0)  # two calls of nothing, then τ(50)
    assert np.abs(late.tau[52] - free.tau[50]).max() == 0.0
    noisy = run_loop(_loop(EVENTS["noise"]))
    np.testing.assert_array_equal(noisy.q[:101], free.q[:101])  # the true state is logged
    assert np.abs(noisy.tau[100:] - free.tau[100:]).max() > 0


def test_plant_events_change_the_plant_where_the_python_engine_does():
    loop = _loop(EVENTS["stiffness_ramp"], duration=0.3)
    k = plant_event_samples(loop)
    assert k[0] == 100 and k[-1] in (200, 201) and np.all(np.diff(k) == 1)
    r = run_loop(loop)
    logged = [e for e in r.metadata["event_log"] if e["event"] == "StiffnessChange"]
    assert len(logged) == len(k) and logged[-1]["factors"] == [0.5, 0.5]
    capture = _loop([PayloadCapture(time=0.2004, mass=1.0)])
    assert plant_event_samples(capture).tolist() == [201]  # the first sample at or after


@pytest.mark.parametrize(
    "law", ["torque_pbc", "torque_impedance", "feedback_linearization", "dmsac_manifold"]
)
def test_the_other_built_in_laws_under_plant_and_actuator_events(law):
    events = [StiffnessChange(time=0.1, factor=0.5, ramp=0.05), PayloadCapture(time=0.2, mass=2.0),
              TorqueSaturation(limit=50.0), ComputationDelay(time=0.25)]  # fmt: skip
    make = design_controllers(duration=1.0)[law]
    a, b = _both(lambda: _loop(events, make))
    _same(a, b, tol=1e-9, tol_torque=1e-6)  # feedback linearisation's gains: as test_compiled
    if "joint_torque_measured" in a.signals:  # the readings by the plant in effect
        ja, jb = a.signal("joint_torque_measured"), b.signal("joint_torque_measured")
        assert np.array_equal(np.isnan(ja), np.isnan(jb))
        assert np.nanmax(np.abs(ja - jb)) <= 1e-9 * np.nanmax(np.abs(ja))


@pytest.mark.parametrize(
    "law", ["feedback_linearization", "dynamic_feedback_linearization", "motor_pd", "model_based"]
)
def test_laws_that_read_no_torque_under_measurement_events(law):
    events = [MeasurementNoise(std_q=1e-5, std_dq=1e-4, seed=5), EncoderQuantization(1e-5)]
    make = design_controllers(duration=1.0)[law]
    a, b = _both(lambda: _loop(events, make))
    _same(a, b, tol=1e-9, tol_torque=1e-6)


@pytest.mark.parametrize("law", ["torque_pbc", "torque_impedance"])
def test_torque_reading_laws_under_events_that_leave_the_torque_reading_alone(law):
    """Angle noise and encoder counts do not touch the torque sensors: still compiled."""
    events = [MeasurementNoise(std_q=1e-5, std_dq=1e-4, seed=6), EncoderQuantization(1e-5)]
    make = design_controllers(duration=1.0)[law]
    assert compiled_unsupported_reason(_loop(events, make)) is None
    a, b = _both(lambda: _loop(events, make))
    _same(a, b)
    ja, jb = a.signal("joint_torque_measured"), b.signal("joint_torque_measured")
    assert np.nanmax(np.abs(ja - jb)) <= 1e-9 * np.nanmax(np.abs(ja))


def test_a_geared_drive_with_internal_states_under_quantisation_and_noise():
    """The motor encoder counts motor radians through the gear ratio; LuGre's internal
    state rides in the state without being measured."""
    events = [EncoderQuantization(resolution=1e-3), MeasurementNoise(std_q=1e-5, seed=9)]
    geared = SCENARIOS["manutec"].build_plant()
    assert np.any(np.asarray(geared.motor.gear_ratio) != 1.0)
    _same(*_both(lambda: _loop(events, scenario=geared, sensors="motor")))
    lugre = SCENARIOS["lugre"].build_plant()
    assert lugre.internal_size > 0
    _same(*_both(lambda: _loop(events, scenario=lugre)))


def test_observers_behind_measurement_events():
    sensors = fjmanip.observers.Sensors.parse("motor-encoders")
    events = [MeasurementNoise(std_q=1e-5, seed=11), EncoderQuantization(resolution=1e-4),
              TorqueSaturation(limit=60.0), ComputationDelay(time=0.2)]  # fmt: skip

    def make():
        return sensors.wrap(paper_controller("dsac"), SCENARIOS["nominal"].build_plant(),
                            paper_output(), paper_initial_configuration())  # fmt: skip

    loop = _loop(events, make)
    assert compiled_unsupported_reason(loop) is None
    _same(*_both(lambda: _loop(events, make)))


def test_what_stays_on_the_python_engine_says_why():
    class Kick(Event):
        kind = "actuator"

    assert "not built in" in compiled_unsupported_reason(_loop([Kick(time=0.1)]))
    pbc = design_controllers(duration=1.0)["torque_pbc"]
    reason = compiled_unsupported_reason(_loop([MeasurementNoise(std_tau=0.1)], pbc))
    assert "joint-torque reading" in reason
    r = run_loop(_loop([MeasurementNoise(std_tau=0.1)], pbc, duration=0.05))
    assert r.metadata["engine"] == "python" and "joint-torque" in r.metadata["engine_reason"]
    wrong = _loop([TorqueSaturation(limit=[1.0, 2.0, 3.0])])
    assert "3 values on 2 joints" in compiled_unsupported_reason(wrong)


def test_a_run_that_diverges_after_an_event_keeps_the_same_partial_result():
    """A 30-sample computation delay destabilises DSAC: both engines stop at the same
    sample and name the same quantity, with the event log up to there."""
    events = [StiffnessChange(time=0.05, factor=0.5), ComputationDelay(samples=30, time=0.05)]
    out = []
    for engine in ("python", "compiled"):
        with pytest.raises(fjmanip.SimulationDiverged) as exc:
            run_loop(_loop(events, duration=3.0, divergence_limit=1e3), engine)
        out.append(exc.value)
    a, b = out
    assert a.time == b.time and a.quantity == b.quantity and a.time < 3.0
    assert len(a.result) == len(b.result) and a.result.metadata["event_log"]
    _same(a.result, b.result, tol=1e-9, tol_torque=1e-6)
