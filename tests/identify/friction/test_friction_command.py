"""``fjmanip identify --friction`` end to end: raw joint torque with gravity, cards that run."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
from friction_logs import NOISE, STRIBECK, motion, quantised, stamps, stribeck_torque, write_log

import fjmanip
from fjmanip.cli import FRICTION_MODEL_NAMES, main
from fjmanip.identify.friction import FRICTION_FIT_MODELS

JOINTS = ("joint1", "joint2")
#: Each joint's friction: the Stribeck curve scaled to a tenth of the arm's gravity torque.
SCALE = (0.06, 0.1)


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    """A two-link arm in a vertical plane (joint axes horizontal): gravity loads it."""
    from fjmanip.robot.chain import planar_chain_urdf

    text = planar_chain_urdf([0.3, 0.25], [1.0, 0.8], name="vertical_two_link")
    path = tmp_path_factory.mktemp("arm") / "vertical_two_link.urdf"
    path.write_text(text.replace('<axis xyz="0.0 0.0 1.0"/>', '<axis xyz="0.0 1.0 0.0"/>'))
    return str(path)


def test_the_cli_names_the_models_the_fit_knows():
    assert list(FRICTION_MODEL_NAMES) == list(FRICTION_FIT_MODELS)


def _raw_log(path, arm, seed, gravity, seconds=16.0):
    """The sensed joint torque of both joints: the rigid model (Pinocchio) plus friction."""
    rng = np.random.default_rng(seed)
    t = stamps(1000.0, seconds, rng)
    link = fjmanip.load_robot(arm, gravity=gravity)
    assert np.ptp([link.gravity_torque(np.array([x, 0.0]))[0] for x in (0, 1)]) > 1.0 or not gravity
    q = np.column_stack([motion(t, s)[0] for s in (1.0, 0.7)])
    dq = np.column_stack([motion(t, s)[1] for s in (1.0, 0.7)])
    ddq = np.gradient(dq, t, axis=0)
    data = link.model.createData()
    rows = zip(q, dq, ddq, strict=True)
    rigid = np.array([pin.rnea(link.model, data, a, b, c) for a, b, c in rows])
    cols = {}
    for i, j in enumerate(JOINTS):
        cols[f"q_{j}"] = quantised(q[:, i])
        friction = SCALE[i] * stribeck_torque(dq[:, i]) + rng.normal(0, NOISE, t.size)
        cols[f"tauj_{j}"] = rigid[:, i] + friction
    return write_log(path, t, cols)


@pytest.fixture(scope="module")
def gravity_log(tmp_path_factory, arm):
    return _raw_log(tmp_path_factory.mktemp("raw") / "raw.csv.gz", arm, seed=11, gravity=True)


def test_raw_torque_under_gravity_needs_gravity_and_says_so(gravity_log, arm, tmp_path, capsys):
    out = tmp_path / "nograv"
    rc = main(["identify", str(gravity_log), "--friction", "--model", "stribeck", "--robot", arm,
               "--out", str(out), "--no-figures"])  # fmt: skip
    err = capsys.readouterr().err
    assert rc == 3 and "--gravity" in err
    report = json.loads((out / "report.json").read_text())
    assert "gravity" in report["joints"][0]["models"]["stribeck"]["flags"]
    out = tmp_path / "grav"
    rc = main(["identify", str(gravity_log), "--friction", "--model", "stribeck,coulomb_viscous",
               "--robot", arm, "--gravity", "--out", str(out), "--no-figures"])  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    report = json.loads((out / "report.json").read_text())
    for i, joint in enumerate(report["joints"]):
        p = joint["models"]["stribeck"]["parameters"]
        assert p["coulomb"] == pytest.approx(SCALE[i] * STRIBECK["coulomb"], rel=0.05)
        assert p["viscous"] == pytest.approx(SCALE[i] * STRIBECK["viscous"], rel=0.05)
        assert joint["flags"] == {}
    # one card with both joints, one per joint with its own best model
    for name in ("card.toml", "card_joint1.toml", "card_joint2.toml"):
        assert (out / name).exists()
    card = fjmanip.load_motor_layer(out / "card.toml")
    assert card.friction is not None


def test_every_identified_card_simulates_at_the_default_settings(gravity_log, arm, tmp_path):
    """The card's v_ε comes from the data, so the default step rule runs it."""
    out = tmp_path / "id"
    main(["identify", str(gravity_log), "--friction", "--robot", arm, "--gravity", "--model",
          "coulomb_viscous,stribeck,dahl", "--out", str(out), "--no-figures"])  # fmt: skip
    report = json.loads((out / "report.json").read_text())
    for joint in report["joints"]:  # 3 σ of the computed rate's noise (the encoder's)
        assert 1e-5 < joint["v_eps"] < 1e-3, joint["v_eps"]
    for card in sorted(out.glob("card*.toml")):
        run = tmp_path / f"run_{card.stem}"
        rc = main(["simulate", arm, "--motor", str(card), "--duration", "2", "--no-figures",
                   "--quiet", "--out", str(run)])  # fmt: skip
        summary = json.loads((run / "summary.json").read_text())
        # integrated to the end (the tracking verdict is the law's: a stiction of 0.1 N·m
        # on the representative 20 N·m/rad spring is comparable to this short path)
        assert rc in (0, 3) and summary["simulation_status"] == "ok", card.name
        assert summary["diverged_at_s"] is None


def test_a_drive_option_is_refused_by_name_with_friction(gravity_log, arm, tmp_path, capsys):
    rc = main(["identify", str(gravity_log), "--friction", "--gear-ratio", "70", "--robot", arm,
               "--out", str(tmp_path / "o")])  # fmt: skip
    assert rc == 2 and "--gear-ratio" in capsys.readouterr().err
    rc = main(["identify", str(gravity_log), "--friction", "--model", "lugre,strbeck",
               "--robot", arm, "--out", str(tmp_path / "o")])  # fmt: skip
    assert rc == 2 and "stribeck" in capsys.readouterr().err
    rc = main(["identify", str(gravity_log), "--friction", "--out", str(tmp_path / "o")])
    assert rc == 2 and "--robot" in capsys.readouterr().err  # tauj needs the arm


def test_a_friction_log_without_the_arm_is_fitted_but_writes_no_card(tmp_path, capsys):
    from friction_logs import COGGING_PERIOD, stribeck_log

    log = stribeck_log(tmp_path / "f.csv", seed=4, seconds=8.0)
    out = tmp_path / "o"
    rc = main(["identify", str(log), "--friction", "--model", "stribeck", "--harmonics", "1",
               "--position-period", str(COGGING_PERIOD), "--out", str(out)])  # fmt: skip
    captured = capsys.readouterr()
    assert rc == 0 and "no card" in captured.err
    assert (out / "report.json").exists() and (out / "friction.png").exists()
    assert not (out / "card.toml").exists()


def test_a_log_with_its_own_headers_is_read_with_column(tmp_path, capsys):
    rng = np.random.default_rng(9)
    t = stamps(1000.0, 8.0, rng)
    q, v = motion(t)
    tau = stribeck_torque(v) + rng.normal(0, NOISE, t.size)
    log = write_log(tmp_path / "own.csv", t, {"angle": quantised(q), "torque": tau})
    out = tmp_path / "o"
    rc = main(["identify", str(log), "--friction", "--model", "stribeck", "--column", "t=t",
               "q_j1=angle", "tauf_j1=torque", "--out", str(out), "--no-figures"])  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    report = json.loads((out / "report.json").read_text())
    assert report["joints"][0]["joint"] == "j1"
    p = report["joints"][0]["models"]["stribeck"]["parameters"]
    assert p["coulomb"] == pytest.approx(STRIBECK["coulomb"], rel=0.05)
