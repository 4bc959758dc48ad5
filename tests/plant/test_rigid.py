"""The rigid limit (13)–(14) as a plant, and the flexible plant's k → ∞ limit."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip import LinearStiffness, MotorLayer
from fjmanip.paper import paper_controller, paper_initial_configuration, paper_plant
from fjmanip.plant import RigidPlant, flexible_arm, rigid_limit
from fjmanip.steppers import RK4Stepper


def test_rigid_dynamics_are_eq_13_14(rng):
    plant = paper_plant("nominal")
    rigid = rigid_limit(plant)
    for _ in range(5):
        q, dq, tau = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2) * 5
        z = rigid.initial_state(q, dq)
        np.testing.assert_array_equal(z[2:4], q)  # q_m follows q
        ddq, ddqm = rigid.accelerations(q, dq, q, dq, tau)
        np.testing.assert_allclose(ddq, plant.rigid_acceleration(q, dq, tau), rtol=1e-10)
        np.testing.assert_array_equal(ddq, ddqm)


@pytest.mark.parametrize("arm", ["paper", "ur5"])
def test_the_flexible_plant_tends_to_the_rigid_plant_as_k_grows(arm):
    base = paper_plant("nominal") if arm == "paper" else flexible_arm("ur5")
    n = base.n
    q0 = np.linspace(0.2, 0.7, n)
    tau = np.linspace(-1.0, 1.0, n) * (3.0 if arm == "paper" else 0.5)
    rigid = rigid_limit(base)
    zr = rigid.initial_state(q0)
    stepper = RK4Stepper(rigid, 1e-4, 1)
    for _ in range(2000):
        zr = stepper.step(zr, tau)
    errs = []
    for k in (1e3, 1e4, 1e5):
        motor = MotorLayer(
            base.motor.rotor_inertia, LinearStiffness(np.full(n, k)), coupling="none"
        )
        flex = fjmanip.FlexibleJointPlant(base.link, motor)
        z = flex.initial_state(q0)
        st = RK4Stepper(flex, 1e-4, 4 if k > 1e4 else 1)
        for _ in range(2000):
            z = st.step(z, tau)
        errs.append(np.abs(z[:n] - zr[:n]).max())
    print(f"{arm}: max |q - q_rigid| at 0.2 s for k = 1e3, 1e4, 1e5: {errs}")
    assert errs[0] > errs[1] > errs[2] and errs[2] < 2e-5  # rad
    assert errs[0] / errs[2] > 15 and errs[1] / errs[2] > 5  # about O(1/k)


def test_a_run_on_the_rigid_limit():
    r = fjmanip.simulate(
        "paper_two_link", paper_controller("dsac"), plant="rigid", duration=1.0,
        q0=paper_initial_configuration(),
    )  # fmt: skip
    assert r.metadata["plant"]["rigid"] is True and "rigid limit" in r.metadata["defaults"]["plant"]
    np.testing.assert_array_equal(r.q, r.qm)
    assert r.metadata["backend"] == "numpy"  # the compiled stepper does not cover it
    assert isinstance(fjmanip.plant.rigid_limit(paper_plant("soft")), RigidPlant)
