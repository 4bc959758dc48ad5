"""Run summaries: errors, torques, checks along the path, and a free base's reaction."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip.analysis.report import format_summary, run_summary
from fjmanip.paper import paper_controller, paper_output, paper_plant
from fjmanip.result.base_motion import base_motion


@pytest.fixture(scope="module")
def floating_run():
    fixed = paper_plant("nominal")
    craft = fjmanip.plant.representative_spacecraft(fixed.link).scaled(10.0)
    free = fjmanip.FreeFloatingPlant(fixed.link, fixed.motor, craft)
    ctrl = paper_controller("dsac")
    res = fjmanip.simulate(free, ctrl, output=paper_output(), duration=2.0)
    return free, ctrl, res


def test_summary_of_a_free_floating_run_has_the_base_reaction(floating_run):
    plant, ctrl, res = floating_run
    s = run_summary(res, plant, paper_output(), ctrl.gains.kv)
    motion = base_motion(res)
    assert s["base_attitude_peak_deg"] == motion["attitude_deg"] > 0.0
    assert s["base_drift_m"] == motion["drift_m"] > 0.0
    assert s["asp"] and len(s["peak_torque_Nm"]) == 2
    states = res.states()
    assert states.shape == (len(res), plant.state_size)
    np.testing.assert_array_equal(res.states([3, 7]), states[[3, 7]])
    np.testing.assert_array_equal(plant.base_pose(states[5]), res.signal("base_pose")[5])
    text = format_summary("run", s)
    assert f"peak attitude deviation {motion['attitude_deg']:.2f} deg" in text


def test_summary_of_a_fixed_base_run_has_no_base_entry():
    plant = paper_plant("nominal")
    ctrl = paper_controller("dsac")
    res = fjmanip.simulate(plant, ctrl, output=paper_output(), duration=1.5)
    s = run_summary(res, plant, paper_output(), np.full(2, float(ctrl.gains.kv.ravel()[0])))
    assert "base_attitude_peak_deg" not in s and "base:" not in format_summary("run", s)
    # one K_v for every joint is accepted as such
    assert run_summary(res, plant, paper_output(), ctrl.gains.kv)["verdict"] == s["verdict"]
