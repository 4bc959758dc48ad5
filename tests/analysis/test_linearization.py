"""The plant's linearisation, its python-control form, and the ideal model's."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip import IdealModel
from fjmanip.analysis import boundary_layer, linearize, plant_to_control
from fjmanip.errors import ParameterError
from fjmanip.paper import paper_ideal_model, paper_initial_configuration, paper_plant
from fjmanip.plant import flexible_arm


def _rest(plant, q):
    return np.concatenate([q, q, np.zeros(2 * plant.n)])


@pytest.mark.parametrize("kv", [35.0, 120.0])
def test_fast_modes_of_the_linearisation_are_the_boundary_layers(kv):
    """At rest with τ = K_v(q̇ − q̇_m): the 2n non-zero eigenvalues are those of (16)+(19)."""
    plant = paper_plant("nominal")
    q = paper_initial_configuration()
    A, B = linearize(plant, _rest(plant, q))
    n = plant.n
    K = np.hstack([np.zeros((n, 2 * n)), kv * np.eye(n), -kv * np.eye(n)])  # τ = K z
    lam = np.linalg.eigvals(A + B @ K)
    fast = lam[np.abs(lam) > 1e-4]
    bl = boundary_layer(plant, q, kv, omega_slow=10.0).eigenvalues

    def order(v):
        return v[np.lexsort((v.imag, np.round(v.real, 4)))]

    np.testing.assert_allclose(order(fast), order(bl), rtol=1e-6)


def test_linearisation_of_a_spatial_plant_against_its_rhs(rng):
    plant = flexible_arm("ur5")
    z = rng.normal(size=24) * 0.3
    tau = rng.normal(size=6)
    A, B = linearize(plant, z, tau)
    dz, du = rng.normal(size=24) * 1e-5, rng.normal(size=6) * 1e-5
    pred = plant.rhs(z, tau) + A @ dz + B @ du
    np.testing.assert_allclose(plant.rhs(z + dz, tau + du), pred, atol=1e-8)
    assert np.allclose(A[:12, 12:], np.eye(12))  # ṗ = v


def test_python_control_forms():
    ct = pytest.importorskip("control")
    plant = paper_plant("nominal")
    sys = plant_to_control(plant, _rest(plant, paper_initial_configuration()))
    assert (
        sys.nstates == 8 and sys.ninputs == 2 and sys.input_labels == ["tau_joint1", "tau_joint2"]
    )
    ideal = paper_ideal_model()
    back = IdealModel.from_control(ideal.to_control())
    for a, b in ((back.A, ideal.A), (back.B, ideal.B), (back.C, ideal.C)):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(np.sort(np.abs(ct.poles(ideal.to_control()))), 10.0)
    with pytest.raises(ParameterError, match="feedthrough"):
        IdealModel.from_control(ct.ss(ideal.A, ideal.B, ideal.C, np.ones((2, 4))))
