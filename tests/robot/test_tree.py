"""Arms of larger robots: frames by name, chains, chain tips, keep/lock/chain selections."""

from __future__ import annotations

import pinocchio as pin
import pytest

import fjmanip
from fjmanip.errors import FrameNotFoundError, JointNotFoundError, ParameterError
from fjmanip.robot.loading import build_model
from fjmanip.robot.resources import example_robot_catalog
from fjmanip.robot.tree import chain_tip, find_frame, joints_between, serial_chains

TALOS_ARM = [f"arm_left_{i}_joint" for i in range(1, 8)]


def test_chain_between_two_frames_is_the_path_down_the_tree():
    model = build_model("talos_reduced")
    assert joints_between(model, "torso_2_link", "arm_left_7_link") == TALOS_ARM
    with pytest.raises(ParameterError, match="not moved by any joint below"):
        joints_between(model, "arm_left_7_link", "torso_2_link")
    with pytest.raises(FrameNotFoundError):
        joints_between(model, "torso_2_link", "no_such_frame")


def test_serial_chains_split_the_tree_at_its_branches():
    chains = serial_chains(build_model("talos_reduced"))
    by_first = {c.joints[0]: c for c in chains}
    assert by_first["arm_left_1_joint"].base == "torso_2_link"
    assert by_first["arm_left_1_joint"].joints[:7] == tuple(TALOS_ARM)
    assert by_first["leg_left_1_joint"].base == "base_link"
    assert sum(len(c.joints) for c in chains) == build_model("talos_reduced").nv


def test_a_shared_name_means_the_link():
    model = build_model("so100")  # a joint and a link are both called "gripper"
    fid = find_frame(model, "gripper")
    assert model.frames[fid].type == pin.FrameType.BODY


def test_locking_a_joint_named_like_a_link_works_and_keeps_the_link():
    link = fjmanip.load_robot("so100", lock=["gripper"])
    assert link.n == 5 and "gripper" not in link.joint_names
    fid = link.frame_id("gripper")  # the link of that name is still there
    assert link.model.frames[fid].type == pin.FrameType.BODY
    assert fjmanip.load_robot("so100", lock=["gripper"], end_effector="gripper").n == 5


def test_keep_takes_patterns_and_the_tip_of_the_kept_chain_is_the_end_effector():
    link = fjmanip.load_robot("talos_reduced", actuated_joints=["arm_left_*"], lock=["gripper*"])
    assert link.joint_names == TALOS_ARM
    model = link.model
    ee = model.frames[link.frame_id(link.end_effector)]
    assert ee.parentJoint == model.njoints - 1  # moved by the kept chain's last joint


def test_chain_selects_the_arm_and_its_tip():
    link = fjmanip.load_robot("talos_reduced", chain="torso_2_link:arm_left_7_link")
    assert link.joint_names == TALOS_ARM and link.end_effector == "arm_left_7_link"


def test_a_registered_end_effector_stays_while_the_chain_ends_there():
    assert fjmanip.load_robot("panda", lock=["panda_joint7"]).end_effector == "panda_hand"
    assert fjmanip.load_robot("ur5").end_effector == "tool0"


def test_chain_tip_follows_fixed_joints_until_the_path_branches(tmp_path):
    urdf = fjmanip.write_planar_chain(tmp_path / "c.urdf", [0.4, 0.3], [1.0, 0.5])
    model = pin.buildModelFromUrdf(str(urdf))
    assert chain_tip(model) == fjmanip.load_robot(urdf).end_effector
    tip = model.frames[find_frame(model, chain_tip(model))]
    assert tip.type == pin.FrameType.BODY and tip.parentJoint == model.njoints - 1


def test_bad_selections_name_the_option():
    with pytest.raises(JointNotFoundError, match="--keep") as info:
        fjmanip.load_robot("talos_reduced", actuated_joints=["arm_middle_*"])
    assert "arm_left_1_joint" in str(info.value)
    with pytest.raises(JointNotFoundError, match="--lock"):
        fjmanip.load_robot("ur5", lock=["elbow"])
    with pytest.raises(ParameterError, match="--chain"):
        fjmanip.load_robot("ur5", chain="world")
    with pytest.raises(ParameterError, match="keeps at least one joint"):
        fjmanip.load_robot("ur5", lock=["*"])


def test_every_example_robot_is_known_by_name():
    catalog = example_robot_catalog()
    assert {"ur5", "panda", "talos_reduced", "tiago", "baxter"} <= set(catalog)
    assert all(p.suffix == ".urdf" and p.is_file() for p in catalog.values())
    with pytest.raises(fjmanip.errors.RobotLoadError, match="did you mean talos"):
        fjmanip.load_robot("talos_redcued")
