"""Numerically safe integration by default: RK4 sub-steps from the fastest plant mode."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip.analysis import boundary_layer
from fjmanip.errors import SamplingWarning, SimulationDiverged
from fjmanip.paper import paper_controller, paper_initial_configuration, paper_plant


@pytest.fixture(scope="module")
def xarm7():
    """xarm7 with stiff joints on light rotors: an elastic mode near 3.8 krad/s."""
    link = fjmanip.load_robot("xarm7")
    motor = fjmanip.MotorLayer(
        [0.1] * 7, fjmanip.LinearStiffness([2000.0] * 7), coupling="rotor_bodies"
    )
    return fjmanip.FlexibleJointPlant(link, motor)


def _free(plant, substeps, duration=0.5):
    q0 = np.full(7, 0.2)
    return fjmanip.simulate(
        plant, lambda t, m: np.zeros(7), output=fjmanip.JointSpaceOutput(),
        trajectory=fjmanip.PolylineTrajectory([q0, q0 + 0.1], durations=[duration]),
        ideal_model=fjmanip.IdealModel.second_order(7, 5.0, 1.0, 1.0), duration=duration,
        q0=q0, qm0=q0 + 0.01, substeps=substeps,
    )  # fmt: skip


def test_auto_substeps_keep_the_xarm7_plant_stable_at_1khz(xarm7):
    with pytest.raises(SimulationDiverged) as ei:
        _free(xarm7, 1)
    assert ei.value.time < 0.1  # one RK4 step per 1 ms sample is beyond RK4's stability
    with pytest.warns(SamplingWarning, match=r"beyond pi/dt = 3142 rad/s"):
        r = _free(xarm7, "auto")
    rule = r.metadata["substeps_rule"]
    assert r.metadata["substeps"] >= 4 and rule["fastest_mode_rad_s"] > np.pi / 1e-3
    assert rule["h_times_lambda"] <= 1.0
    assert r.status == "ok" and np.abs(r.qm - r.q).max() < 0.05  # bounded oscillation


def test_a_steep_friction_at_rest_is_resolved_without_a_resonance_warning(recwarn):
    """A friction's slope at rest (F_c / v_ε) is a fast decay: sub-steps, no warning."""
    from fjmanip.plant.linearization import fastest_mode, fastest_oscillation

    motor = fjmanip.paper.paper_motor_layer("nominal").replace(
        friction=fjmanip.motor.CoulombViscousFriction(2.0, 2.0, 0.1, 0.1, 1e-5)
    )
    plant = fjmanip.FlexibleJointPlant(fjmanip.paper.paper_robot(), motor)
    q0 = paper_initial_configuration()
    z0 = np.concatenate([q0, q0, np.zeros(4)])
    assert fastest_mode(plant, z0) > 10 * np.pi / 1e-3  # the slope: 2e5 N m s/rad
    assert fastest_oscillation(plant, z0) < np.pi / 1e-3  # the springs' modes
    r = fjmanip.simulate("paper_two_link", paper_controller("dsac"), plant=plant,
                         duration=0.2, q0=q0)  # fmt: skip
    assert r.status == "ok" and r.metadata["substeps"] > 10
    assert r.metadata["substeps_rule"]["h_times_lambda"] <= 1.0
    assert not [w for w in recwarn if issubclass(w.category, SamplingWarning)]


def test_the_paper_cases_keep_one_substep(recwarn):
    for plant in ("nominal", "soft", "nonlinear"):
        r = fjmanip.simulate("paper_two_link", paper_controller("dsac"), plant=plant,
                             duration=0.01, q0=paper_initial_configuration())  # fmt: skip
        assert r.metadata["substeps"] == 1
        assert r.metadata["substeps_rule"]["fastest_mode_rad_s"] < 200.0
    assert not [w for w in recwarn if issubclass(w.category, SamplingWarning)]


def test_the_boundary_layer_check_accounts_for_sampling():
    """A K_v stable in continuous time but not when applied at 1 kHz: flagged, and it diverges."""
    q = paper_initial_configuration()
    plant = paper_plant("nominal")
    bl = boundary_layer(plant, q, 5000.0, omega_slow=10.0, dt=1e-3)
    assert bl.continuous_stable and not bl.sampled_stable and not bl.stable
    assert bl.sampled_spectral_radius > 1 and bl.fastest_mode > 1000
    ok = boundary_layer(plant, q, 35.0, omega_slow=10.0, dt=1e-3)
    assert ok.stable and ok.sampled_spectral_radius < 1
    ctrl = fjmanip.DMSAC(fjmanip.DMSACGains(15.0, 35.0, 0.03, 5000.0), 1e-3)
    with pytest.raises(SimulationDiverged):
        fjmanip.simulate("paper_two_link", ctrl, duration=1.0, q0=q)
    fjmanip.simulate("paper_two_link", paper_controller("dmsac"), duration=1.0, q0=q)
