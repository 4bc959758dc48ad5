"""No paper number in generic code: defaults are generic, the paper's apply on its arm only."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import fjmanip
from fjmanip import JointSpaceOutput, TaskSpaceOutput
from fjmanip.errors import ParameterError
from fjmanip.outputs import DEFAULT_ALPHA
from fjmanip.paper import PAPER, paper_controller


def test_generic_outputs_do_not_default_to_the_papers_alpha():
    assert TaskSpaceOutput().alpha == JointSpaceOutput().alpha == DEFAULT_ALPHA != PAPER.alpha


def test_stability_checks_ask_for_the_slow_bandwidth():
    for fn in (fjmanip.boundary_layer, fjmanip.asp_along_path):
        p = inspect.signature(fn).parameters["omega_slow"]
        assert p.default is inspect.Parameter.empty and p.kind is p.KEYWORD_ONLY


def test_the_paper_arm_gets_the_papers_defaults():
    r = fjmanip.simulate("paper_two_link", paper_controller("dsac"), duration=0.01)
    assert r.metadata["output"]["alpha"] == PAPER.alpha
    assert r.metadata["plant"]["rotor_inertia"] == [PAPER.rotor_inertia] * 2
    assert "paper" in r.metadata["defaults"]["plant"]


def test_an_arm_with_a_bundled_motor_layer_uses_it_and_says_so():
    link = fjmanip.load_robot("ur5")
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    out = JointSpaceOutput()
    r = fjmanip.simulate(
        link,
        lambda t, m: np.zeros(6),
        output=out,
        trajectory=fjmanip.PolylineTrajectory([q0, q0 + 0.1], durations=[0.05]),
        ideal_model=fjmanip.IdealModel.second_order(6, 5.0, 1.0, out.alpha),
    )
    assert r.metadata["defaults"]["plant"] == "bundled motor layer urdf/ur5.motor.toml"
    assert r.metadata["plant"]["coupling"] == "rotor_bodies"
    assert r.metadata["duration"] == pytest.approx(0.05)  # the trajectory's length


def test_an_arm_without_a_motor_layer_is_asked_for_one(tmp_path):
    urdf = fjmanip.write_planar_chain(tmp_path / "c.urdf", [1.0, 1.0], [1.0, 1.0])
    with pytest.raises(ParameterError, match=r"no motor layer for this arm.*MotorLayer"):
        fjmanip.simulate(urdf, lambda t, m: np.zeros(2), output=JointSpaceOutput())


def test_other_arms_are_asked_for_output_trajectory_and_ideal_model():
    with pytest.raises(ParameterError, match="output, trajectory, ideal_model, duration"):
        fjmanip.simulate("ur5", lambda t, m: np.zeros(6))
