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
    return str(urdf), run / "result.npz", log


def _identify(args, out):
    return main(["identify", *map(str, args), "--model", "", "--cutoff", "10", "--out", str(out)])


def test_a_log_under_gravity_fitted_without_it_is_flagged_naming_the_option(
    gravity_run, tmp_path, capsys
):
    urdf, _, log = gravity_run
    rc = _identify([log, "--robot", urdf, "--gear-ratio", "70"], tmp_path / "off")
    err = capsys.readouterr().err
    assert rc == 3 and "add --gravity" in err
    report = json.loads((tmp_path / "off" / "report.json").read_text())
    assert report["gravity_source"] == "off" and report["warnings"]


def test_gravity_from_the_command_line_identifies_the_drive(gravity_run, tmp_path, capsys):
    urdf, _, log = gravity_run
    rc = _identify([log, "--robot", urdf, "--gear-ratio", "70", "--gravity"], tmp_path / "on")
    assert rc == 0, capsys.readouterr().err
    card = fjmanip.load_motor_layer(tmp_path / "on" / "card.toml")
    assert float(card.stiffness.k[0]) == pytest.approx(1.61, rel=0.02)
    assert float(card.rotor_inertia[0]) == pytest.approx(0.0021, rel=0.03)


def test_gravity_is_read_back_from_a_results_metadata(gravity_run, tmp_path, capsys):
    urdf, result, _ = gravity_run
    assert _identify([result, "--robot", urdf], tmp_path / "npz") == 0, capsys.readouterr().err
    report = json.loads((tmp_path / "npz" / "report.json").read_text())
    assert report["gravity_source"] == "the logs' own metadata"
    card = fjmanip.load_motor_layer(tmp_path / "npz" / "card.toml")
    assert float(card.stiffness.k[0]) == pytest.approx(1.61, rel=0.02)
