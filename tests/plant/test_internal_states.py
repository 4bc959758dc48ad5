"""Internal states of the drive (LuGre bristles, hysteresis): layout, energy, stepping."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip.loop.closed_loop import auto_substeps
from fjmanip.loop.divergence import DivergenceCheck
from fjmanip.motor import DahlHysteresis, LinearStiffness, LuGreFriction, MotorLayer
from fjmanip.plant import FreeFloatingPlant
from fjmanip.robot.chain import planar_chain_urdf
from fjmanip.steppers import LieRK4Stepper, RK4Stepper, rk4_steps


def _drive(n, sides=("friction", "motor_friction", "hysteresis"), coupling="none"):
    lugre = LuGreFriction(200.0, 2.0, 0.05, 0.2, 0.3, 0.1)
    extra = {
        "friction": lugre,
        "motor_friction": LuGreFriction(150.0, 1.0, 0.02, 0.1, 0.15, 0.2),
        "hysteresis": DahlHysteresis(np.full(n, 80.0), np.full(n, 0.4)),
    }
    return MotorLayer(np.linspace(0.03, 0.06, n), LinearStiffness(np.linspace(400.0, 600.0, n)),
                      coupling=coupling, **{k: extra[k] for k in sides})  # fmt: skip


def test_the_internal_states_follow_the_joint_part_and_are_named():
    link = fjmanip.load_robot("planar_three_link")
    plant = fjmanip.FlexibleJointPlant(link, _drive(3))
    assert plant.internal_size == 9 and plant.state_size == 21
    parts = plant.state_parts
    assert list(parts) == ["q", "qm", "dq", "dqm", "friction_bristle", "motor_friction_bristle",
                           "hysteresis_torque"]  # fmt: skip
    assert parts["friction_bristle"] == slice(12, 15)
    z = plant.initial_state([0.1, 0.2, 0.3])
    assert z.shape == (21,) and not np.any(plant.internal_states(z))
    free = FreeFloatingPlant(fjmanip.load_robot("ur5"), _drive(6, ("hysteresis",)))
    fp = free.state_parts
    assert fp["base_pose"] == slice(24, 31) and fp["base_twist"] == slice(31, 37)
    assert fp["hysteresis_torque"] == slice(37, 43) and free.state_size == 43


def _simpson(p, h):
    return h / 3 * (p[0] + p[-1] + 4 * p[1:-1:2].sum() + 2 * p[2:-1:2].sum())


@pytest.mark.parametrize("coupling", ["none", "constant", "rotor_bodies"])
def test_the_energy_lost_is_the_integral_of_the_dissipation_with_bristles_and_hysteresis(
    coupling,
):
    """E(0) − E(T) = ∫ dissipation, with the states' stored energy in E (unforced)."""
    link = fjmanip.load_robot("planar_three_link")
    plant = fjmanip.FlexibleJointPlant(link, _drive(3, coupling=coupling))
    x = plant.initial_state(
        [0.1, -0.3, 0.2], [0.6, -0.4, 0.3], [0.13, -0.33, 0.22], [0.0, 0.2, -0.1]
    )
    h, steps = 1e-4, 4000
    e0, power = plant.energy(x), [plant.dissipation(x)]
    for _ in range(steps):
        x = rk4_steps(plant.rhs, x, np.zeros(3), h, 1)
        power.append(plant.dissipation(x))
    assert np.any(plant.internal_states(x) != 0)
    lost = _simpson(np.array(power), h)
    assert e0 - plant.energy(x) > 0.05 * e0
    assert abs((e0 - plant.energy(x)) - lost) < 1e-6 * e0


def test_a_free_base_integrates_the_internal_states_and_keeps_its_momentum(rng):
    plant = FreeFloatingPlant(fjmanip.load_robot("ur5"), _drive(6))
    n = plant.n
    q = rng.uniform(-1, 1, n)
    z = plant.initial_state(q, rng.normal(size=n), q + 0.03 * rng.normal(size=n),
                            rng.normal(size=n))  # fmt: skip
    h0, e0 = plant.momentum(z), plant.energy(z)
    st, power = LieRK4Stepper(plant, 1e-3, 10), [plant.dissipation(z)]
    for _ in range(300):
        z = st.step(z, np.zeros(n))
        power.append(plant.dissipation(z))
    assert np.any(plant.internal_states(z) != 0)
    assert np.abs(plant.momentum(z)).max() <= 1e-9 * max(1.0, np.abs(h0).max())
    lost = _simpson(np.array(power), 1e-3)  # the energy balance, 1 ms Simpson on 10 substeps
    assert abs((e0 - plant.energy(z)) - lost) < 2e-4 * e0


def _one_joint(tmp_path, motor):
    path = tmp_path / "one.urdf"
    path.write_text(planar_chain_urdf([0.4], [1.0], name="one"))
    return fjmanip.FlexibleJointPlant(fjmanip.load_robot(str(path)), motor)


@pytest.mark.filterwarnings("ignore::fjmanip.errors.SamplingWarning")  # the bristles are fast
def test_lugre_on_the_link_sticks_then_breaks_away_at_the_static_level(tmp_path):
    """A slowly rising motor torque: the link stays put until the spring carries F_s."""
    fs = 0.5
    motor = MotorLayer([0.01], LinearStiffness([50.0]),
                       friction=LuGreFriction(3000.0, 10.0, 0.01, 0.3, fs, 0.02))  # fmt: skip
    plant = _one_joint(tmp_path, motor)
    dt, rate = 1e-3, 0.2  # N m/s
    z = plant.initial_state([0.0])
    substeps, _ = auto_substeps(plant, z, dt)
    st = RK4Stepper(plant, dt, substeps)
    for k in range(round(4.0 / dt)):
        z = st.step(z, np.array([rate * k * dt]))
        if abs(z[2]) > 0.02:  # the link slides (faster than v_s)
            break
    breakaway = rate * k * dt
    assert 0.95 * fs < breakaway < 1.1 * fs, breakaway


def test_auto_substeps_resolve_the_bristles(tmp_path):
    soft = MotorLayer([0.01], LinearStiffness([50.0]))
    stiff = soft.replace(friction=LuGreFriction(5e4, 50.0, 0.01, 0.3, 0.5, 0.02))
    z = np.zeros(5)
    n_soft, _ = auto_substeps(_one_joint(tmp_path, soft), z[:4], 1e-3)
    import warnings

    with warnings.catch_warnings():  # the bristles' rate is a decay, not a resonance:
        warnings.simplefilter("error", fjmanip.errors.SamplingWarning)  # no control-rate warning
        n_stiff, info = auto_substeps(_one_joint(tmp_path, stiff), z, 1e-3)
    assert n_stiff > 10 * n_soft  # the bristle rate σ0 |v| / g at 1 rad/s is 1e5 1/s
    assert info["h_times_lambda"] <= 1.0
    assert info["fastest_oscillation_rad_s"] < info["nyquist_rad_s"] < info["fastest_mode_rad_s"]


def test_a_run_logs_saves_and_loads_the_internal_states_on_both_engines(tmp_path):
    from fjmanip.paper import paper_controller, paper_motor_layer

    motor = paper_motor_layer("nominal").replace(
        friction=LuGreFriction(100.0, 1.0, 0.05, 0.05, 0.08, 0.05),
        hysteresis=DahlHysteresis([50.0, 50.0], [0.2, 0.2]),
    )
    plant = fjmanip.FlexibleJointPlant(fjmanip.paper.paper_robot(), motor)
    res = fjmanip.simulate("paper_two_link", paper_controller("dsac"), plant=plant, duration=1.0)
    py = fjmanip.simulate("paper_two_link", paper_controller("dsac"), plant=plant, duration=1.0,
                          engine="python")  # fmt: skip
    if fjmanip.steppers.native.native_available():
        assert res.metadata["engine"] == "compiled"
    assert np.abs(res.states() - py.states()).max() < 1e-9
    assert res.signal("friction_bristle").shape == (len(res), 2)
    assert np.any(res.signal("hysteresis_torque") != 0)
    assert res.states().shape == (len(res), plant.state_size)
    path = tmp_path / "run.h5"
    res.save(path)
    back = fjmanip.SimulationResult.load(path)
    assert np.array_equal(back.states(), res.states())
    assert back.units("friction_bristle") == ["rad", "rad"]
    assert back.units("hysteresis_torque") == ["N·m", "N·m"]
    # the torque the transmissions carry: the spring and the hysteresis
    k = np.asarray(motor.stiffness.k)
    expect = (res.signal("qm") - res.signal("q")) * k + res.signal("hysteresis_torque")
    assert np.allclose(res.signal("joint_torque"), expect, rtol=1e-12, atol=1e-12)


def test_a_diverging_internal_state_is_named():
    link = fjmanip.load_robot("planar_three_link")
    plant = fjmanip.FlexibleJointPlant(link, _drive(3, ("hysteresis",)))
    check = DivergenceCheck(1e6, 3, plant.state_parts)
    z = plant.initial_state([0.0, 0.0, 0.0])
    z[plant.state_parts["hysteresis_torque"].start + 1] = np.inf
    bad = check(3, 0.003, 1e-3, np.zeros(3), z)
    assert bad is not None and bad.quantity == "hysteresis_torque[1]"
