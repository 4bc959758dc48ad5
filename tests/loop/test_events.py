"""Off-nominal events: each acts at its time and not before, and composes with the others."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip import (
    ComputationDelay,
    EncoderQuantization,
    MeasurementNoise,
    PayloadCapture,
    StiffnessChange,
    TorqueSaturation,
)
from fjmanip.errors import ParameterError
from fjmanip.paper import paper_controller, paper_initial_configuration, paper_plant

Q0 = paper_initial_configuration()


def _run(events=(), ctrl="dsac", duration=0.4, **kw):
    return fjmanip.simulate(
        "paper_two_link", paper_controller(ctrl), duration=duration, q0=Q0, events=events, **kw
    )


@pytest.fixture(scope="module")
def nominal():
    """The run without events, on the engine the runs with events take (the compiled one
    where it is built; :mod:`test_compiled_events` checks the engines agree on each)."""
    return _run()


def _split(a, b, t_event):
    """Rows before the event are identical; some row after differs."""
    k = round(t_event / 1e-3)
    np.testing.assert_array_equal(a.q[: k + 1], b.q[: k + 1])  # the state at t_event too
    assert np.abs(a.q[k + 2 :] - b.q[k + 2 :]).max() > 0


def test_payload_capture_changes_the_link_model_at_its_time(nominal):
    r = _run([PayloadCapture(time=0.2, mass=2.0, offset=[0.1, 0.0, 0.0])])
    _split(nominal, r, 0.2)
    assert r.metadata["event_log"] == [
        {"t": pytest.approx(0.2), "event": "PayloadCapture", "mass": 2.0}
    ]
    assert r.metadata["events"][0]["type"] == "PayloadCapture"


def test_soft_capture_adds_exactly_the_payloads_kinetic_energy(rng):
    plant = paper_plant("nominal")
    ev = PayloadCapture(
        time=0.0, mass=3.0, inertia=np.diag([0.1, 0.2, 0.3]), offset=[0.2, 0.1, 0.0]
    )
    after = ev.apply(plant)
    assert after.link is not plant.link
    assert after.link.model.nbodies == plant.link.model.nbodies + 1  # the payload body
    import pinocchio as pin

    for _ in range(5):
        q, dq = rng.normal(size=2), rng.normal(size=2)
        z = plant.initial_state(q, dq, q + 0.01, dq)
        # the payload's own kinetic energy, from its frame's spatial velocity (Pinocchio)
        link = plant.link
        model, data = link.model, link.model.createData()
        pin.forwardKinematics(model, data, q, dq)
        frame = model.frames[link.frame_id(link.end_effector)]
        place = frame.placement * pin.SE3(np.eye(3), np.array([0.2, 0.1, 0.0]))
        v = place.actInv(data.v[frame.parentJoint])  # body velocity at the payload's COM
        ke = (
            0.5 * 3.0 * v.linear @ v.linear + 0.5 * v.angular @ np.diag([0.1, 0.2, 0.3]) @ v.angular
        )
        assert after.energy(z) - plant.energy(z) == pytest.approx(ke, rel=1e-10, abs=1e-12)


def test_stiffness_degradation_scales_the_spring_torque_as_specified(nominal):
    ev = StiffnessChange(time=0.1, factor=0.4, joints=[1])
    r = _run([ev])
    _split(nominal, r, 0.1)
    assert r.metadata["event_log"][0]["factors"] == [1.0, 0.4]
    # the plant in effect after the event: joint 2's spring torque is 0.4 of the nominal
    from fjmanip.loop import EventRunner

    runner = EventRunner([ev], 2, 1e-3)
    base = paper_plant("nominal")
    assert runner.plant_at(0, 0.0, base) is None and runner.plant_at(99, 0.099, base) is None
    after = runner.plant_at(100, 0.1, base)
    d = np.array([0.02, -0.03])
    np.testing.assert_allclose(after.motor.stiffness.torque(d), [500 * 0.02, 0.4 * 500 * -0.03])


def test_a_stiffness_ramp_goes_linearly_from_one_to_the_factor():
    ev = StiffnessChange(time=0.1, factor=0.5, ramp=0.1)
    assert ev.factors(2, 0.05).tolist() == [1.0, 1.0]
    np.testing.assert_allclose(ev.factors(2, 0.15), [0.75, 0.75])
    np.testing.assert_allclose(ev.factors(2, 0.3), [0.5, 0.5])
    r = _run([ev], duration=0.3)
    logged = [e for e in r.metadata["event_log"] if e["event"] == "StiffnessChange"]
    assert logged[0]["t"] == pytest.approx(0.1) and logged[-1]["factors"] == [0.5, 0.5]
    assert 100 <= len(logged) <= 102  # one update per sample of the ramp


def test_torque_saturation(nominal):
    r = _run([TorqueSaturation(limit=[20.0, 10.0], time=0.05)])
    assert np.abs(nominal.tau[0]).max() > 50  # DSAC's initial peak
    np.testing.assert_array_equal(r.tau[:50], nominal.tau[:50])
    assert np.all(np.abs(r.tau[50:, 0]) <= 20.0) and np.all(np.abs(r.tau[50:, 1]) <= 10.0)


def test_noise_is_seeded_and_reproducible(nominal):
    ev = MeasurementNoise(std_q=1e-3, std_dq=1e-2, seed=7, time=0.1)
    a, b = _run([ev]), _run([ev])
    np.testing.assert_array_equal(a.q, b.q)
    _split(nominal, a, 0.1)
    c = _run([MeasurementNoise(std_q=1e-3, std_dq=1e-2, seed=8, time=0.1)])
    assert np.abs(c.q - a.q).max() > 0
    # the logs keep the true state: the noise is only what the controller sees
    np.testing.assert_array_equal(a.x[:100], nominal.x[:100])


def test_quantisation_rounds_what_the_controller_sees(nominal):
    coarse = EncoderQuantization(resolution=1e-2, time=0.1)
    r = _run([coarse])
    _split(nominal, r, 0.1)


def test_a_one_sample_delay_applies_the_previous_torque(nominal):
    r = _run([ComputationDelay(samples=1)])
    np.testing.assert_array_equal(r.tau[0], [0.0, 0.0])
    # the first applied torque is the one computed at t = 0 on the same state
    np.testing.assert_array_equal(r.tau[1], nominal.tau[0])


def test_events_compose_and_refuse_bad_parameters(nominal):
    r = _run([TorqueSaturation(limit=60.0), PayloadCapture(time=0.1, mass=1.0), ComputationDelay()])
    assert r.status == "ok" and len(r.metadata["events"]) == 3
    with pytest.raises(ParameterError, match="mass"):
        PayloadCapture(time=0.1, mass=-1.0)
    with pytest.raises(ParameterError, match="factor"):
        StiffnessChange(time=0.1, factor=0.0)
    with pytest.raises(ParameterError, match="time"):
        TorqueSaturation(limit=1.0, time=-1.0)
    with pytest.raises(ParameterError, match="events"):
        _run(["not an event"])


def test_a_capture_needs_no_scalable_spring():
    """A user's spring without ``scaled`` still takes a payload (only degradation scales)."""
    from fjmanip.loop import EventRunner

    base = paper_plant("nominal")

    class Plain(fjmanip.LinearStiffness):
        def scaled(self, factors):  # a model that cannot be scaled
            raise AssertionError("not asked for")

    plant = fjmanip.FlexibleJointPlant(
        base.link, base.motor.replace(stiffness=Plain([500.0, 500.0]))
    )
    runner = EventRunner([PayloadCapture(time=0.0, mass=1.0)], 2, 1e-3)
    after = runner.plant_at(0, 0.0, plant)
    assert after is not None and after.link.model.nbodies == plant.link.model.nbodies + 1
    assert runner.plant_at(1, 1e-3, after) is None
