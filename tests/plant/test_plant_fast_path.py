"""The plant's fast acceleration paths agree with the reference block-elimination solve."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip.errors import DimensionError
from fjmanip.paper import paper_plant
from fjmanip.plant import flexible_arm
from fjmanip.steppers import RK4Stepper, rk4_steps


def _plants():
    return {
        "nominal": paper_plant("nominal"),
        "nonlinear": paper_plant("nonlinear"),
        "nonlinear_consistent": paper_plant("nonlinear", consistent_inertia=True),
        "ur5_rotor_bodies": flexible_arm("ur5"),
    }


@pytest.mark.parametrize("name", list(_plants()))
def test_fast_acceleration_equals_reference(name, rng):
    plant = _plants()[name]
    n = plant.n
    z = np.empty(4 * n)
    acc = plant.acceleration_kernel(z)
    out = np.empty(2 * n)
    for _ in range(20):
        x = rng.normal(size=4 * n) * 0.4
        tau = rng.normal(size=n) * 5
        q, qm, dq, dqm = plant.split(x)
        ref = np.concatenate(plant.accelerations(q, dq, qm, dqm, tau))
        z[:] = np.concatenate([q, qm, dq, dqm])  # the kernel reads the buffer in place
        assert acc(tau, out) is out
        np.testing.assert_allclose(out, ref, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("bad", [np.empty(7), np.empty(8, dtype=np.float32), np.empty(16)[::2]])
def test_acceleration_kernel_refuses_a_bad_buffer(bad):
    with pytest.raises(DimensionError, match="state buffer"):
        paper_plant("nominal").acceleration_kernel(bad)


@pytest.mark.parametrize("name", list(_plants()))
def test_stepper_equals_generic_rk4(name, rng):
    plant = _plants()[name]
    x = rng.normal(size=4 * plant.n) * 0.4
    tau = rng.normal(size=plant.n)
    a = RK4Stepper(plant, 1e-3, 2).step(x, tau)
    b = rk4_steps(plant.rhs, x, tau, 1e-3, 2)
    np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-12)
