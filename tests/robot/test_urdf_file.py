"""Reading a URDF file: the one checking pass, its reads, and the bodies Pinocchio builds."""

from __future__ import annotations

from pathlib import Path

import pytest

import fjmanip


def test_the_urdf_pass_reads_a_file_in_a_logarithmic_number_of_reads():
    """Each read as long as all before it: a long token is rescanned log(N) times, not N."""
    import io

    from fjmanip.robot.urdf_file import _doubling_reads

    data = b"x" * (2**20 + 5)
    reads = list(_doubling_reads(io.BytesIO(data), 1024))
    assert b"".join(reads) == data
    assert len(reads) == 12  # 1 KiB, 1 KiB, 2 KiB, ..., 512 KiB, then the last 5 bytes


def test_the_urdf_pass_gives_the_same_answers_across_read_boundaries(tmp_path, monkeypatch):
    """Mimics, inertials and broken XML found alike when every tag spans reads."""
    import fjmanip.robot.urdf_file as urdf_file

    base = Path(fjmanip.write_planar_chain(tmp_path / "c.urdf", [0.4, 0.3], [1.0, 0.5]))
    text = base.read_text()
    cut = text.rfind("</robot>")
    mimic = (
        '<link name="finger"><inertial><mass value="0.1"/><inertia ixx="1e-5" iyy="1e-5" '
        'izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="follow" type="revolute"><parent link="base_link"/><child link="finger"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
        '<mimic joint="joint1" multiplier="1"/></joint>'
    )
    padded = tmp_path / "m.urdf"
    padded.write_text(text[:cut] + "<!-- " + "c" * 5000 + " -->" + mimic + text[cut:])
    whole = urdf_file.scan_urdf(padded)
    monkeypatch.setattr(urdf_file, "_FIRST_READ", 7)
    assert urdf_file.scan_urdf(padded) == whole == {"follow": "joint1"}
    bad = tmp_path / "bad.urdf"
    bad.write_text(padded.read_text().replace('<mass value="0.1"/>', '<mass value="-0.1"/>'))
    with pytest.raises(fjmanip.errors.RobotLoadError, match=r"link 'finger': mass -0\.1 kg"):
        urdf_file.scan_urdf(bad)
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'>" + "<!-- c -->" * 100)
    with pytest.raises(fjmanip.errors.RobotLoadError, match="malformed XML"):
        fjmanip.load_robot(broken)
