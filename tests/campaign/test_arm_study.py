"""Any arm's study: --vary specs, the true plant of a point, the designs made once, the command."""

from __future__ import annotations

import pickle
import re

import numpy as np
import pytest

from fjmanip.arm_run import prepare_arm, run_arm_loop
from fjmanip.campaign import ParameterSpace, campaign
from fjmanip.campaign.arm_study import ADAPTIVE_LAWS, ARM_LAWS, ARM_PARAMETERS, ArmStudy
from fjmanip.campaign.space import LogUniform, Normal, Uniform, parse_spec, space_from_specs
from fjmanip.cli import main
from fjmanip.controllers import FixedGainComposite, GravityCompensation
from fjmanip.errors import ParameterError, UnknownNameError
from fjmanip.loop.engine import run_loop

ARM = "planar_three_link"


@pytest.fixture(scope="module")
def study():
    return ArmStudy(ARM, duration=2.0).prepare(
        ParameterSpace(grid={"controller": ["dsac", "dmsac"]})
    )


@pytest.mark.parametrize(
    ("spec", "values"),
    [
        ("0.5,1,2", [0.5, 1.0, 2.0]),
        ("50:2000:3", [50.0, 1025.0, 2000.0]),
        ("10:1000:3:log", [10.0, 100.0, 1000.0]),
        ("dsac,dmsac", ["dsac", "dmsac"]),
        ("uniform(0.7,1.3)", Uniform(0.7, 1.3)),
        ("loguniform(1, 100)", LogUniform(1.0, 100.0)),
        ("normal(1,0.1,0.5,1.5)", Normal(1.0, 0.1, 0.5, 1.5)),
    ],
)
def test_vary_specs(spec, values):
    got = parse_spec("k", spec)
    numbers = isinstance(values, list) and not isinstance(values[0], str)
    assert np.allclose(got, values) if numbers else got == values


@pytest.mark.parametrize(
    ("spec", "says"),
    [
        ("1:2", "a:b:n"),
        ("1:2:0", "whole n"),
        ("-1:2:3:log", "a, b > 0 for log"),
        ("uniform(1)", "2 numbers"),
        ("gauss(1,2)", "uniform"),
        ("x:y:3", "numbers in the spec"),
    ],
)
def test_a_bad_vary_spec_names_the_option(spec, says):
    with pytest.raises(ParameterError, match=rf"--vary k.*{says}"):
        parse_spec("k", spec)


def test_a_space_from_specs_crosses_grids_and_draws():
    s = space_from_specs(
        ["a=1,2", "b=uniform(0,1)"], samples=5, seed=1, grid={"controller": ["dsac"]}
    )
    assert len(s) == 10 and s.names == ["controller", "a", "b"]
    with pytest.raises(ParameterError, match="given twice"):
        space_from_specs(["a=1", "a=2"])
    with pytest.raises(ParameterError, match="NAME=SPEC"):
        space_from_specs(["a"])


def test_the_nominal_point_is_the_designed_run_itself(study):
    """No parameter set: the same plant and law as fjmanip simulate, to the last bit."""
    direct = run_arm_loop(prepare_arm(ARM, law="dsac", duration=2.0))
    via = run_loop(study.build({"controller": "dsac"}, 0))
    assert np.array_equal(direct.q, via.q) and np.array_equal(direct.tau, via.tau)


def test_a_point_changes_the_true_plant_only(study):
    nominal = study.runs["dsac"].plant
    k0 = nominal.motor.stiffness.linear_coefficients
    p = study.plant({"stiffness_scale": 0.5, "stiffness_scale[2]": 2.0, "rotor_inertia_scale": 3.0,
                     "damping[0]": 0.7, "backlash": 0.01, "link_mass_scale": 1.5})  # fmt: skip
    assert np.allclose(p.motor.stiffness.linear_coefficients, k0 * [0.5, 0.5, 2.0])
    assert np.allclose(p.motor.rotor_inertia, 3.0 * nominal.motor.rotor_inertia)
    assert np.allclose(p.motor.damping, [0.7, 0.0, 0.0]) and np.allclose(p.motor.backlash, 0.01)
    m0 = [float(i.mass) for i in nominal.link.model.inertias[1:]]
    assert np.allclose([float(i.mass) for i in p.link.model.inertias[1:]], 1.5 * np.array(m0))
    assert np.allclose(nominal.motor.stiffness.linear_coefficients, k0)  # untouched
    loop = study.build({"payload_mass": 1.0, "noise_q": 1e-4, "gain_scale": 2.0}, 7)
    assert [type(e).__name__ for e in loop.events] == ["MeasurementNoise"]
    masses = [float(i.mass) for i in loop.plant.link.model.inertias[1:]]
    assert np.isclose(sum(masses), sum(m0) + 1.0)  # the payload is part of the true arm
    g0, g2 = study.runs["dsac"].design.gains, loop.controller.gains
    assert np.allclose(g2.gamma_pe, 2 * g0.gamma_pe) and np.allclose(g2.kv, g0.kv)


def test_names_and_bases_are_checked_before_anything_runs(study):
    with pytest.raises(UnknownNameError, match="stifness_scale"):
        study.check(ParameterSpace(grid={"stifness_scale": [1.0]}))
    with pytest.raises(ParameterError, match="free-floating base"):
        study.check(ParameterSpace(grid={"spacecraft_mass": [100.0]}))
    with pytest.raises(ParameterError, match="positive"):
        study.check(ParameterSpace(grid={"stiffness_scale": [0.0]}))
    assert set(ARM_PARAMETERS) >= {"stiffness_scale", "payload_mass", "backlash", "gain_scale"}
    with pytest.raises(ParameterError, match=r"no friction.*--motor"):  # nothing to scale
        ArmStudy(ARM, duration=2.0).prepare(ParameterSpace(grid={"friction_scale": [2.0]}))


def test_friction_is_scaled_on_an_arm_with_friction():
    """The Manutec card's bearing friction (motor side), joint 0's alone."""
    card = ArmStudy(ARM, duration=1.0, motor="manutec_r3_axis1")
    space = ParameterSpace(grid={"motor_friction_scale[0]": [2.0]})
    card.prepare(space)
    nominal = card.runs["dsac"].plant.motor.motor_friction
    v = np.array([0.3, -0.2, 0.1])
    f = card.plant({"motor_friction_scale[0]": 2.0}).motor.motor_friction.torque(v)
    np.testing.assert_allclose(f, nominal.torque(v) * [2.0, 1.0, 1.0], rtol=1e-12)


def test_the_study_pickles_with_its_designs_and_workers_agree(study, tmp_path):
    again = pickle.loads(pickle.dumps(study))
    assert set(again.runs) == {"dsac", "dmsac"}
    space = ParameterSpace(grid={"controller": ["dsac", "dmsac"], "stiffness_scale": [0.5, 1.0]})
    inline = campaign(study, space, None, workers=1, progress=False)
    pool = campaign(study, space, tmp_path, workers=2, progress=False)
    strip = [{k: v for k, v in r.items() if k != "wall_time_s"} for r in inline.rows]
    assert strip == [{k: v for k, v in r.items() if k != "wall_time_s"} for r in pool.rows]


def test_the_command_runs_resumes_and_refuses_a_bad_name(tmp_path, capsys):
    argv = ["campaign", ARM, "--controller", "dsac,dmsac", "--vary", "stiffness_scale=0.5,1",
            "--vary", "payload_mass=0,0.5", "--duration", "1", "--workers", "1", "-q",
            "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "| controller | stiffness_scale | payload_mass = 0 | payload_mass = 0.5 |" in out
    assert "8 runs computed, 0 already done, 0 failed" in out
    assert {p.name for p in tmp_path.iterdir()} >= {"runs.sqlite", "table.csv", "summary.md",
                                                      "map.png", "campaign.json"}  # fmt: skip
    assert main(argv) == 0 and "0 runs computed, 8 already done" in capsys.readouterr().out
    plot = ["campaign", "plot", str(tmp_path), "--x", "stiffness_scale", "--y", "payload_mass",
            "--metric", "peak_deflection_rad"]  # fmt: skip
    assert main(plot) == 0
    assert (tmp_path / "plot_peak_deflection_rad_stiffness_scale_payload_mass.png").is_file()
    assert main(["campaign", "plot", str(tmp_path), str(tmp_path / "m.png")]) == 0
    assert (tmp_path / "m.png").is_file()  # x: the first varied parameter
    with pytest.raises(SystemExit) as ei:
        raise SystemExit(main([*plot[:3], "--metric", "speed"]))
    assert ei.value.code == 2 and "--metric" in capsys.readouterr().err
    with pytest.raises(SystemExit) as ei:
        raise SystemExit(main(["campaign", ARM, "--vary", "stifness_scale=1", "--out",
                               str(tmp_path / "b")]))  # fmt: skip
    assert ei.value.code == 2 and "stifness_scale" in capsys.readouterr().err


BASELINES = ["dmsac_manifold", "fixed_gain", "motor_pd", "model_based", "torque_pbc"]


@pytest.fixture(scope="module")
def ur5_gravity():
    """The UR5 under gravity with the adaptive laws and the baselines, designed once."""
    space = ParameterSpace(grid={"controller": [*ADAPTIVE_LAWS, *BASELINES]})
    return ArmStudy("ur5", duration=2.0, gravity=True).prepare(space)


def test_every_baseline_joins_an_arm_study_designed_on_the_nominal_arm(ur5_gravity):
    """Each baseline by its rule on DMSAC's nominal arm; all track it as DMSAC does."""
    study = ur5_gravity
    assert set(study.runs) == {*ADAPTIVE_LAWS, *BASELINES}
    dmsac = study.runs["dmsac"]
    fixed = study.runs["fixed_gain"].controller
    assert isinstance(fixed, GravityCompensation) and isinstance(fixed.inner, FixedGainComposite)
    np.testing.assert_allclose(fixed.inner.output_transform, dmsac.design.output_transform)
    assert study.runs["model_based"].controller.kv.tolist() == dmsac.design.gains.kv.tolist()
    laws = [*ADAPTIVE_LAWS, *BASELINES]
    space = ParameterSpace(grid={"controller": laws, "stiffness_scale": [0.7]})
    rows = {r["controller"]: r for r in campaign(study, space, None, workers=1,
                                                 progress=False).rows}  # fmt: skip
    assert all(r["status"] == "ok" for r in rows.values()), rows
    for law in laws:  # the demo path's moves are ~0.1-0.3 rad; DMSAC's error sets the scale
        assert rows[law]["rms_error"] < 2.0 * rows["dmsac"]["rms_error"], (law, rows[law])


def test_feedback_linearization_joins_on_an_arm_of_the_reduced_model():
    """The planar arm's drive is the reduced model (coupling none): FL tracks its demo."""
    study = ArmStudy(ARM, duration=3.0)
    space = ParameterSpace(grid={"controller": ["dmsac", "feedback_linearization"]})
    rows = {r["controller"]: r for r in campaign(study, space, None, workers=1,
                                                 progress=False).rows}  # fmt: skip
    assert rows["feedback_linearization"]["status"] == "ok", rows
    travel = float(np.max(study.runs["dmsac"].trajectory.travel))
    print({k: (r["rms_error"], r["max_error"]) for k, r in rows.items()}, travel)
    assert rows["feedback_linearization"]["max_error"] < 0.05 * travel
    loop = study.build({"controller": "feedback_linearization", "stiffness_scale": 1.2}, 0)
    a, b = run_loop(loop, "python"), run_loop(loop, "compiled")
    assert b.metadata["engine"] == "compiled" and np.abs(a.q - b.q).max() < 1e-12
    task = ArmStudy(ARM, duration=3.0, output="task:x,y,rz")  # and on the output
    rows = campaign(task, ParameterSpace(grid={"controller": ["feedback_linearization"]}),
                    None, workers=1, progress=False).rows  # fmt: skip
    travel = float(np.max(task.runs["feedback_linearization"].trajectory.travel))
    assert rows[0]["status"] == "ok" and rows[0]["max_error"] < 0.05 * travel, rows


def test_baselines_run_compiled_as_in_python(ur5_gravity):
    for law in BASELINES:
        loop = ur5_gravity.build({"controller": law, "stiffness_scale": 0.8}, 0)
        a, b = run_loop(loop, "python"), run_loop(loop, "compiled")
        assert b.metadata["engine"] == "compiled"
        assert np.abs(a.q - b.q).max() < 1e-12 and np.abs(a.tau - b.tau).max() < 1e-9, law


def test_a_baseline_is_refused_where_its_design_does_not_apply(study):
    with pytest.raises(ParameterError, match=r"gain_scale.*adaptation rates"):
        ArmStudy(ARM, duration=1.0).prepare(
            ParameterSpace(grid={"controller": ["dsac", "motor_pd"], "gain_scale": [2.0]})
        )
    with pytest.raises(ParameterError, match=r"fixed-base arm's"):
        ArmStudy(ARM, duration=1.0, base="free-floating").prepare(
            ParameterSpace(grid={"controller": ["model_based"]})
        )
    with pytest.raises(ParameterError, match="controller"):
        ArmStudy(ARM, controller="pid")
    assert ADAPTIVE_LAWS == ("dsac", "dmsac")


def test_the_command_takes_every_baseline(tmp_path, capsys):
    argv = ["campaign", ARM, "--controller", ",".join(ARM_LAWS), "--vary",
            "stiffness_scale=0.5,1", "--duration", "1", "--workers", "1", "-q", "--out",
            str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert f"{2 * len(ARM_LAWS)} runs computed, 0 already done, 0 failed" in out
    assert all(f"| {law} |" in out for law in ARM_LAWS), out


@pytest.mark.parametrize(
    ("spec", "says"),
    [("stiffness_scale[9]=0.5", "from 0 to 5: the arm has 6 joints"),
     ("stiffness_scale[6]=0.5", "from 0 to 5"),
     ("stiffness_scale[-1]=0.5", r"stiffness_scale\[i\] with i a joint index"),
     ("stiffness_scale[x]=0.5", r"stiffness_scale\[i\] with i a joint index"),
     ("payload_mass[2]=1", "payload_mass without an index")],
    ids=["past the arm", "one past", "negative", "not a number", "not per joint"],
)  # fmt: skip
def test_a_per_joint_index_is_checked_against_the_arm_before_any_run(tmp_path, capsys, spec, says):
    from fjmanip.cli import main

    rc = main(["campaign", "ur3", "--vary", spec, "--out", str(tmp_path / "c"), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and "--vary" in err and re.search(says, err), err
    assert not (tmp_path / "c" / "table.csv").exists()
