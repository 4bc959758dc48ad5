"""The command line: `fjmanip paper` writes results, figures and summary.json."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import fjmanip
from fjmanip.arm_run import EXIT_CODES
from fjmanip.cli import main
from fjmanip.paper.benchmark import ALL_CASES, parse_cases


def test_parse_cases():
    assert parse_cases(None) == list(ALL_CASES) and len(ALL_CASES) == 6
    assert parse_cases(["nominal-dsac"]) == [("nominal", "dsac")]
    assert parse_cases(["soft"]) == [("soft", "dmsac"), ("soft", "dsac")]
    assert parse_cases(["dsac"]) == [(p, "dsac") for p in ("nominal", "soft", "nonlinear")]
    assert parse_cases(["nonlinear:consistent-dsac"]) == [("nonlinear:consistent", "dsac")]
    assert parse_cases(["rigid"]) == [("rigid", "dmsac"), ("rigid", "dsac")]
    with pytest.raises(ValueError):
        parse_cases(["stiff-dsac"])


def test_paper_command_writes_summary(tmp_path, capsys):
    rc = main(
        [
            "paper",
            "--out",
            str(tmp_path),
            "--cases",
            "nominal-dmsac",
            "soft-dsac",
            "--duration",
            "1.5",
        ]
    )
    assert rc == 0
    out = capsys.readouterr().out
    assert "paper" in out and "nominal dmsac" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert {"cases", "versions"} <= set(summary)
    case = summary["cases"][0]
    assert case["plant"] == "nominal" and case["controller"] == "dmsac"
    assert case["status"] == "ok" and case["diverged_at_s"] is None
    assert len(case["peak_torque_Nm"]) == 2 and len(case["peak_torque_after_1s_Nm"]) == 2
    assert len(case["overshoot_m"]) == 3 and isinstance(case["rms_error_m"], float)
    assert case["paper"]["peak_torque_Nm"] == [56.0, 32.0]
    assert case["gains"] == "paper" and summary["settings"]["gains"] == "paper"
    assert (tmp_path / "nominal_dmsac.npz").is_file()
    for fig in ("path", "torque", "K_e"):
        assert (tmp_path / f"nominal_dmsac_{fig}.png").stat().st_size > 10_000
    assert (tmp_path / "soft_dsac_K_x.png").is_file()


def test_bad_case_is_a_clean_error(tmp_path, capsys):
    assert main(["paper", "--out", str(tmp_path), "--cases", "wobbly"]) == 2
    assert "fjmanip: error" in capsys.readouterr().err


def test_console_script_entry_point():
    r = subprocess.run(
        [sys.executable, "-m", "fjmanip", "robots"], capture_output=True, text=True, check=True
    )
    assert "paper_two_link" in r.stdout and "ur5" in r.stdout


def test_simulate_command_writes_a_result(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["simulate", "paper_two_link", "--controller", "dmsac", "--duration", "0.2"]
    assert main([*args, "--out", str(out), "--quiet", "--no-figures"]) == 0
    assert "ok; peak effort joint1" in capsys.readouterr().out
    from fjmanip import SimulationResult

    assert len(SimulationResult.load(out / "result.npz")) == 200
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and "paper" in summary["gains"]


def test_simulate_any_arm_designs_runs_and_summarises(tmp_path, capsys):
    urdf = fjmanip.write_planar_chain(tmp_path / "c3.urdf", [0.5, 0.4, 0.3], [2.0, 1.5, 1.0])
    out = tmp_path / "c3"
    argv = ["simulate", str(urdf), "--out", str(out), "--quiet"]
    assert main([*argv, "--controller", "dmsac", "--gravity"]) == 0
    s = json.loads((out / "summary.json").read_text())
    for key in ("status", "diverged_at_s", "rms_error_after_transient",
                "max_error_after_transient", "travel", "units", "peak_effort", "effort_units",
                "joint_limits", "substeps", "gains", "checks", "end_to_end_s"):  # fmt: skip
        assert key in s, key
    assert s["status"] == "ok" and s["diverged_at_s"] is None and s["checks"]["verified"]
    assert set(s["units"].values()) == {"rad"} and list(s["travel"]) == ["q1", "q2", "q3"]
    assert set(s["effort_units"].values()) == {"N·m"} and s["joint_limits"] == []
    assert {"epsilon", "fastest_mode_rad_s", "nyquist_rad_s"} <= set(s["checks"])
    assert s["law"] == "dmsac" and "gamma_ie" in s["gains"]
    assert (out / "run_components.png").exists() and (out / "result.npz").exists()


def test_simulate_takes_any_law_each_designed_on_dmsacs_arm(tmp_path, capsys):
    out = tmp_path / "pbc"
    argv = ["simulate", "paper_two_link", "--out", str(out), "--quiet", "--no-figures"]
    code = main([*argv, "--controller", "torque_pbc", "--duration", "4"])
    s = json.loads((out / "summary.json").read_text())
    assert code == EXIT_CODES[s["status"]] and s["law"] == "torque_pbc"
    assert s["gains"] is None and s["controller"]["type"] == "TorqueFeedbackPBC"
    assert s["output"] == "joint"  # designed on the arm, not the paper's preset
    with pytest.raises(SystemExit):
        main([*argv, "--controller", "pid"])
    assert "invalid choice: 'pid'" in capsys.readouterr().err


@pytest.mark.parametrize("robot", ["paper_two_link", "planar_three_link"])
def test_simulate_on_a_free_floating_base_reports_the_base_reaction(robot, tmp_path, capsys):
    """The paper's path and the designed path both summarise the base and draw it."""
    out = tmp_path / robot
    argv = ["simulate", robot, "--base", "free-floating:500", "--duration", "1.0"]
    rc = main([*argv, "--out", str(out), "--quiet"])
    s = json.loads((out / "summary.json").read_text())
    # a 1 s run cannot meet a design made for a longer one: said, not passed off as ok
    assert rc == EXIT_CODES[s["status"]] and s["status"] in ("ok", "unverified")
    for key in ("rms_error_after_transient", "travel", "units", "peak_effort", "joint_limits"):
        assert key in s, key
    base = s["base"]
    assert f"base turned up to {base['attitude_peak_deg']:.3g} deg" in capsys.readouterr().out
    assert base["mode"] == "free-floating" and base["spacecraft"]["mass"] == 500.0
    res = fjmanip.SimulationResult.load(out / "result.npz")
    from fjmanip.result.base_motion import base_motion

    assert base["attitude_peak_deg"] == pytest.approx(base_motion(res)["attitude_deg"])
    assert base["attitude_peak_deg"] > 0.0 and base["root_drift_m"] > 0.0
    assert (out / "run_base.png").exists() and (out / "run_inertial_path.png").exists()
    fixed = tmp_path / "fixed"
    assert main(["simulate", robot, "--duration", "0.2", "--out", str(fixed), "--quiet",
                 "--no-figures"]) == 0  # fmt: skip
    assert json.loads((fixed / "summary.json").read_text())["base"] == {"mode": "fixed"}


def test_simulate_task_space_output_must_be_square(tmp_path, capsys):
    argv = ["simulate", "ur5", "--output", "task:x,y", "--out", str(tmp_path / "u")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "m = 2, expected m = 6" in err and "lock joints" in err
    assert main(["simulate", "ur5", "--output", "cartesian", "--out", str(tmp_path)]) == 2
    assert "'joint' or 'task:'" in capsys.readouterr().err


def test_simulate_reads_a_waypoint_file(tmp_path):
    urdf = fjmanip.write_planar_chain(tmp_path / "c2.urdf", [0.5, 0.5], [2.0, 1.0])
    csv = tmp_path / "path.csv"
    csv.write_text("t,q1,q2\n0,0.3,0.5\n2,0.5,0.3\n4,0.3,0.5\n")
    out = tmp_path / "w"
    argv = ["simulate", str(urdf), "--trajectory", str(csv), "--out", str(out), "--quiet",
            "--no-figures"]  # fmt: skip
    assert main(argv) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["duration_s"] == pytest.approx(6.0)  # the path's 4 s + 2 s
    assert s["travel"]["q1"] == pytest.approx(0.2)


def test_leaky_variant_is_named_and_differs_only_in_sigma_e():
    from fjmanip.paper import leaky_gains, paper_dmsac_gains, paper_dsac_gains

    for name, paper in (("dsac", paper_dsac_gains()), ("dmsac", paper_dmsac_gains())):
        leaky = leaky_gains(name).to_dict()
        ref = paper.to_dict()
        assert leaky.pop("sigma_e") == [0.3] and ref.pop("sigma_e") != [0.3]
        assert leaky == ref


def test_version_and_help_have_no_raw_markup(capsys):
    with pytest.raises(SystemExit) as ei:
        main(["--version"])
    assert ei.value.code == 0
    import fjmanip

    assert capsys.readouterr().out.strip() == f"fjmanip {fjmanip.__version__}"
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    assert "``" not in text and ":func:" not in text
    for sub in ("paper", "simulate"):
        with pytest.raises(SystemExit):
            main([sub, "--help"])
        text = capsys.readouterr().out
        assert "``" not in text
        assert "s (default" in text  # times carry their unit


@pytest.mark.parametrize("where", ["file", "proc"])
def test_unwritable_output_is_one_clean_line_before_running(tmp_path, capsys, where):
    target = tmp_path / "a_file"
    target.write_text("x")
    out = str(target) if where == "file" else "/proc/fjmanip-results"
    assert main(["paper", "--out", out, "--cases", "nominal-dsac", "--duration", "0.5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("fjmanip: error: cannot write to")
    res = str(target / "r.npz") if where == "file" else "/proc/r.npz"
    assert main(["simulate", "paper_two_link", "--out", res, "--duration", "0.1"]) == 2
    assert "cannot write to" in capsys.readouterr().err


def test_diverged_rows_print_the_time_not_the_blow_up():
    from fjmanip.paper.benchmark import format_table, run_case

    o = run_case("soft", "dsac", duration=1.0)
    o.result.status, o.result.diverged_at = "diverged", 0.75  # a diverged case's row
    row = format_table([o]).splitlines()[1]
    assert "diverged at 0.75 s" in row and "e+" not in row and "—" in row


def test_ctrl_c_keeps_and_summarises_the_finished_cases(tmp_path):
    import os
    import signal

    cmd = [sys.executable, "-m", "fjmanip", "paper", "--out", str(tmp_path), "--no-figures"]
    cmd += ["--cases", "nominal-dmsac", "soft-dsac", "nonlinear-dsac", "--duration", "40"]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    for line in proc.stderr:  # the progress lines are logged to standard error
        if "[1/3]" in line and " in " in line:  # the first case finished
            proc.send_signal(signal.SIGINT)
            break
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    lines = [ln for ln in err.strip().splitlines() if not ln.startswith("[")]
    assert len(lines) == 1 and "interrupted" in lines[0] and "summary.json" in lines[0], err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["interrupted"] is True and 1 <= len(summary["cases"]) < 3
    assert summary["cases"][0]["plant"] == "nominal"


def test_the_paper_summary_as_a_table(tmp_path):
    pytest.importorskip("pandas")
    from fjmanip.paper import run_paper, summary_to_pandas

    summary = run_paper(tmp_path, [("nominal", "dsac"), ("soft", "dmsac")], figures=False,
                        log=lambda _: None, duration=1.0)  # fmt: skip
    frame = summary_to_pandas(summary)
    assert list(frame["plant"]) == ["nominal", "soft"] and len(frame) == 2
    assert frame.loc[0, "paper_peak_torque_Nm_1"] == 98.8
    assert frame.loc[0, "peak_torque_Nm_1"] == summary["cases"][0]["peak_torque_Nm"][0]
    assert frame.attrs["settings"]["gains"] == "paper"
    frame2 = summary_to_pandas(json.loads((tmp_path / "summary.json").read_text()))
    assert list(frame2.columns) == list(frame.columns)  # the file gives the same table
    assert (frame2["rms_error_m"] == frame["rms_error_m"]).all()


def test_compare_command_writes_its_table_and_figures(tmp_path, capsys):
    argv = ["compare", "--out", str(tmp_path), "--duration", "3", "--scenarios", "nominal",
            "saturation", "--controllers", "dmsac", "model_based"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "| saturation | model_based | ok |" in out
    summary = json.loads((tmp_path / "compare.json").read_text())
    assert [(r["scenario"], r["controller"]) for r in summary["rows"]] == [
        ("nominal", "dmsac"), ("nominal", "model_based"),
        ("saturation", "dmsac"), ("saturation", "model_based"),
    ]  # fmt: skip
    sat = summary["rows"][2]
    assert max(sat["peak_torque_Nm"]) <= 30.0 + 1e-9  # the scenario's limit acted
    assert all(r["reproducible"] and r["settled"] for r in summary["rows"])  # rerun, nudged
    assert (tmp_path / "compare_saturation.png").stat().st_size > 10_000
    assert (tmp_path / "compare.md").read_text().startswith("| scenario |")
    assert main(["compare", "--out", str(tmp_path), "--scenarios", "moon"]) == 2
    assert "scenarios" in capsys.readouterr().err


def test_campaign_command_runs_and_resumes(tmp_path, capsys):
    argv = ["campaign", "--study", "paper-montecarlo", "--out", str(tmp_path), "--duration", "1",
            "--samples", "2", "--workers", "1"]  # fmt: skip
    from fjmanip.campaign.studies import STUDIES

    runs = 2 * len(STUDIES["paper-montecarlo"](1.0, 2, 0)[1].grid["controller"])  # 2 a law
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "| dsac | 2/2 |" in out and f"{runs} runs computed, 0 already done" in out
    folder = tmp_path / "paper-montecarlo"
    for name in ("table.csv", "summary.md", "paper-montecarlo_stiffness_scale.png"):
        assert (folder / name).is_file()
    assert main(argv) == 0
    assert f"0 runs computed, {runs} already done" in capsys.readouterr().out


def test_joint_lists_do_not_swallow_the_robot(tmp_path):
    out = tmp_path / "p"
    argv = ["simulate", "--lock", "panda_joint7", "panda", "--duration", "0.3"]
    rc = main([*argv, "--out", str(out), "--quiet", "--no-figures"])
    s = json.loads((out / "summary.json").read_text())
    assert rc == EXIT_CODES[s["status"]] and s["n_joints"] == 6 and s["robot"] == "panda"
    assert "panda_joint7" not in s["joints"]


def test_an_arm_of_a_humanoid_by_chain_or_keep(tmp_path, capsys):
    for sel in (["--chain", "torso_2_link:arm_left_7_link"], ["--keep", "arm_left_?_joint"]):
        out = tmp_path / sel[0].strip("-")
        rc = main(["simulate", "talos_reduced", *sel, "--duration", "0.3", "--out", str(out),
                   "--quiet", "--no-figures"])  # fmt: skip
        s = json.loads((out / "summary.json").read_text())
        assert rc == EXIT_CODES[s["status"]], capsys.readouterr().err
        assert s["joints"] == [f"arm_left_{i}_joint" for i in range(1, 8)]
        assert s["urdf"].endswith("talos_reduced.urdf")
        link = fjmanip.load_robot(s["urdf"], actuated_joints=s["joints"])
        # the kept chain's tip (or TIP_FRAME): moved by its last joint
        assert link.model.frames[link.frame_id(s["end_effector"])].parentJoint == 7
    assert s["end_effector"] != "arm_left_7_link"  # --keep: down to the tool flange


def test_robots_lists_every_example_robot_with_its_chains(capsys):
    assert main(["robots"]) == 0
    text = capsys.readouterr().out
    assert "talos_reduced: 32 joints; " in text and "torso_2_link:gripper_left" in text
    assert main(["robots", "baxter"]) == 0
    text = capsys.readouterr().out
    assert "--chain base:left_wrist  (7 joints: left_s0, left_s1" in text


def test_a_prismatic_joint_is_reported_in_metres_and_newtons(tmp_path, capsys):
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(
        '<robot name="slider"><link name="base"/><link name="cart"><inertial><mass value="2"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="slide" type="prismatic"><parent link="base"/><child link="cart"/>'
        '<axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="1"/></joint>'
        "</robot>"
    )
    out = tmp_path / "s"
    main(["simulate", str(urdf), "--duration", "2", "--out", str(out), "--quiet", "--no-figures"])
    s = json.loads((out / "summary.json").read_text())
    assert s["units"] == {"q1": "m"} and s["effort_units"] == {"slide": "N"}
    assert "slide" in capsys.readouterr().out.split("peak effort")[1].split(" N;")[0]


def test_replays_and_frames_of_an_arm_given_by_its_urdf_path(tmp_path):
    urdf = fjmanip.write_planar_chain(tmp_path / "c2.urdf", [0.5, 0.4], [2.0, 1.0])
    out = tmp_path / "run"
    main(["simulate", str(urdf), "--duration", "1", "--out", str(out), "--quiet",
          "--no-figures"])  # fmt: skip
    res = fjmanip.SimulationResult.load(out / "result.npz")
    assert res.metadata["plant"]["urdf"] == str(urdf)
    assert main(["animate", str(out / "result.npz"), str(tmp_path / "f.png"), "--at", "0.5"]) == 0
    assert (tmp_path / "f.png").stat().st_size > 5_000


def test_a_design_that_misses_its_target_is_not_ok_and_exits_non_zero(tmp_path, capsys):
    """A fast jump the arm cannot follow within 4 % of its travel: unverified, exit 3."""
    jump = tmp_path / "jump.csv"
    jump.write_text("0,0,0,0\n0.3,0.4,-0.4,0.4\n3.0,0.41,-0.41,0.41\n")
    out = tmp_path / "jump"
    argv = ["simulate", "planar_three_link", "--trajectory", str(jump), "--out", str(out)]
    assert main([*argv, "--quiet", "--no-figures"]) == 3
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "unverified" and s["simulation_status"] == "ok"
    assert not s["checks"]["verified"] and "did not verify" in s["checks"]["flags"][0]
    assert max(s["rms_error_share_of_travel"].values()) > s["checks"]["target_rms_share"]
    captured = capsys.readouterr()
    assert "planar_three_link dsac: unverified;" in captured.out
    assert "fjmanip: unverified: the gain design did not verify" in captured.err


def test_cards_are_listed_printed_and_put_on_an_arm(tmp_path, capsys):
    assert main(["cards"]) == 0
    listed = capsys.readouterr().out
    assert "quanser_rotflex:" in listed and "walkman_big:" in listed
    assert main(["cards", "manutec_r3_axis1"]) == 0
    assert "[card]" in capsys.readouterr().out
    assert main(["cards", "no_such_card"]) == 2
    assert "quanser_rotflex" in capsys.readouterr().err  # the known ones, listed
    out = tmp_path / "card"
    argv = ["simulate", "planar_three_link", "--motor", "quanser_rotflex", "--out", str(out),
            "--quiet", "--no-figures"]  # fmt: skip
    assert main(argv) == 0
    result = fjmanip.SimulationResult.load(out / "result.npz")
    assert result.metadata["plant"]["rotor_inertia"] == [0.0021] * 3
    assert result.metadata["plant"]["gear_ratio"] == [70.0] * 3
    assert np.array_equal(result.signal("motor_angle"), 70.0 * result.signal("qm"))
    capsys.readouterr()
    assert main(["simulate", "planar_three_link", "--motor", "quanser_rotflex,walkman_big",
                 "--out", str(tmp_path / "bad"), "--quiet"]) == 2  # fmt: skip
    assert "one card for every joint, or one per joint" in capsys.readouterr().err


def test_excite_then_identify_from_the_command_line(tmp_path, capsys):
    """The loop: design an excitation, run it, log it, identify, validate, write a card."""
    from fjmanip.identify import log_from_result, write_drive_log
    from fjmanip.robot.chain import planar_chain_urdf

    urdf = tmp_path / "rotflex.urdf"
    urdf.write_text(planar_chain_urdf([0.3], [3 * 0.0059 / 0.09], name="rotflex"))
    excitation = tmp_path / "x.csv"
    assert main(["excite", str(urdf), "--motor", "quanser_rotflex", "--out", str(excitation),
                 "--period", "5", "--harmonics", "3", "--amplitude", "0.6",
                 "--rate-limit", "3"]) == 0  # fmt: skip
    assert "within the limits: True" in capsys.readouterr().out
    run = tmp_path / "run"
    main(["simulate", str(urdf), "--motor", "quanser_rotflex", "--trajectory", str(excitation),
          "--out", str(run), "--quiet", "--no-figures"])  # fmt: skip
    res = fjmanip.SimulationResult.load(run / "result.npz")
    log = write_drive_log(log_from_result(res, encoder_resolution=2 * np.pi / 4096,
                                          torque_noise=1e-3, gear_ratio=70, seed=1),
                          tmp_path / "log.csv")  # fmt: skip
    out = tmp_path / "id"
    rc = main(["identify", str(log), "--robot", str(urdf), "--model", "", "--out", str(out),
               "--validate", str(log), "--cutoff", "10", "--gear-ratio", "70"])  # fmt: skip
    printed = capsys.readouterr().out
    assert rc == 0 and "stiffness 1.6" in printed and "validation on" in printed
    card = fjmanip.load_motor_layer(out / "card.toml")
    assert abs(float(card.stiffness.k[0]) - 1.61) < 0.02 * 1.61
    assert float(card.gear_ratio[0]) == 70.0 and (out / "identify.png").exists()
    report = json.loads((out / "report.json").read_text())
    assert report["identified"] and "validation" in report
    # asking for friction this drive does not have: named, no card, exit 3
    rc = main(["identify", str(log), "--robot", str(urdf), "--out", str(tmp_path / "id2"),
               "--cutoff", "10"])  # fmt: skip
    assert rc == 3 and "not identified: joint1.link_coulomb_pos" in capsys.readouterr().err
    assert not (tmp_path / "id2" / "card.toml").exists()
    # a log of the motor's own encoder and torque, read with --motor-side
    from fjmanip.identify import DriveLog, read_drive_log

    lg = read_drive_log(log)
    motor = DriveLog(lg.t, lg.joints, lg.q, lg.qm * 70.0, lg.tau / 70.0, None, "motor side")
    mlog = write_drive_log(motor, tmp_path / "motor_log.csv")
    assert main(["identify", str(mlog), "--robot", str(urdf), "--model", "", "--out",
                 str(tmp_path / "id3"), "--cutoff", "10", "--gear-ratio", "70",
                 "--motor-side"]) == 0  # fmt: skip
    again = fjmanip.load_motor_layer(tmp_path / "id3" / "card.toml")
    assert float(again.stiffness.k[0]) == pytest.approx(float(card.stiffness.k[0]), rel=1e-9)


def test_alpha_on_the_papers_own_case_is_refused_not_ignored(tmp_path, capsys):
    """The paper's case keeps its α with its gains: an --alpha there would be dropped."""
    assert main(["simulate", "paper_two_link", "--alpha", "nan", "--out", str(tmp_path),
                 "--quiet"]) == 2  # fmt: skip
    assert "--alpha" in capsys.readouterr().err


def test_simulate_on_motor_encoders_says_what_the_controller_measured(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["simulate", "paper_two_link", "--duration", "0.3", "--sensors", "motor-encoders"]
    assert main([*args, "--out", str(out), "--quiet", "--no-figures"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sensors"] == {"spec": "motor-encoders+estimated+nicosia-tomei",
                                  "estimator": "nicosia-tomei"}  # fmt: skip
    bad = [*args[:-1], "motor-encoders+differences", "--out", str(out), "--quiet"]
    assert main(bad) == 2
    err = capsys.readouterr().err
    assert "'--sensors'" in err and "both encoders" in err


def test_observer_start_sets_the_observers_first_prediction_and_names_its_option(tmp_path, capsys):
    """``--observer-start``: the observer behind ``--sensors`` starts where it says; a start
    of the wrong size, or without an observer, is refused naming the option."""
    import fjmanip

    z0 = fjmanip.paper.paper_initial_configuration()
    start = ",".join(str(v) for v in [*z0, *z0, 0, 0, 0, 0])
    base = ["simulate", "paper_two_link", "--duration", "0.2", "--quiet", "--no-figures"]
    out = tmp_path / "run"
    args = [*base, "--sensors", "motor-encoders", "--out", str(out)]
    assert main([*args, f"--observer-start={start}"]) == 0  # "=": the start begins with "-"
    res = fjmanip.SimulationResult.load(out / "result.npz")
    assert res.metadata["sensors"]["observer_initial"] == pytest.approx([*z0, *z0, 0, 0, 0, 0])
    for bad, why in (("0,0,0,0", "8 numbers"), ("a,b", "comma-separated numbers")):
        assert main([*args, "--observer-start", bad]) == 2
        err = capsys.readouterr().err
        assert "'--observer-start'" in err and why in err
    assert main([*base, "--out", str(out), f"--observer-start={start}"]) == 2
    assert "--sensors" in capsys.readouterr().err


def test_a_second_simulation_on_a_busy_folder_is_refused_at_once(tmp_path, capsys):
    """Two runs on one --out mixed their files; the second is refused, naming the first."""
    import os

    from fjmanip.io import folder_lock

    out = tmp_path / "run"
    out.mkdir()
    with folder_lock(out, ".simulate.lock", "simulation"):  # a run in progress
        rc = main(["simulate", "paper_two_link", "--duration", "0.5", "--no-figures",
                   "--out", str(out), "--quiet"])  # fmt: skip
        err = capsys.readouterr().err
    assert rc == 2 and f"process {os.getpid()}" in err and "--out" in err
    assert not (out / "result.npz").exists()
    assert main(["simulate", "paper_two_link", "--duration", "0.5", "--no-figures", "--out",
                 str(out), "--quiet"]) == 0  # free again  # fmt: skip
