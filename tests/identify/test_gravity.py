"""Gravity in drive identification: ``--gravity``, read back from a result, and flagged."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fjmanip
from fjmanip.cli import main
from fjmanip.identify import log_from_result, write_drive_log
from fjmanip.robot.chain import planar_chain_urdf


@pytest.fixture(scope="module")
def gravity_run(tmp_path_factory):
    """The ROTFLEX link swinging in a vertical plane, run under gravity, and its CSV log."""
    d = tmp_path_factory.mktemp("gravity")
    text = planar_chain_urdf([0.3], [3 * 0.0059 / 0.09], name="rotflex_vertical")
    urdf = d / "vertical.urdf"
    urdf.write_text(text.replace('<axis xyz="0.0 0.0 1.0"/>', '<axis xyz="0.0 1.0 0.0"/>'))
    x = d / "x.csv"
    excite = ["excite", str(urdf), "--motor", "quanser_rotflex", "--out", str(x), "--period",
              "5", "--harmonics", "3", "--amplitude", "0.6", "--rate-limit", "3"]  # fmt: skip
    assert main(excite) == 0
    run = d / "run"
    main(["simulate", str(urdf), "--motor", "quanser_rotflex", "--trajectory", str(x),
          "--gravity", "--out", str(run), "--quiet", "--no-figures"])  # fmt: skip
    res = fjmanip.SimulationResult.load(run / "result.npz")
    assert np.linalg.norm(res.metadata["plant"]["gravity"]) > 9.0
    log = write_drive_log(log_from_result(res, encoder_resolution=2 * np.pi / 4096,
                                          torque_noise=1e-3, gear_ratio=70, seed=1),
                          d / "log.csv")  # fmt: skip
    return str(urdf), run / "result.npz", log, x


def _identify(args, out, model=""):
    return main(
        ["identify", *map(str, args), "--model", model, "--cutoff", "10", "--out", str(out)]
    )


def test_a_log_under_gravity_fitted_without_it_is_flagged_naming_the_option(
    gravity_run, tmp_path, capsys
):
    urdf, _, log, _ = gravity_run
    rc = _identify([log, "--robot", urdf, "--gear-ratio", "70"], tmp_path / "off")
    err = capsys.readouterr().err
    assert rc == 3 and "add --gravity" in err
    report = json.loads((tmp_path / "off" / "report.json").read_text())
    assert report["gravity_source"] == "off" and report["warnings"]


def test_gravity_from_the_command_line_identifies_the_drive(gravity_run, tmp_path, capsys):
    urdf, _, log, _ = gravity_run
    rc = _identify([log, "--robot", urdf, "--gear-ratio", "70", "--gravity"], tmp_path / "on")
    assert rc == 0, capsys.readouterr().err
    card = fjmanip.load_motor_layer(tmp_path / "on" / "card.toml")
    assert float(card.stiffness.k[0]) == pytest.approx(1.61, rel=0.02)
    assert float(card.rotor_inertia[0]) == pytest.approx(0.0021, rel=0.03)


def test_gravity_is_read_back_from_a_results_metadata(gravity_run, tmp_path, capsys):
    urdf, result, _, _ = gravity_run
    assert _identify([result, "--robot", urdf], tmp_path / "npz") == 0, capsys.readouterr().err
    report = json.loads((tmp_path / "npz" / "report.json").read_text())
    assert report["gravity_source"] == "the logs' own metadata"
    card = fjmanip.load_motor_layer(tmp_path / "npz" / "card.toml")
    assert float(card.stiffness.k[0]) == pytest.approx(1.61, rel=0.02)


def test_the_identified_card_simulates_at_the_default_settings(gravity_run, tmp_path, capsys):
    """Its v_ε comes from the data (the encoders' noise through the filter), not 1e-3.

    The drive: the Quanser card with link- and motor-side Coulomb–viscous friction, run
    under a motor-side PD (an identification experiment's controller) on the excitation.
    """
    urdf, _, _, x = gravity_run
    from fjmanip.motor.cards import card_text

    d = tmp_path
    card = d / "with_friction.toml"  # the Quanser card with friction on both sides
    card.write_text(card_text("quanser_rotflex") + "\n[friction]\nmodel = \"coulomb_viscous\"\n"
                    "coulomb_pos = 0.004\ncoulomb_neg = 0.005\nviscous_pos = 0.01\n"
                    "viscous_neg = 0.012\nv_eps = 0.05\n\n[motor_friction]\n"
                    "model = \"coulomb_viscous\"\ncoulomb_pos = 0.006\ncoulomb_neg = 0.006\n"
                    "viscous_pos = 0.004\nviscous_neg = 0.004\nv_eps = 0.05\n")  # fmt: skip
    lab = d / "lab"
    main(["simulate", urdf, "--motor", str(card), "--trajectory", str(x), "--gravity",
          "--controller", "motor_pd", "--out", str(lab), "--quiet", "--no-figures"])  # fmt: skip
    res = fjmanip.SimulationResult.load(lab / "result.npz")
    log = write_drive_log(log_from_result(res, encoder_resolution=2 * np.pi / 4096,
                                          torque_noise=1e-3, gear_ratio=70, seed=3),
                          d / "lab.csv")  # fmt: skip
    rc = _identify(
        [log, "--robot", urdf, "--gear-ratio", "70", "--gravity"],
        tmp_path / "id",
        model="friction,motor_friction",
    )
    assert rc == 0, capsys.readouterr().err
    report = json.loads((tmp_path / "id" / "report.json").read_text())
    assert report["friction_v_eps_source"] == "the data" and report["friction_v_eps"] > 1e-3
    run = tmp_path / "run"
    rc = main(["simulate", urdf, "--motor", str(tmp_path / "id" / "card.toml"), "--gravity",
               "--duration", "2", "--no-figures", "--quiet", "--out", str(run)])  # fmt: skip
    summary = json.loads((run / "summary.json").read_text())
    assert rc in (0, 3) and summary["simulation_status"] == "ok", capsys.readouterr().err


def test_a_bad_validate_log_is_refused_before_the_fit(gravity_run, tmp_path, capsys):
    """Read up front, not only once the fit identified the drive."""
    urdf, _, log, _ = gravity_run
    bad = tmp_path / "bad.csv"
    bad.write_bytes(b"t,q_joint1,qm_joint1,tau_joint1\n0,0,0,\xff\n")
    rc = _identify([log, "--robot", urdf, "--validate", bad], tmp_path / "o")
    assert rc == 2 and "bad.csv" in capsys.readouterr().err
    assert not (tmp_path / "o" / "report.json").exists()
