"""Bad input, tried as a new user would: each gets a specific error or warning that says
what is wrong and how to fix it, before anything is simulated where it can be."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

import fjmanip
from fjmanip import errors
from fjmanip.analysis import asp_along_path, boundary_layer
from fjmanip.paper import (
    paper_controller,
    paper_initial_configuration,
    paper_output,
    paper_plant,
)

M2 = "[motor]\nrotor_inertia=[1.0,1.0]\n"
TOML = {
    "typo": (M2 + "[stiffness]\nkk=[1.0,2.0]\n", "unknown entry stiffness.kk.*did you mean 'k'"),
    "string": (M2 + '[stiffness]\nk="stiff"\n', "stiffness.k = 'stiff'.*number"),
    "length": ("[motor]\nrotor_inertia=[1.0,1.0,1.0]\n[stiffness]\nk=[5.0,5.0]\n", "3 entries"),
    "table": ("[motors]\nrotor_inertia=[1.0]\n", r"unknown entry \[motors\].*did you mean 'motor'"),
    "negative": ("[motor]\nrotor_inertia=[1.0,-1.0]\n[stiffness]\nk=5.0\n", "rotor_inertia.*> 0"),
    "rotor string": ('[motor]\nrotor_inertia=["a"]\n', "motor.rotor_inertia"),
    "booleans": (M2 + "[stiffness]\nk=[true,true]\n", "stiffness.k.*not true/false"),
    "boolean rotor": ("[motor]\nrotor_inertia=[true,1.0]\n", "rotor_inertia.*not true/false"),
    "friction as a value": ('friction = "viscous"\n' + M2, r"\[friction\].*a table"),
    "list as a table": ("motor_friction = [1, 2]\n" + M2, r"\[motor_friction\].*a table"),
    "stiffness as a number": ("stiffness = 5\n" + M2, r"\[stiffness\].*a table"),
    "joints as a number": (M2 + "joints = 5\n[stiffness]\nk=5.0\n", "motor.joints.*joint names"),
    "tanh gamma string": (
        M2 + '[stiffness]\nk=5.0\n[friction]\nmodel="tanh"\ngamma="abc"\n',
        "friction.gamma.*number",
    ),
    "string boolean": (
        M2 + 'coupling="constant"\nrotor_on_link_inertia="false"\n[stiffness]\nk=[5.0,5.0]\n',
        "motor.rotor_on_link_inertia.*true or false",
    ),
    "cubic key": (
        '[motor]\nrotor_inertia=[1.0]\n[stiffness]\nmodel="cubic_soft_windup"\n'
        "a1=1\na2=5\nk_sw=1\nasw=3\n",
        "unknown entry stiffness.asw.*'a_sw'",
    ),
}


@pytest.mark.parametrize("case", list(TOML))
def test_motor_toml_mistakes_name_the_file_and_the_entry(tmp_path, case):
    text, match = TOML[case]
    p = tmp_path / f"{case.replace(' ', '_')}.toml"
    p.write_text(text)
    with pytest.raises(errors.MotorConfigError, match=match) as ei:
        fjmanip.load_motor_layer(p)
    assert str(p) in str(ei.value) and isinstance(ei.value, ValueError)


@pytest.mark.parametrize(
    ("controller", "match"),
    [
        (lambda t, m: 1 / 0 if t > 0.01 else np.zeros(2), "ZeroDivisionError"),
        (lambda t, m: ["a", "b"], "dtype <U1: it must be real numbers"),
        (lambda t, m: np.array([1 + 1j, 0]), "complex128: it must be real numbers"),
        (lambda t: np.zeros(2), "TypeError"),
    ],
    ids=["raises", "strings", "complex", "signature"],
)
def test_a_failing_controller_is_a_controller_error_with_the_partial_result(controller, match):
    with pytest.raises(errors.ControllerError, match=match) as ei:
        fjmanip.simulate("paper_two_link", controller, duration=0.1)
    exc = ei.value
    assert isinstance(exc, RuntimeError) and exc.__cause__ is not None
    assert exc.result.status == "failed" and len(exc.result) == round(exc.time / 1e-3)
    assert "at t = " in str(exc)


def test_a_plant_of_another_robot_is_refused():
    with pytest.raises(errors.ParameterError, match="built on the robot passed, 'ur5'"):
        fjmanip.simulate("ur5", paper_controller("dsac"), plant=paper_plant("nominal"))
    # the same arm loaded twice is the same arm
    r = fjmanip.simulate(
        fjmanip.load_robot("paper_two_link"), paper_controller("dsac"),
        plant=paper_plant("nominal"), duration=0.01,
    )  # fmt: skip
    assert r.status == "ok"


def test_a_link_without_inertial_is_refused_at_load(tmp_path):
    text = fjmanip.planar_chain_urdf([1.0, 1.0], [1.0, 1.0])
    i = text.rfind("<inertial>")
    j = text.find("</inertial>", i) + len("</inertial>")
    p = tmp_path / "massless.urdf"
    p.write_text(text[:i] + text[j:])
    with pytest.raises(
        errors.ParameterError, match=r"joints \['joint2'\] move nothing.*<inertial>"
    ):
        fjmanip.load_robot(p)


def test_a_controller_period_that_is_not_a_multiple_of_dt_gets_a_fix():
    ctrl = fjmanip.CallableController(lambda t, m: np.zeros(2), 1.5e-3)
    with pytest.raises(errors.ParameterError, match=r"use dt = 0.00075 s.*0.001 s or 0.002 s"):
        fjmanip.simulate("paper_two_link", ctrl, duration=0.1)


def test_a_run_too_large_for_memory_is_refused_before_allocating():
    with pytest.raises(errors.MemoryLimitError, match=r"TiB.*at most about \d+ samples fit") as ei:
        fjmanip.simulate("paper_two_link", paper_controller("dsac"), duration=1e9)
    assert isinstance(ei.value, MemoryError) and ei.value.needed > ei.value.available
    from fjmanip.loop.closed_loop import check_memory

    sizes = (10**8, 6, 6, 12, 12, 1e-3)
    with pytest.raises(errors.MemoryLimitError, match=r"log_every >= (\d+)") as ei:
        check_memory(sizes[0], 1, *sizes[1:], available=60 * 2**30)
    import re

    every = int(re.search(r"log_every >= (\d+)", str(ei.value)).group(1))
    assert every > 1
    check_memory(sizes[0], every, *sizes[1:], available=60 * 2**30)  # the advice fits


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"kv": [1.0, 2.0, 3.0]}, errors.DimensionError),
        ({"kv": np.ones((2, 2))}, errors.DimensionError),
        ({"q": [0.1]}, errors.DimensionError),
        ({"kv": "a"}, errors.ParameterError),
    ],
)
def test_stability_checks_refuse_wrong_shapes_consistently(kwargs, error):
    args = {"q": paper_initial_configuration(), "kv": 35.0, **kwargs}
    with pytest.raises(error):
        boundary_layer(paper_plant("nominal"), args["q"], args["kv"], omega_slow=10.0)
    qs = np.atleast_2d(args["q"])
    with pytest.raises(error):
        asp_along_path(paper_plant("nominal"), paper_output(), qs, args["kv"], omega_slow=10.0)


def test_asp_along_path_refuses_bad_configurations():
    with pytest.raises(errors.DimensionError, match="qs"):
        asp_along_path(
            paper_plant("nominal"), paper_output(), np.ones((3, 3)), 35.0, omega_slow=10.0
        )
    with pytest.raises(errors.ParameterError, match="qs"):
        asp_along_path(paper_plant("nominal"), paper_output(), [[0.1, "x"]], 35.0, omega_slow=10.0)


def test_a_run_through_a_singularity_warns_with_the_time():
    """No torque, the elbow thrown through q2 = 0 (the stretched arm): the branch flips."""
    q0 = paper_initial_configuration()  # q2 ≈ 0.28 rad at the square's first corner
    with pytest.warns(
        errors.SingularityWarning, match=r"passes through a singularity between t = "
    ):
        r = fjmanip.simulate(
            "paper_two_link", lambda t, m: np.zeros(2), duration=0.3, q0=q0, dq0=[0.0, -4.0]
        )
    assert r.status == "ok" and r.q[:, 1].min() < 0 < r.q[0, 1]


def test_the_singularity_check_reports_a_near_miss():
    from fjmanip.loop import warn_on_singularities

    link = paper_plant("nominal").link
    t = np.linspace(0.0, 1.0, 50)
    q = np.column_stack([np.zeros(50), np.linspace(0.5, 1e-5, 50)])
    res = fjmanip.SimulationResult({"t": t, "q": q})
    with pytest.warns(errors.SingularityWarning, match=r"comes near a singularity at t = 1\.000 s"):
        warn_on_singularities(paper_output(), link, res)
    far = fjmanip.SimulationResult({"t": t, "q": np.column_stack([np.zeros(50), np.full(50, 1.0)])})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_on_singularities(paper_output(), link, far)


def test_a_joint_space_output_has_no_singularity_to_look_for():
    """J_y = I: the check evaluates nothing (a kinematics that fails is never called)."""
    from fjmanip.loop import warn_on_singularities

    link = paper_plant("nominal").link
    t = np.linspace(0.0, 1.0, 50)
    q = np.column_stack([np.zeros(50), np.linspace(0.5, 1e-5, 50)])  # the near miss above
    res = fjmanip.SimulationResult({"t": t, "q": q})

    def never(i):
        raise AssertionError("evaluated")

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_on_singularities(fjmanip.JointSpaceOutput(n=2), link, res, kinematics=never)


def test_a_normal_run_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", errors.FjmanipWarning)
        fjmanip.simulate("paper_two_link", paper_controller("dsac"), duration=0.5)


def test_a_motor_file_for_another_arm_names_the_file_and_the_joints(tmp_path):
    p = tmp_path / "three.toml"
    p.write_text("[motor]\nrotor_inertia=[1.0,1.0,1.0]\n[stiffness]\nk=100.0\n")
    layer = fjmanip.load_motor_layer(p)
    assert layer.source == str(p)
    with pytest.raises(errors.DimensionError, match=r"three\.toml.*joint1, joint2"):
        fjmanip.FlexibleJointPlant(paper_plant("nominal").link, layer)


def test_documented_error_attributes_are_set():
    big = fjmanip.SquareTrajectory(30.0, 1.0)
    with pytest.raises(errors.WorkspaceError) as ei:
        fjmanip.simulate("paper_two_link", paper_controller("dsac"), trajectory=big)
    assert "reach" in ei.value.reason and ei.value.point is not None


def test_leaving_a_joint_limit_warns_with_the_joint_and_the_time(tmp_path):
    """A prismatic joint pushed past its URDF limits (±0.5 m)."""
    p = tmp_path / "slide.urdf"
    p.write_text(
        """<robot name="slide"><link name="base"/>
        <joint name="slider" type="prismatic"><parent link="base"/><child link="cart"/>
        <axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
        <link name="cart"><inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"""
    )
    link = fjmanip.load_robot(p)
    plant = fjmanip.FlexibleJointPlant(
        link, fjmanip.MotorLayer([0.1], fjmanip.LinearStiffness([100.0]))
    )
    out = fjmanip.JointSpaceOutput(alpha=1.0)
    traj = fjmanip.PolylineTrajectory([[0.0], [0.1]], durations=[1.0])
    ideal = fjmanip.IdealModel.second_order(1, 5.0, 1.0, 1.0)
    with pytest.warns(
        errors.JointLimitWarning, match=r"'slider' leaves its limits \[-0.5, 0.5\] m at t = "
    ):
        fjmanip.simulate(plant, lambda t, m: np.array([2.0]), output=out, trajectory=traj,
                         ideal_model=ideal, duration=2.0, q0=[0.0])  # fmt: skip


def test_the_memory_check_counts_the_controllers_logs():
    from fjmanip.controllers.base import LoopDimensions
    from fjmanip.loop.closed_loop import check_memory

    dsac = fjmanip.paper_controller("dsac")
    dims = LoopDimensions(2, 2, 4, 4, 1e-5, 6_000_000)  # the paper's 60 s at dt = 1e-5
    logs = dsac.log_bytes(dims)
    assert logs == 8 * 6_000_000 * (2 * 2 + 2 * 8)  # diag K_e, u, full K_x and K_u
    assert fjmanip.paper_controller("dmsac").log_bytes(dims) == 8 * 6_000_000 * 4
    sizes = (6_000_000, 1, 2, 2, 4, 4, 1e-5)
    fits = check_memory(*sizes, available=3 * 2**30)
    with pytest.raises(errors.MemoryLimitError, match="controller's logs"):
        check_memory(*sizes, available=int(1.25 * fits / 0.8), controller_bytes=30 * logs)


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["simulate", "planar_three_link", "--substeps", "0"], "substeps.*positive integer"),
        (["simulate", "planar_three_link", "--plant", "soft"], "--plant.*--motor"),
        (["simulate", "planar_three_link", "--trajectory", "ragged.csv"], "line 3: 3 values"),
        (["simulate", "planar_three_link", "--trajectory", "."], "trajectory.*CSV file.*directory"),
        (["simulate", "planar_three_link", "--trajectory", "none.csv"], "No such file"),
        (["simulate", "planar_three_link", "--trajectory", "binary.csv"], "trajectory.*CSV file"),
        (["campaign", "--study", "paper-stiffness", "--seed", "-1"], "seed is a whole number"),
        (["campaign", "--study", "paper-stiffness", "--workers", "0"], "give 1 or more"),
    ],
    ids=["substeps", "plant", "ragged", "directory", "missing", "binary", "seed", "workers"],
)
def test_cli_flags_that_do_not_apply_or_bad_files_exit_2_with_the_option(
    tmp_path, monkeypatch, capsys, argv, match
):
    from fjmanip.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "ragged.csv").write_text("t,x1,x2,x3\n0,0.1,0.2,0.3\n1,0.2,0.1\n")
    (tmp_path / "binary.csv").write_bytes(bytes(range(256)) * 4)
    with pytest.raises(SystemExit) as ei:
        code = main([*argv, "--out", str(tmp_path / "o")])
        raise SystemExit(code)
    assert ei.value.code == 2
    assert re.search(match, capsys.readouterr().err)


@pytest.mark.parametrize(
    ("inertial", "match"),
    [
        (
            '<mass value="1"/><inertia ixx="inf" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>',
            "must be finite",
        ),
        (
            '<mass value="-1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>',
            "a mass is >= 0",
        ),
        (
            '<mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0.3" ixz="0" iyz="0"/>',
            "negative principal moment",
        ),
        (
            '<mass value="x"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>',
            "not a number",
        ),
        (
            '<mass value="0"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>',
            "zero mass but rotational inertia",
        ),
    ],
    ids=["inf", "negative-mass", "not-psd", "not-a-number", "zero-mass-with-inertia"],
)
def test_impossible_inertials_are_refused_at_load_with_the_link(tmp_path, inertial, match):
    urdf = tmp_path / "bad.urdf"
    urdf.write_text(
        '<robot name="bad"><link name="base"/><link name="arm"><inertial>'
        f'<origin xyz="0 0 0"/>{inertial}</inertial></link>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    with pytest.raises(errors.RobotLoadError, match=match) as ei:
        fjmanip.load_robot(urdf)
    assert "link 'arm'" in str(ei.value) or match == "not a number"


def test_a_massless_link_with_inertia_welded_to_a_massive_one_loads(tmp_path):
    """Its inertia joins the body it is welded to (example-robot-data's Bolt has such feet)."""
    urdf = tmp_path / "welded.urdf"
    urdf.write_text(
        '<robot name="welded"><link name="base"/><link name="arm"><inertial>'
        '<mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>'
        '</inertial></link><link name="foot"><inertial><mass value="0"/>'
        '<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        '<joint name="weld" type="fixed"><parent link="arm"/><child link="foot"/></joint></robot>'
    )
    assert fjmanip.load_robot(urdf).model.nv == 1


@pytest.mark.parametrize(
    "k",
    [[500 + 300j, 600.0], [True, True], np.array([1.0, 2.0]) + 0j, np.array([True, False])],
    ids=["complex", "booleans", "complex array", "boolean array"],
)
def test_a_complex_or_boolean_parameter_is_refused_not_converted(k):
    """np.array(..., dtype=float) would drop the imaginary part and read True as 1."""
    with pytest.raises(errors.ParameterError, match="not booleans or complex"):
        fjmanip.LinearStiffness(k)


@pytest.mark.parametrize(
    ("args", "match"),
    [(["--cycles", "0"], "--cycles"), (["--cycles", "100000000"], "--cycles.*at most"),
     (["--period", "nan"], "--period")],
    ids=["no cycle", "too many cycles", "nan period"],
)  # fmt: skip
def test_excite_refuses_an_impossible_length_before_any_design(tmp_path, capsys, args, match):
    from fjmanip.cli import main

    rc = main(["excite", "paper_two_link", "--out", str(tmp_path / "x.csv"), *args])
    assert rc == 2 and re.search(match, capsys.readouterr().err)


def test_excite_into_a_missing_folder_is_refused_before_the_design(tmp_path, capsys):
    from fjmanip.cli import main

    rc = main(["excite", "paper_two_link", "--out", str(tmp_path / "nowhere" / "x.csv")])
    assert rc == 2 and "--out" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("controller", "options", "named"),
    [("dmsac", {"log_every": 10}, "log_every"),
     ("dmsac", {"divergence_limit": 1e-9}, "divergence_limit"),
     ("dsac", {"dq0": [0.1, 0.0]}, "dq0"), ("dsac", {"qm0": [0.1, 0.0]}, "qm0"),
     ("dsac", {"x_m0": [0.0] * 4}, "x_m0"), ("dsac", {"preset": "paper"}, "preset"),
     (paper_controller("dsac"), {"gravity": True}, "gravity"),
     (paper_controller("dsac"), {"motor": "/nonexistent/motor.toml"}, "motor")],
    ids=["log_every", "divergence_limit", "dq0", "qm0", "x_m0", "preset", "gravity", "motor"],
)  # fmt: skip
def test_an_option_the_path_cannot_use_is_refused_by_name(controller, options, named):
    """They were dropped without a word: 500 samples and ok with log_every=10."""
    with pytest.raises(errors.ParameterError, match=rf"parameter '{named}'.*left out"):
        fjmanip.simulate("paper_two_link", controller, duration=0.5, **options)


@pytest.mark.parametrize(
    ("options", "match"),
    [({"dt": "fast"}, "'dt' = 'fast'.*a number of seconds"),
     ({"duration": float("nan")}, "'duration' = nan.*finite and > 0"),
     ({"duration": 0.0}, "'duration' = 0.0"), ({"duration": float("inf")}, "'duration' = inf"),
     ({"dt": float("nan")}, "'dt' = nan"), ({"dt": 2.0, "duration": 1.0}, "at least one sample")],
    ids=["dt string", "duration nan", "duration 0", "duration inf", "dt nan", "dt > duration"],
)  # fmt: skip
def test_impossible_times_are_refused_naming_dt_or_duration(options, match):
    with pytest.raises(errors.ParameterError, match=match):
        fjmanip.simulate("paper_two_link", "dsac", **options)


def test_an_inertia_that_breaks_the_triangle_inequality_loads_with_a_warning(tmp_path):
    """Real robots' URDFs carry them (the PR2's, Romeo's): named, not refused."""
    urdf = tmp_path / "cad.urdf"
    urdf.write_text(
        '<robot name="cad"><link name="base"/><link name="forearm"><inertial>'
        '<mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.05" ixy="0" ixz="0" iyz="0"/>'
        '</inertial></link><joint name="j1" type="revolute"><parent link="base"/>'
        '<child link="forearm"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    with pytest.warns(errors.InertiaWarning, match="'forearm'.*triangle inequality") as rec:
        link = fjmanip.load_robot(urdf)
    assert link.model.nv == 1
    (w,) = [r.message for r in rec if isinstance(r.message, errors.InertiaWarning)]
    assert w.link == "forearm" and w.moments == pytest.approx((0.01, 0.01, 0.05))


@pytest.mark.parametrize(
    ("inertial", "joint_parent", "says"),
    [('iyy="abc"', "base", "not a number"), ('iyy="1"', "nothere", "parent link .nothere.")],
    ids=["bad number", "missing link"],
)
def test_urdf_problems_are_one_line_without_the_parsers_own_output(
    tmp_path, capfd, inertial, joint_parent, says
):
    """urdfdom's C++ lines (on the process's stderr) never reach the user beside ours."""
    urdf = tmp_path / "bad.urdf"
    urdf.write_text(
        '<robot name="bad"><link name="base"/><link name="arm"><inertial><mass value="1"/>'
        f'<inertia ixx="1" {inertial} izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        f'<joint name="j1" type="revolute"><parent link="{joint_parent}"/><child link="arm"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    with pytest.raises(errors.RobotLoadError, match=says):
        fjmanip.load_robot(urdf)
    captured = capfd.readouterr()
    assert "urdfdom" not in captured.err and "link.cpp" not in captured.err


def test_a_motor_file_that_is_not_utf8_is_refused_naming_the_file(tmp_path):
    p = tmp_path / "bytes.toml"
    p.write_bytes(M2.encode() + b"[stiffness]\nk=5.0\n# \xff\n")
    with pytest.raises(errors.MotorConfigError, match=r"UTF-8") as ei:
        fjmanip.load_motor_layer(p)
    assert str(p) in str(ei.value)


def test_a_stiffness_that_overflows_the_design_is_named_not_a_linalg_error(tmp_path):
    p = tmp_path / "huge.toml"
    p.write_text(M2 + "[stiffness]\nk=1e300\n")
    with pytest.raises(errors.ParameterError, match=r"'stiffness'.*finite in float64.*--motor"):
        fjmanip.simulate("paper_two_link", "dsac", motor=str(p), duration=0.5)


def test_a_scalar_rotor_inertia_beside_per_joint_entries_is_put_on_each_joint(tmp_path):
    """A valid file was refused as '1 entries': the lists say how many joints there are."""
    p = tmp_path / "scalar.toml"
    p.write_text("[motor]\nrotor_inertia = 0.5\n[stiffness]\nk = [500.0, 600.0]\n")
    layer = fjmanip.load_motor_layer(p)
    assert list(layer.rotor_inertia) == [0.5, 0.5] and list(layer.stiffness.k) == [500.0, 600.0]
    p.write_text("[motor]\nrotor_inertia = 0.5\n[stiffness]\nk = [5.0, 6.0]\n[friction]\n"
                 'model = "viscous"\nb = [1.0, 2.0, 3.0]\n')  # fmt: skip
    with pytest.raises(errors.MotorConfigError, match=r"\[2, 3\].*one length"):  # they disagree
        fjmanip.load_motor_layer(p)
