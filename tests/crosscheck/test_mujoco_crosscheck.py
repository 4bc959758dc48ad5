"""fjmanip against the same flexible-joint arm built in MuJoCo (skipped without mujoco)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from benchmarks.mujoco_plant import run_mujoco
from fjmanip import simulate
from fjmanip.paper import (
    paper_controller,
    paper_initial_configuration,
    paper_robot,
    plant_from_name,
)


@pytest.mark.parametrize(
    ("plant", "rotors_on_links", "tol"),
    [("nominal", False, 1e-12), ("nonlinear:consistent", True, 1e-8)],
)
def test_same_trajectory_as_mujoco(plant, rotors_on_links, tol):
    robot = paper_robot()
    fjp = plant_from_name(plant, robot)
    q0 = paper_initial_configuration()
    mj = run_mujoco(fjp, paper_controller("dsac"), q0, 3.0, rotors_on_links=rotors_on_links)
    r = simulate(robot, paper_controller("dsac"), plant=fjp, q0=q0, duration=3.0)
    err = np.abs(mj["q"] - r.q).max()
    print(f"{plant}: max |q_fjmanip - q_mujoco| over 3 s = {err:.2e} rad")
    assert err < tol
    np.testing.assert_allclose(mj["tau"], r.tau, atol=1e-6)
