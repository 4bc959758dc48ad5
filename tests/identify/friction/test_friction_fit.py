"""Fitting known friction: recovery, honest error bars, the flags that refuse a bad fit."""

from __future__ import annotations

import numpy as np
import pytest
from friction_logs import (
    COGGING,
    COGGING_PERIOD,
    LUGRE,
    NOISE,
    OFFSET,
    STRIBECK,
    lugre_torque,
    motion,
    quantised,
    stamps,
    stribeck_log,
    write_log,
)

from fjmanip.identify.friction import run_identify_friction


@pytest.fixture(scope="module")
def stribeck_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("stribeck")
    fit = stribeck_log(d / "fit.csv.gz", seed=1)
    check = stribeck_log(d / "check.csv.gz", seed=2, speed=0.6)
    return run_identify_friction(
        [fit],
        d / "out",
        models=["coulomb_viscous", "stribeck"],
        validate_logs=[check],
        harmonics=1,
        position_period=COGGING_PERIOD,
        figures=False,
    )


def test_known_stribeck_friction_offset_and_cogging_are_recovered(stribeck_report):
    """Stated tolerances: levels 3 %, Stribeck velocity 15 %, offset and ripple 5 mN·m."""
    (joint,) = stribeck_report["joints"]
    fit = joint["models"]["stribeck"]
    p = fit["parameters"]
    for name in ("coulomb", "static", "viscous"):
        assert p[name] == pytest.approx(STRIBECK[name], rel=0.03), name
    assert p["v_stribeck"] == pytest.approx(STRIBECK["v_stribeck"], rel=0.15)
    assert p["offset"] == pytest.approx(OFFSET, abs=5e-3)
    assert np.hypot(p["cos1"], p["sin1"]) == pytest.approx(COGGING, abs=5e-3)
    # the residual is the sensor noise, on the fitted log and on the held-out one, and the
    # sign switching on the encoder's rate noise at each reversal (the truth's slope at
    # rest is 8000 N·m s/rad)
    assert fit["rms"] < 2.5 * NOISE
    assert max(fit["validation_rms"].values()) < 2.5 * NOISE
    assert fit["flags"] == {}
    assert joint["card_model"] == "stribeck"
    assert stribeck_report["status"] == "identified"


def test_the_truth_lies_within_three_standard_errors(stribeck_report):
    fit = stribeck_report["joints"][0]["models"]["stribeck"]
    p, se = fit["parameters"], fit["standard_errors"]
    truth = {**STRIBECK, "offset": OFFSET}
    for name in ("coulomb", "static", "viscous", "v_stribeck", "offset"):
        assert abs(p[name] - truth[name]) <= 3.0 * se[name], (name, p[name], se[name])
    # and the error bars are not vacuous: each below 5 % of its value
    for name in ("coulomb", "static", "viscous", "offset"):
        assert se[name] < 0.05 * abs(truth[name]), name


def test_the_wrong_model_class_is_worse_on_held_out_data(stribeck_report):
    models = stribeck_report["joints"][0]["models"]
    cv, st = models["coulomb_viscous"], models["stribeck"]
    assert np.mean(list(st["validation_rms"].values())) < 0.7 * np.mean(
        list(cv["validation_rms"].values())
    )


def _dwell(t):
    """Moves of 1.2 s separated by 0.8 s at rest: the joint sticks between them."""
    phase = np.mod(t, 4.0)
    v = np.where(phase < 1.2, np.sin(np.pi * phase / 1.2) ** 2, 0.0)
    v -= np.where((phase >= 2.0) & (phase < 3.2), np.sin(np.pi * (phase - 2.0) / 1.2) ** 2, 0.0)
    return 0.4 * v


def test_stick_slip_is_flagged_for_a_static_model_and_explained_by_lugre(tmp_path):
    rng = np.random.default_rng(5)
    t = stamps(500.0, 24.0, rng)
    fine = np.linspace(t[0], t[-1], 40 * t.size)
    vf = _dwell(fine)
    qf = np.concatenate([[0.0], np.cumsum(0.5 * (vf[1:] + vf[:-1]) * np.diff(fine))])
    # LuGre with this motion: the bristle force holds its last value while stuck
    from scipy.integrate import solve_ivp

    def g(v):
        return LUGRE["coulomb"] + (LUGRE["static"] - LUGRE["coulomb"]) * np.exp(
            -((v / LUGRE["v_stribeck"]) ** 2)
        )

    def rhs(s, w):
        v = float(_dwell(np.array([s]))[0])
        return [LUGRE["sigma0"] * v - LUGRE["sigma0"] * abs(v) * w[0] / g(v)]

    w = solve_ivp(rhs, (t[0], t[-1]), [0.0], t_eval=t, rtol=1e-9, atol=1e-10, max_step=2e-3).y[0]
    tau = w + LUGRE["sigma2"] * _dwell(t) + rng.normal(0.0, NOISE, t.size)
    q = quantised(np.interp(t, fine, qf))
    path = write_log(tmp_path / "stick.csv", t, {"q_j1": q, "tauf_j1": tau})
    report = run_identify_friction(
        [path], tmp_path / "out", models=["coulomb_viscous", "lugre"], figures=False
    )
    models = report["joints"][0]["models"]
    assert "stick_slip" in models["coulomb_viscous"]["flags"]
    assert "stick_slip" not in models["lugre"]["flags"]
    assert models["lugre"]["rms"] < 0.3 * models["coulomb_viscous"]["rms"]


def test_a_coloured_residual_is_flagged_and_the_command_says_so(tmp_path):
    rng = np.random.default_rng(3)
    t = stamps(1000.0, 20.0, rng)
    q, v = motion(t)
    drift = 0.3 * np.sin(2 * np.pi * t / 25.0)  # slow unmodelled torque (a thermal drift)
    tau = 0.5 * np.tanh(v / 1e-3) + 0.4 * v + drift + rng.normal(0.0, NOISE, t.size)
    path = write_log(tmp_path / "drift.csv", t, {"q_j1": q, "tauf_j1": tau})
    report = run_identify_friction(
        [path], tmp_path / "out", models=["coulomb_viscous"], figures=False
    )
    assert "coloured" in report["joints"][0]["models"]["coulomb_viscous"]["flags"]
    assert report["status"] == "flagged"


def test_lugre_integrated_along_jittered_stamps_recovers_its_parameters(tmp_path):
    rng = np.random.default_rng(7)
    t = stamps(1000.0, 20.0, rng)
    q, v = motion(t, speed=0.4)
    tau = lugre_torque(t, speed=0.4) + rng.normal(0.0, NOISE, t.size)
    path = write_log(tmp_path / "lugre.csv", t, {"q_j1": q, "dq_j1": v, "tauf_j1": tau})
    report = run_identify_friction([path], tmp_path / "out", models=["lugre"], figures=False)
    p = report["joints"][0]["models"]["lugre"]["parameters"]
    for name in ("coulomb", "static", "sigma2"):
        assert p[name] == pytest.approx(LUGRE[name], rel=0.05), name
    assert p["sigma0"] == pytest.approx(LUGRE["sigma0"], rel=0.3)
    assert report["rates"] == "logged"
