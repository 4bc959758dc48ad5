"""ASP conditions (Sec. V) and the boundary-layer model (16) with (19)."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip import FlexibleJointPlant, LinearStiffness, MotorLayer, TaskSpaceOutput, load_robot
from fjmanip.analysis.stability import SingularityWarning, asp_along_path, asp_check, boundary_layer
from fjmanip.paper import PAPER, paper_initial_configuration, paper_plant
from fjmanip.robot.chain import write_planar_chain


def test_asp_holds_on_the_paper_square_start():
    plant = paper_plant("nominal")
    out = TaskSpaceOutput(alpha=0.5)
    r = asp_check(plant, out, paper_initial_configuration())
    assert r.asp and r.cb_positive_definite and r.minimum_phase
    np.testing.assert_allclose(r.zero_dynamics, -0.5 * np.eye(2))  # eq. (34)
    # CB = Λ⁻¹ = J H⁻¹ Jᵀ with H = M + J_m (eqs. (31a), (32))
    q = paper_initial_configuration()
    k = plant.link.frame_kinematics(q, np.zeros(2))
    J = k.jacobian[:2]
    H = plant.link.mass_matrix(q) + np.eye(2)
    np.testing.assert_allclose(r.cb, J @ np.linalg.inv(H) @ J.T, rtol=1e-12)


def test_asp_fails_at_a_singularity_and_the_path_check_warns():
    plant = paper_plant("nominal")
    out = TaskSpaceOutput(alpha=0.5)
    assert not asp_check(plant, out, [0.3, 0.0]).cb_positive_definite  # stretched arm
    qs = np.array([[0.3, 0.5], [0.3, 0.1], [0.3, 1e-9]])
    with pytest.warns(SingularityWarning, match="cond"):
        rep = asp_along_path(plant, out, qs, kv=35.0, omega_slow=10.0)
    assert not rep.asp and rep.jacobian_condition[-1] > 1e6


def test_a_path_through_a_singularity_between_its_samples_fails_asp():
    """The elbow flips between two samples, each well conditioned: det J_y changes sign."""
    plant = paper_plant("nominal")
    out = TaskSpaceOutput(alpha=0.5)
    qs = np.array([[0.3, 0.9], [0.3, 0.5], [0.3, -0.5], [0.3, -0.9]])
    rep = asp_along_path(plant, out, qs, kv=35.0, omega_slow=10.0)
    assert all(asp_check(plant, out, q).asp for q in qs)  # each sample alone holds
    assert rep.crossings == (1,) and not rep.asp
    assert "singular between samples 1 and 2" in rep.verdict()
    same_branch = asp_along_path(plant, out, qs[:2], kv=35.0, omega_slow=10.0)
    assert same_branch.asp and same_branch.crossings == ()


def test_boundary_layer_one_link_closed_form(tmp_path):
    """n = 1: λ² + (K_v/J_m) λ + k (1/J_m + 1/M) = 0."""
    link = load_robot(write_planar_chain(tmp_path / "one.urdf", [2.0], [3.0]))
    M = 3.0 * 4.0 / 3.0  # rod about its end
    jm, k, kv = 0.5, 300.0, 4.0
    plant = FlexibleJointPlant(link, MotorLayer([jm], LinearStiffness([k])))
    lam = np.sort_complex(boundary_layer(plant, [0.0], kv, omega_slow=10.0).eigenvalues)
    expected = np.sort_complex(np.roots([1.0, kv / jm, k * (1 / jm + 1 / M)]))
    np.testing.assert_allclose(lam, expected, rtol=1e-12)


def test_boundary_layer_matches_the_full_linearised_plant(tmp_path):
    """The fast model is the linearisation of (1)–(2) with τ = K_v(q̇ − q̇_m) in δ."""
    plant = paper_plant("nominal")
    q = paper_initial_configuration()
    kv = 35.0
    n = 2
    M = plant.link.mass_matrix(q)
    A = np.zeros((4 * n, 4 * n))  # state [q, q̇, q_m, q̇_m] at rest
    K = 500.0 * np.eye(n)
    Mi = np.linalg.inv(M)
    A[0:2, 2:4] = np.eye(2)
    A[4:6, 6:8] = np.eye(2)
    A[2:4, 0:2], A[2:4, 4:6] = -Mi @ K, Mi @ K
    A[6:8, 0:2], A[6:8, 4:6] = K, -K
    A[6:8, 2:4], A[6:8, 6:8] = kv * np.eye(2), -kv * np.eye(2)
    full = np.linalg.eigvals(A)
    fast = full[np.abs(full) > 1e-6]
    bl = boundary_layer(plant, q, kv, omega_slow=10.0).eigenvalues

    def order(z):
        return z[np.lexsort((z.imag, np.round(z.real, 6)))]

    np.testing.assert_allclose(order(fast), order(bl), rtol=1e-9)


def test_paper_setting_has_weak_time_scale_separation():
    q = paper_initial_configuration()
    dmsac = boundary_layer(paper_plant("nominal"), q, 35.0, omega_slow=PAPER.omega_n)
    dsac = boundary_layer(paper_plant("nominal"), q, 120.0, omega_slow=PAPER.omega_n)
    assert dmsac.stable and dsac.stable
    assert dmsac.epsilon > 0.3 and dsac.epsilon > 1.0  # far from ε ≪ 1


def _by_frequency(lam):
    return lam[np.argsort(lam.imag)]


def _floating_paper(factor=1.0):
    from fjmanip.plant import FreeFloatingPlant, representative_spacecraft

    fixed = paper_plant("nominal")
    craft = representative_spacecraft(fixed.link).scaled(factor)
    return fixed, FreeFloatingPlant(fixed.link, fixed.motor, craft)


def test_on_a_free_base_the_checks_use_the_generalised_jacobian_and_inertia(rng):
    """CB = J* H⁻¹ J*ᵀ with H = H* + J_m, the boundary layer with H*; both tend to the
    fixed base's as the spacecraft grows."""
    import pinocchio as pin

    fixed, plant = _floating_paper()
    out = TaskSpaceOutput(alpha=0.5)
    q = paper_initial_configuration() + rng.uniform(-0.2, 0.2, 2)
    base0 = plant.initial_state(q)[-13:-6]
    _, _, Jstar = plant.generalized_jacobian(plant.full_configuration(q, q, base0))
    H = plant.generalized_inertia(q) + np.diag(plant.motor.rotor_inertia)
    r = asp_check(plant, out, q)
    np.testing.assert_allclose(r.cb, Jstar[:2] @ np.linalg.solve(H, Jstar[:2].T), rtol=1e-10)
    assert r.asp
    assert not np.allclose(r.cb, asp_check(fixed, out, q).cb, rtol=1e-2)
    # at another base attitude (a turn about z) CB turns with it: R CB Rᵀ
    turn = pin.SE3(pin.exp3(np.array([0.0, 0.0, 0.7])), np.zeros(3)) * pin.XYZQUATToSE3(base0)
    z = plant.initial_state(q)
    z[-13:-6] = pin.SE3ToXYZQUAT(turn)
    R = pin.exp3(np.array([0.0, 0.0, 0.7]))[:2, :2]
    turned = asp_check(plant, out, q, plant.kinematics(z))
    np.testing.assert_allclose(turned.cb, R @ r.cb @ R.T, rtol=1e-9, atol=1e-12)
    # boundary layer: the fast model with H* in place of M
    kv = np.full(2, 30.0)
    lam = boundary_layer(plant, q, kv, omega_slow=PAPER.omega_n).eigenvalues
    k_t = np.diag(plant.motor.stiffness.tangent_stiffness(np.zeros(2)))
    jm_inv = np.diag(1.0 / plant.motor.rotor_inertia)
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-k_t @ (jm_inv + np.linalg.inv(plant.link_inertia(q))),
                   -k_t @ jm_inv @ np.diag(kv) @ np.linalg.inv(k_t)]])  # fmt: skip
    np.testing.assert_allclose(_by_frequency(lam), _by_frequency(np.linalg.eigvals(A)), rtol=1e-10)
    # a heavy base: the fixed base's numbers
    heavy = _floating_paper(1e6)[1]
    np.testing.assert_allclose(asp_check(heavy, out, q).cb, asp_check(fixed, out, q).cb, rtol=1e-4)
    fixed_lam = boundary_layer(fixed, q, kv, omega_slow=PAPER.omega_n).eigenvalues
    heavy_lam = boundary_layer(heavy, q, kv, omega_slow=PAPER.omega_n).eigenvalues
    np.testing.assert_allclose(_by_frequency(heavy_lam), _by_frequency(fixed_lam), rtol=1e-4)


def test_path_check_takes_one_kinematics_per_configuration():
    from fjmanip.errors import DimensionError

    _, plant = _floating_paper()
    q = paper_initial_configuration()
    Q = np.tile(q, (3, 1))
    with pytest.raises(DimensionError, match="one per row"):
        asp_along_path(plant, TaskSpaceOutput(alpha=0.5), Q, 30.0, omega_slow=10.0,
                       kinematics=[plant.kinematics_at(q)])  # fmt: skip
