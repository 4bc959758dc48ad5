"""Presets: an arm's complete default run, explicit, and each arm's default plant."""

import dataclasses

import numpy as np
import pytest

import fjmanip
from fjmanip.errors import ParameterError
from fjmanip.outputs import JointSpaceOutput
from fjmanip.paper import PAPER, paper_controller
from fjmanip.presets import PAPER_PRESET, PRESETS, Preset, default_plant, preset_for


def test_the_paper_preset_is_the_only_built_in_and_read_only():
    assert dict(PRESETS) == {PAPER.robot: PAPER_PRESET}
    with pytest.raises(TypeError):
        PRESETS["ur5"] = PAPER_PRESET  # type: ignore[index]
    assert PAPER_PRESET.duration == PAPER.duration
    with pytest.raises(dataclasses.FrozenInstanceError):
        PAPER_PRESET.duration = 1.0  # type: ignore[misc]


def test_presets_are_chosen_explicitly():
    paper = fjmanip.load_robot(PAPER.robot)
    ur5 = fjmanip.load_robot("ur5")
    assert preset_for(paper) is PAPER_PRESET and preset_for(ur5) is None
    assert preset_for(paper, None) is None and preset_for(ur5, PAPER.robot) is PAPER_PRESET
    with pytest.raises(ParameterError, match="preset"):
        preset_for(ur5, "no-such-preset")
    with pytest.raises(ParameterError, match="duration"):
        dataclasses.replace(PAPER_PRESET, duration=0.0)


def test_without_its_preset_the_paper_arm_needs_everything_given():
    with pytest.raises(ParameterError, match="output, trajectory, ideal_model"):
        fjmanip.simulate(PAPER.robot, paper_controller("dsac"), preset=None, duration=0.1)
    r = fjmanip.simulate(PAPER.robot, paper_controller("dsac"), duration=0.2)
    assert r.metadata["defaults"]["preset"] == PAPER_PRESET.name


def test_a_preset_of_ones_own_applies_to_any_arm():
    mine = Preset(
        name="two joints held",
        plant=lambda link: default_plant(link)[0],
        output=lambda: JointSpaceOutput(alpha=1.0),
        ideal_model=lambda m: fjmanip.IdealModel.second_order(m, 10.0, 0.9, 1.0),
        trajectory=lambda: fjmanip.PolylineTrajectory([[0.2, 0.1], [0.3, 0.0]], durations=[1.0]),
        duration=0.5,
    )
    r = fjmanip.simulate(PAPER.robot, fjmanip.FixedGainComposite([50.0, 50.0], 100.0),
                         preset=mine)  # fmt: skip
    assert r.t[-1] == pytest.approx(0.499) and r.metadata["defaults"]["preset"] == mine.name
    assert np.abs(r.x[-1] - [0.3, 0.0]).max() < 0.2


def test_default_plants():
    plant, source = default_plant(fjmanip.load_robot(PAPER.robot))
    assert (
        "paper's nominal plant" in source
        and plant.describe() == PAPER_PRESET.plant(fjmanip.load_robot(PAPER.robot)).describe()
    )
    assert "bundled motor layer" in default_plant(fjmanip.load_robot("ur5"))[1]
    assert "representative" in default_plant(fjmanip.load_robot("ur3"))[1]
