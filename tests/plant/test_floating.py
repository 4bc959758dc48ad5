"""The free-floating plant: momentum, centre of mass, energy, SE(3) integration, J*, limits."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import fjmanip
from fjmanip.errors import DimensionError, ParameterError
from fjmanip.loop import build_loop, run_loop
from fjmanip.motor import LinearStiffness, MotorLayer, ViscousFriction
from fjmanip.paper import (
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_robot,
    paper_trajectory,
    plant_from_name,
)
from fjmanip.plant import FreeFloatingPlant, Spacecraft, parse_base, representative_spacecraft
from fjmanip.robot import load_robot
from fjmanip.steppers import LieRK4Stepper, make_stepper

COUPLINGS = ("none", "rotor_bodies")


def _paper_plant(coupling="none", spacecraft=None):
    p = plant_from_name("nominal", paper_robot())
    return FreeFloatingPlant(p.link, dataclasses.replace(p.motor, coupling=coupling), spacecraft)


def _ur5(coupling="none"):
    link = load_robot("ur5")
    motor = MotorLayer(rotor_inertia=np.full(6, 0.05), stiffness=LinearStiffness(np.full(6, 800.0)),
                       coupling=coupling)  # fmt: skip
    return FreeFloatingPlant(link, motor)


def _moving_state(plant, rng, base_twist=True):
    """A state with the joints and the base moving (non-zero total momentum)."""
    n = plant.n
    q = rng.uniform(-1, 1, n)
    z = plant.initial_state(
        q, rng.normal(size=n), q + 0.05 * rng.normal(size=n), rng.normal(size=n)
    )
    if base_twist:
        z[-6:] += rng.normal(size=6) * 0.3
    return z


def _run(plant, z, torque, seconds, substeps=1):
    st = LieRK4Stepper(plant, 1e-3, substeps)
    for k in range(round(seconds / 1e-3)):
        z = st.step(z, torque(k * 1e-3))
    return z


@pytest.mark.parametrize("coupling", COUPLINGS)
@pytest.mark.parametrize("forced", [False, True])
def test_momentum_conserved_and_centre_of_mass_drifts_with_it(coupling, forced, rng):
    """Over 10 s, unforced and under joint torques, the total momentum stays to 1e-9 of
    its size and the centre of mass moves with the constant linear momentum: no external
    force acts (RKMK4, h = 1 ms; its O(h⁴) error is shown by the next test)."""
    plant = _paper_plant(coupling)
    z0 = _moving_state(plant, rng)
    h0, c0 = plant.momentum(z0), plant.center_of_mass(z0)
    total_mass = sum(i.mass for i in plant.tree.model.inertias)

    def torque(t):
        return np.array([2.0 * np.sin(1.3 * t), -1.5 * np.cos(0.7 * t)]) if forced else np.zeros(2)

    z = _run(plant, z0, torque, 10.0)
    h = plant.momentum(z)
    assert np.linalg.norm(h - h0) <= 1e-9 * np.linalg.norm(h0)
    # centroidal linear momentum = M v_com: the centre of mass moves uniformly
    expected_com = c0 + 10.0 * h0[:3] / total_mass
    assert np.linalg.norm(plant.center_of_mass(z) - expected_com) <= 1e-9 * max(
        1.0, np.linalg.norm(c0)
    )
    quat = plant.base_pose(z)[3:]
    assert abs(np.linalg.norm(quat) - 1.0) < 1e-14


@pytest.mark.parametrize("coupling", COUPLINGS)
def test_energy_conserved_unforced_and_the_error_is_fourth_order(coupling, rng):
    plant = _paper_plant(coupling)
    z0 = _moving_state(plant, rng)
    e0 = plant.energy(z0)
    errs = []
    for substeps in (1, 2):
        z = _run(plant, z0, lambda t: np.zeros(2), 3.0, substeps)
        errs.append(abs(plant.energy(z) - e0) / e0)
    assert errs[0] < 1e-6
    assert errs[0] / errs[1] > 12.0  # halving h: about 2^4 for a fourth-order method


def test_zero_momentum_start_keeps_the_centre_of_mass_fixed():
    plant = _paper_plant()
    z0 = plant.initial_state(paper_initial_configuration(), dq0=[0.3, -0.2])
    assert np.abs(plant.momentum(z0)).max() < 1e-12
    c0 = plant.center_of_mass(z0)
    z = _run(plant, z0, lambda t: np.array([1.0, -0.5]), 5.0)
    assert np.linalg.norm(plant.center_of_mass(z) - c0) < 1e-9
    assert np.linalg.norm(plant.base_pose(z)[:3] - plant.base_pose(z0)[:3]) > 1e-3  # it moved


@pytest.mark.parametrize("make", [_paper_plant, _ur5], ids=["planar", "ur5"])
def test_generalized_jacobian_against_finite_differences(make, rng):
    """J* q̇ is the frame's inertial velocity under zero momentum: finite differences of
    the end-effector position along a short free motion from random zero-momentum states."""
    plant = make()
    n, fid = plant.n, plant.link.end_effector
    for _ in range(3):
        q, dq = rng.uniform(-1, 1, n), rng.normal(size=n)
        z = plant.initial_state(q, dq)
        qf, _ = plant.tree_state(z)
        _, _, Jstar = plant.generalized_jacobian(qf, fid)
        h = 1e-6
        zp = LieRK4Stepper(plant, h, 1).step(z, np.zeros(n))
        xp = plant.frame_placement(plant.tree_state(zp)[0], fid)[0]
        # a central difference: the step back is a step of the time-reversed motion
        zr = z.copy()
        zr[2 * n : 4 * n] *= -1
        zr[-6:] *= -1
        zm = LieRK4Stepper(plant, h, 1).step(zr, np.zeros(n))
        xm = plant.frame_placement(plant.tree_state(zm)[0], fid)[0]
        v = Jstar[:3] @ dq
        np.testing.assert_allclose((xp - xm) / (2 * h), v, rtol=0, atol=1e-6 * max(1, abs(v).max()))
        # the angular part against the end effector's rotation
        Rp = plant.frame_placement(plant.tree_state(zp)[0], fid)[1]
        Rm = plant.frame_placement(plant.tree_state(zm)[0], fid)[1]
        omega = pin.log3(Rp @ Rm.T) / (2 * h)
        w = Jstar[3:] @ dq
        np.testing.assert_allclose(omega, w, rtol=0, atol=1e-6 * max(1, abs(w).max()))


def test_heavier_base_approaches_the_fixed_base():
    """The paper's DSAC on a base of growing mass and inertia: the run tends to the
    fixed-base run (the difference in q shrinks about in proportion to 1 / mass)."""
    fixed = plant_from_name("nominal", paper_robot())
    base = representative_spacecraft(fixed.link)

    def run(plant):
        loop = build_loop(plant, paper_controller("dsac"), output=paper_output(),
                          trajectory=paper_trajectory(), ideal_model=paper_ideal_model(),
                          duration=3.0, q0=paper_initial_configuration())  # fmt: skip
        return run_loop(loop)

    ref = run(fixed)
    gaps = []
    for factor in (1.0, 10.0, 100.0):
        res = run(FreeFloatingPlant(fixed.link, fixed.motor, base.scaled(factor)))
        assert res.metadata["backend"] == "lie"  # compiled RKMK4 where built, else Python
        gaps.append(np.abs(res.q - ref.q).max())
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[1] / gaps[2] > 5.0 and gaps[2] < 1e-3


def test_generalized_inertia_is_that_of_zero_momentum_motion(rng):
    """½ q̇ᵀ H* q̇ is the kinetic energy of the whole tree when the base moves so that the
    momentum is zero (reduced model, rotors apart)."""
    plant = _paper_plant()
    q, dq = rng.uniform(-1, 1, 2), rng.normal(size=2)
    z = plant.initial_state(q, dq)
    H = plant.generalized_inertia(q)
    np.testing.assert_allclose(H, H.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(H) > 0)
    assert plant.kinetic_energy(z) == pytest.approx(0.5 * dq @ H @ dq, rel=1e-12)
    # lighter than the fixed-base inertia: the base gives way
    assert np.all(np.linalg.eigvalsh(plant.link.mass_matrix(q) - H) > -1e-12)


def test_states_results_and_save_load(tmp_path):
    res = fjmanip.simulate("paper_two_link", paper_controller("dsac"), duration=0.5,
                           base="free-floating")  # fmt: skip
    assert res.metadata["plant"]["base"] == "free-floating"
    assert res.signal("base_pose").shape == (500, 7) and res.signal("base_twist").shape == (500, 6)
    assert res.components("base_twist")[3:] == ["wx", "wy", "wz"]
    again = fjmanip.SimulationResult.load(res.save(tmp_path / "r.npz"))
    np.testing.assert_array_equal(again.signal("base_pose"), res.signal("base_pose"))
    assert res.metadata["engine"] == "compiled" or "not built" in res.metadata["engine_reason"]


def test_bad_input():
    p = plant_from_name("nominal", paper_robot())
    with pytest.raises(ParameterError, match="constant S"):
        FreeFloatingPlant(p.link, dataclasses.replace(p.motor, coupling="constant"))
    with pytest.raises(ParameterError, match="gravity=False"):
        FreeFloatingPlant(load_robot("ur5", gravity=True), _ur5().motor)
    with pytest.raises(ParameterError, match="mass"):
        Spacecraft(-1.0, np.eye(3))
    with pytest.raises(ParameterError, match="principal moment"):
        Spacecraft(1.0, np.diag([1.0, 1.0, 5.0]))
    with pytest.raises(ParameterError, match="rotation"):
        Spacecraft(1.0, np.eye(3), mounting_rotation=2 * np.eye(3))
    with pytest.raises(ParameterError, match="free-floating:MASS"):
        parse_base("free-floating:heavy", p.link)
    with pytest.raises(ParameterError):
        parse_base("floating", p.link)
    plant = _paper_plant()
    with pytest.raises(ParameterError, match="quaternion"):
        bad = plant.initial_state([0.1, 0.2])
        bad[-7:-6] = 3.0
        plant.check_state(bad)
    with pytest.raises(DimensionError, match="LieRK4Stepper"):
        plant.rhs(np.zeros(plant.state_size), np.zeros(2))
    with pytest.raises(ParameterError, match="Lie-group"):
        make_stepper(plant, 1e-3, 1, "numpy")
    with pytest.raises(ParameterError, match="free-floating"):
        LieRK4Stepper(p, 1e-3, 1)
    assert parse_base("fixed", p.link) is None
    assert parse_base("free-floating:300", p.link).mass == 300.0


def test_friction_and_rotor_bodies_on_a_spatial_arm_lose_energy_keep_momentum(rng):
    link = load_robot("ur5")
    motor = MotorLayer(
        rotor_inertia=np.full(6, 0.05), stiffness=LinearStiffness(np.full(6, 800.0)),
        friction=ViscousFriction(np.full(6, 0.5)), coupling="rotor_bodies",
    )  # fmt: skip
    plant = FreeFloatingPlant(link, motor)
    z0 = _moving_state(plant, rng)
    z = _run(plant, z0, lambda t: np.zeros(6), 1.0)
    assert plant.energy(z) < plant.energy(z0)
    h0 = plant.momentum(z0)
    assert np.linalg.norm(plant.momentum(z) - h0) <= 1e-9 * np.linalg.norm(h0)
