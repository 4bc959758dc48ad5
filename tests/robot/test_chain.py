"""The planar chain generator writes real URDFs that Pinocchio loads as requested."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from fjmanip import load_robot, simulate
from fjmanip.errors import DimensionError, ParameterError
from fjmanip.paper import (
    PAPER,
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_trajectory,
)
from fjmanip.robot.chain import planar_chain_urdf, write_planar_chain
from fjmanip.robot.resources import bundled_urdf_path


@pytest.mark.parametrize("n", [1, 3, 8])
def test_generated_chain_has_requested_masses_and_lengths(tmp_path, n, rng):
    lengths = rng.uniform(0.5, 2.0, n)
    masses = rng.uniform(0.5, 3.0, n)
    link = load_robot(write_planar_chain(tmp_path / f"c{n}.urdf", lengths, masses))
    model = link.model
    assert link.n == n and link.joint_types == ["JointModelRZ"] * n
    for j in range(1, n + 1):
        assert model.inertias[j].mass == pytest.approx(masses[j - 1])
        np.testing.assert_allclose(model.inertias[j].lever, [lengths[j - 1] / 2, 0, 0])
    np.testing.assert_allclose(link.frame_position(np.zeros(n)), [lengths.sum(), 0, 0])


def test_bundled_three_link_is_the_generator_output():
    gen = pin.buildModelFromXML(planar_chain_urdf([3.0, 3.0, 3.0], [1.5, 1.0, 0.5]))
    bundled = load_robot("planar_three_link").model
    for j in range(1, 4):
        assert gen.inertias[j] == bundled.inertias[j]
        assert gen.jointPlacements[j] == bundled.jointPlacements[j]


def test_generic_code_reproduces_the_paper_arm_from_a_generated_urdf(tmp_path):
    """The paper's arm as one generated chain among others: same run to 1e-12."""
    p = write_planar_chain(tmp_path / "two.urdf", [PAPER.link_length] * 2, [PAPER.link_mass] * 2)
    runs = [
        simulate(
            src,
            paper_controller("dsac"),
            plant="nominal",
            output=paper_output(),
            ideal_model=paper_ideal_model(),
            trajectory=paper_trajectory(),
            duration=2.0,
            q0=paper_initial_configuration(),
        )
        for src in (bundled_urdf_path("paper_two_link"), p)
    ]
    for key in ("q", "qm", "tau", "x"):
        np.testing.assert_allclose(runs[0].signals[key], runs[1].signals[key], atol=1e-12, rtol=0)


def test_bad_chain_parameters():
    with pytest.raises(DimensionError):
        planar_chain_urdf([1.0, 1.0], [1.0])
    with pytest.raises(ParameterError):
        planar_chain_urdf([1.0, -1.0], [1.0, 1.0])
