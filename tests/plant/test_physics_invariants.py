"""Physics invariants: skew symmetry, energy, the rigid limit, coupled-model consistency."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip import (
    FlexibleJointPlant,
    LinearStiffness,
    MotorLayer,
    NoFriction,
    TanhFriction,
)
from fjmanip.paper import paper_motor_layer
from fjmanip.steppers import rk4_steps


def _mdot_fd(link, q, dq, h=1e-6):
    return (link.mass_matrix(q + h * dq) - link.mass_matrix(q - h * dq)) / (2 * h)


@pytest.mark.parametrize("robot", ["paper_robot", "ur5", "panda"])
def test_mdot_minus_2c_is_skew_symmetric(robot, request, rng):
    link = request.getfixturevalue(robot)
    worst = 0.0
    for _ in range(20):
        q = rng.uniform(-2, 2, link.n)
        dq = rng.uniform(-2, 2, link.n)
        N = _mdot_fd(link, q, dq) - 2 * link.coriolis_matrix(q, dq)
        worst = max(worst, np.max(np.abs(N + N.T)) / max(1.0, np.max(np.abs(N))))
    # central differences of M: truncation O(h^2) ~ 1e-12, rounding ~ eps/h ~ 1e-10
    assert worst < 1e-7, worst


def _run(plant, x, seconds, h, tau=None):
    u = np.zeros(plant.n) if tau is None else tau
    for _ in range(round(seconds / h)):
        x = rk4_steps(plant.rhs, x, u, h, 1)
    return x


@pytest.mark.parametrize("case", ["nominal", "nonlinear_frictionless"])
def test_unforced_frictionless_plant_conserves_energy(paper_robot, case):
    if case == "nominal":
        motor = paper_motor_layer("nominal")
    else:
        motor = paper_motor_layer("nonlinear").replace(friction=NoFriction())
    plant = FlexibleJointPlant(paper_robot, motor)
    x = plant.initial_state([-0.6, 0.3], [0.4, -0.5], [-0.55, 0.28], [0.0, 0.2])
    e0 = plant.energy(x)
    x = _run(plant, x, 10.0, 1e-3)
    drift = abs(plant.energy(x) - e0) / e0
    print(f"{case}: relative energy drift over 10 s with RK4 h = 1 ms: {drift:.2e}")
    # RK4's local error is O((omega h)^5) per step with the fastest mode omega ~ 32 rad/s:
    # (0.032)^5 * 1e4 steps ~ 3e-4 worst case; it is far smaller in practice.
    assert drift < 1e-6


def test_rotor_body_model_conserves_energy_on_spatial_arm(ur5):
    """Energy drift is pure integrator error: it vanishes at RK4's order as h → 0."""
    plant = FlexibleJointPlant(
        ur5,
        MotorLayer(np.full(6, 0.2), LinearStiffness(np.full(6, 800.0)), coupling="rotor_bodies"),
    )
    x0 = plant.initial_state(np.full(6, 0.3), np.full(6, 0.5), np.full(6, 0.31))
    e0 = plant.energy(x0)
    drifts = []
    for h in (2e-4, 1e-4):
        x = _run(plant, x0, 0.5, h)
        drifts.append(abs(plant.energy(x) - e0) / e0)
    print("UR5 with rotor bodies, relative energy drift over 0.5 s at h = 0.2, 0.1 ms:", drifts)
    assert drifts[0] / drifts[1] > 16  # at least 4th-order convergence to zero
    assert drifts[1] < 1e-9


def test_friction_makes_energy_decrease_monotonically(paper_robot):
    motor = paper_motor_layer("nominal").replace(friction=TanhFriction([0.5, 150, 50, 2, 100, 0.5]))
    plant = FlexibleJointPlant(paper_robot, motor)
    x = plant.initial_state([-0.6, 0.3], [0.4, -0.5], [-0.55, 0.28], [0.0, 0.2])
    energies = [plant.energy(x)]
    for _ in range(200):
        x = _run(plant, x, 0.01, 1e-4)
        energies.append(plant.energy(x))
    d = np.diff(energies)
    assert np.all(d < 0), d.max()
    assert energies[-1] < 0.7 * energies[0]  # 2 s of friction removes a visible share


@pytest.mark.parametrize("coupling", ["none", "constant", "rotor_bodies"])
@pytest.mark.parametrize("friction", ["none", "link", "both sides"])
def test_the_energy_lost_is_the_integral_of_the_dissipation(paper_robot, coupling, friction):
    """E(0) − E(T) = ∫ [d (q̇_m − q̇)² + f(q̇)·q̇ + f_m(q̇_m)·q̇_m] dt (unforced, damped)."""
    from fjmanip.motor import CoulombViscousFriction

    fric = NoFriction() if friction == "none" else TanhFriction([0.5, 150, 50, 2, 100, 0.5])
    mfric = CoulombViscousFriction(0.3, 0.4, 0.2, 0.25, 0.05) if friction == "both sides" else None
    motor = paper_motor_layer("nominal").replace(
        damping=[8.0, 3.0], friction=fric, coupling=coupling, motor_friction=mfric
    )
    plant = FlexibleJointPlant(paper_robot, motor)
    x = plant.initial_state([-0.6, 0.3], [0.4, -0.5], [-0.55, 0.28], [0.0, 0.2])
    h, steps = 1e-4, 5000
    e0, power, lost = plant.energy(x), [plant.dissipation(x)], 0.0
    for _ in range(steps):
        x = _run(plant, x, h, h)
        power.append(plant.dissipation(x))
    p = np.array(power)
    lost = h / 3 * (p[0] + p[-1] + 4 * p[1:-1:2].sum() + 2 * p[2:-1:2].sum())  # Simpson
    assert e0 - plant.energy(x) > 0.05 * e0  # the damping takes a visible share in 0.5 s
    assert abs((e0 - plant.energy(x)) - lost) < 1e-6 * e0
    assert np.all(p >= 0)


def test_zero_damping_changes_nothing(paper_robot):
    base = paper_motor_layer("nominal")
    a = FlexibleJointPlant(paper_robot, base)
    b = FlexibleJointPlant(paper_robot, base.replace(damping=[0.0, 0.0]))
    x = a.initial_state([-0.6, 0.3], [0.4, -0.5], [-0.55, 0.28], [0.0, 0.2])
    assert np.array_equal(_run(a, x, 0.05, 1e-3), _run(b, x, 0.05, 1e-3))
    assert "damping" not in a.describe() and a.dissipation(x) == 0.0


def test_infinite_stiffness_limit_is_the_rigid_model(paper_robot):
    """k → ∞: link motion of eqs. (1)–(2) approaches H q̈ + C q̇ = τ (13)–(14)."""
    tau = np.array([3.0, -1.0])
    q0, T, h = np.array([0.2, 0.9]), 0.5, 2e-5
    rigid = FlexibleJointPlant(paper_robot, paper_motor_layer("nominal"))
    x = np.concatenate([q0, np.zeros(2)])
    for _ in range(round(T / h)):  # rigid model integrated with the same RK4

        def f(z, u):
            return np.concatenate([z[2:], rigid.rigid_acceleration(z[:2], z[2:], u)])

        x = rk4_steps(f, x, tau, h, 1)
    q_rigid = x[:2]
    errors = []
    for k in (1e3, 1e4, 1e5):
        plant = FlexibleJointPlant(paper_robot, MotorLayer([1.0, 1.0], LinearStiffness([k, k])))
        # start on the quasi-steady state: deflection that carries the initial torque
        ddq = plant.rigid_acceleration(q0, np.zeros(2), tau)
        L0 = paper_robot.mass_matrix(q0) @ ddq
        xf = plant.initial_state(q0, qm0=q0 + L0 / k)
        xf = _run(plant, xf, T, h, tau)
        errors.append(np.max(np.abs(xf[:2] - q_rigid)))
    print("max |q - q_rigid| at t = 0.5 s for k = 1e3, 1e4, 1e5:", errors)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-4
    assert errors[1] / errors[2] > 5  # O(1/k) convergence (O(eps^2), eq. (15))


def test_constant_coupling_with_rotor_inertia_equals_rotor_bodies(paper_robot, rng):
    a = FlexibleJointPlant(paper_robot, paper_motor_layer("nonlinear", consistent_inertia=True))
    b = FlexibleJointPlant(
        paper_robot, paper_motor_layer("nonlinear").replace(coupling="rotor_bodies")
    )
    for _ in range(20):
        x = rng.normal(size=8) * 0.5
        tau = rng.normal(size=2) * 10
        np.testing.assert_allclose(a.rhs(x, tau), b.rhs(x, tau), rtol=1e-11, atol=1e-11)
        assert a.energy(x) == pytest.approx(b.energy(x), rel=1e-12)


def test_rotor_bodies_inertia_matrix_is_symmetric_positive_definite(ur5, rng):
    plant = FlexibleJointPlant(
        ur5,
        MotorLayer(np.full(6, 0.2), LinearStiffness(np.full(6, 800.0)), coupling="rotor_bodies"),
    )
    H = plant.inertia_matrix(rng.normal(size=6))
    np.testing.assert_allclose(H, H.T, atol=1e-14)
    assert np.linalg.eigvalsh(H).min() > 0
    np.testing.assert_allclose(np.diag(H)[6:], 0.2)  # rotor axial inertias
