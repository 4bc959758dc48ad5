"""Loading an arm: which joints are kept, and what a URDF may not carry."""

from __future__ import annotations

import pytest

import fjmanip
from fjmanip.errors import ParameterError


def test_a_mimic_joint_is_locked_by_default_and_refused_when_kept(tmp_path):
    def link(name):
        return (f'<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.01" '
                'iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>')  # fmt: skip

    def joint(name, parent, child, extra=""):
        limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
        return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
                f'<child link="{child}"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>'
                f"{limit}{extra}</joint>")  # fmt: skip

    urdf = tmp_path / "mimic.urdf"
    urdf.write_text(
        '<robot name="mimic"><link name="base"/>'
        + link("a")
        + link("b")
        + link("c")
        + joint("j1", "base", "a")
        + joint("j2", "a", "b")
        + joint("j3", "b", "c", '<mimic joint="j2" multiplier="1"/>')
        + "</robot>"
    )
    assert fjmanip.load_robot(urdf).joint_names == ["j1", "j2"]  # the coupled finger locked
    with pytest.raises(ParameterError, match=r"j3 mimics j2.*--lock j3"):
        fjmanip.load_robot(urdf, actuated_joints=["j*"])
    assert fjmanip.load_robot(urdf, actuated_joints=["j1", "j2"]).n == 2
