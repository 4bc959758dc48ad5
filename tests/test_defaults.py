"""No paper number in generic code: defaults are generic, the paper's apply on its arm only."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import fjmanip
from fjmanip import JointSpaceOutput, TaskSpaceOutput
from fjmanip.errors import JointNotFoundError, ParameterError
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


def test_an_arm_without_a_motor_layer_gets_a_representative_one_and_says_so(tmp_path):
    import json

    urdf = fjmanip.write_planar_chain(tmp_path / "c.urdf", [1.0, 1.0], [1.0, 1.0])
    q0 = np.array([0.3, 0.5])
    r = fjmanip.simulate(
        urdf, lambda t, m: np.zeros(2), output=JointSpaceOutput(),
        trajectory=fjmanip.PolylineTrajectory([q0, q0 + 0.1], durations=[0.1]),
        ideal_model=fjmanip.IdealModel.second_order(2, 5.0, 1.0, 1.0), q0=q0,
    )  # fmt: skip
    assert "representative motor layer" in r.metadata["defaults"]["plant"]
    rule = json.loads(r.metadata["plant"]["motor_source"].split(" ", 3)[3])
    M = np.array(rule["M_ii"])
    np.testing.assert_allclose(rule["rotor_inertia"], 0.5 * M)
    jm, k = np.array(rule["rotor_inertia"]), np.array(rule["stiffness"])
    np.testing.assert_allclose(np.sqrt(k * (1 / jm + 1 / M)), 60.0)  # the locked-rotor rule


def test_other_arms_are_asked_for_output_trajectory_and_ideal_model():
    with pytest.raises(ParameterError, match="output, trajectory, ideal_model, duration"):
        fjmanip.simulate("ur5", lambda t, m: np.zeros(6))


def test_the_representative_rule_can_be_overridden_per_joint():
    from fjmanip.plant import representative_motor_layer

    link = fjmanip.load_robot("ur5")
    over = {"wrist_3_joint": {"stiffness": 123.0}}
    layer = representative_motor_layer(link, frequency=40.0, overrides=over)
    assert layer.stiffness.k[-1] == 123.0 and layer.n == 6
    M = np.diag(link.mass_matrix(link.neutral()))
    k = layer.stiffness.k[:-1]
    np.testing.assert_allclose(np.sqrt(k * (1 / layer.rotor_inertia[:-1] + 1 / M[:-1])), 40.0)
    with pytest.raises(JointNotFoundError):
        representative_motor_layer(link, overrides={"elbow": {"stiffness": 1.0}})
    with pytest.raises(ParameterError, match="frequency"):
        representative_motor_layer(link, frequency=-1.0)
