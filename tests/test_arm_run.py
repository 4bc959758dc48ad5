"""Any arm out of the box: the battery of arms, each designed, verified and tracking."""

import numpy as np
import pytest
from generated_tables import GEN, differing_pages

from fjmanip.arm_laws import ARM_LAWS
from fjmanip.arm_run import (
    BATTERY,
    LARGER_ROBOT_ARMS,
    LAW_ARMS,
    OTHER_ARMS,
    battery_robot,
    parse_output,
    prepare_arm,
    run_arm,
    run_battery,
    with_law,
)
from fjmanip.errors import ParameterError
from fjmanip.outputs import JointSpaceOutput, TaskSpaceOutput


def test_parse_output():
    assert isinstance(parse_output("joint"), JointSpaceOutput)
    out = parse_output("task:x,z,ry", alpha=2.0)
    assert isinstance(out, TaskSpaceOutput) and out.components == ("x", "z", "ry")
    assert out.alpha == 2.0
    for bad in ("task:", "task:x,q", "pose"):
        with pytest.raises(ParameterError):
            parse_output(bad)


def _check_table(name, rows, make):
    """The battery's table in the docs is what these rows print (wall time aside)."""
    fresh = make(rows)
    differ = differing_pages(name, fresh)
    assert not differ, f"{name} differs from the code's in {', '.join(differ)}:\n{fresh}"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "arms"),
    [("any-arm", BATTERY), ("other-arms", OTHER_ARMS), ("larger-robots", LARGER_ROBOT_ARMS)],
)
def test_every_arm_is_stable_and_tracks_within_5_percent_of_its_travel(name, arms):
    rows = run_battery(arms)
    _check_table(name, rows, GEN.arm_table)
    assert len(rows) == 2 * len(arms)
    for r in rows:
        who = f"{r['label']} {r['law']}"
        assert r["status"] == "ok" and r["diverged_at_s"] is None, (who, r.get("reason"))
        shares = np.array(list(r["rms_error_share_of_travel"].values()))
        assert np.all(shares <= 0.05), (who, shares)
        assert r["joint_limits"] == [], (who, r["joint_limits"])  # the demo keeps clear
        assert r["checks"]["verified"], who


@pytest.mark.slow
def test_every_law_runs_on_the_papers_arm_and_the_ur5_within_5_percent_where_it_holds(tmp_path):
    rows = run_battery(LAW_ARMS, ARM_LAWS)
    _check_table("any-arm-laws", rows, GEN.laws_table)
    assert len(rows) == len(ARM_LAWS) * len(LAW_ARMS)
    options = {label: (name, o) for label, name, o in LAW_ARMS}
    for r in rows:
        who = f"{r['label']} {r['law']}"
        name, o = options[r["label"]]
        assert r["status"] != "refused", (who, r.get("reason"))  # each law takes each arm
        if r["diverged_at_s"] is not None:  # static feedback does not linearise rotor bodies
            coupling = prepare_arm(battery_robot(name, tmp_path), **o).plant.motor.coupling
            assert r["law"] == "feedback_linearization" and coupling != "none", who
            continue
        shares = np.array(list(r["rms_error_share_of_travel"].values()))
        assert r["status"] == "ok" and np.all(shares <= 0.05), (who, shares)
    ran = {(r["label"], r["law"]) for r in rows if r["status"] == "ok"}
    for law in ARM_LAWS:  # every law holds on the paper's arm; all but static FL on the UR5
        assert ("paper's arm", law) in ran, law
        if law != "feedback_linearization":
            assert ("UR5", law) in ran and ("UR5, 6-D pose", law) in ran, law


def test_a_baseline_is_designed_on_dmsacs_arm_and_held_to_its_target():
    run = prepare_arm("planar_three_link", law="torque_pbc", duration=2.0)
    assert run.law == "torque_pbc" and run.design.law == "dmsac"
    assert type(run.controller).__name__ == "TorqueFeedbackPBC"
    from fjmanip.arm_run import arm_summary

    result, diverged = run_arm(run)
    s = arm_summary(run, result, diverged)
    assert s["law"] == "torque_pbc" and s["gains"] is None and s["refinement"] == []
    assert s["controller"]["type"] == "TorqueFeedbackPBC" and s["checks"]["verified"] is None
    assert s["status"] in ("ok", "unverified")
    assert (s["status"] == "ok") == all(
        v <= s["checks"]["target_rms_share"] for v in s["rms_error_share_of_travel"].values()
    )
    dmsac = prepare_arm("planar_three_link", law="dmsac", duration=2.0)
    assert with_law(dmsac, "dmsac") is dmsac
    pbc = with_law(dmsac, "motor_pd")
    assert pbc.law == "motor_pd" and pbc.design is dmsac.design and pbc.q0 is dmsac.q0
    with pytest.raises(ParameterError, match="DMSAC's arm"):
        with_law(dmsac, "dsac")  # DSAC has gains of its own
    with pytest.raises(ParameterError, match="DMSAC's arm"):
        with_law(run, "motor_pd")  # not a DMSAC run
    with pytest.raises(ParameterError, match="free-floating base"):
        prepare_arm("planar_three_link", law="torque_pbc", base="free-floating")
    with pytest.raises(ParameterError, match="one of dsac, dmsac"):
        prepare_arm("planar_three_link", law="pid")


def _design(verified: bool, target: float = 0.04):
    from fjmanip.controllers.gains import DMSACGains
    from fjmanip.design import DesignRules, GainDesign

    steps = [{"change": "diverged: rates / 4 on every axis"}]
    predicted = {"verified": verified, "target_rms_share": target}
    return GainDesign("dmsac", DMSACGains(1.0, 1.0, 1.0, 1.0), predicted, DesignRules(), steps)


def _result(status="ok"):
    from fjmanip.result import SimulationResult

    n = 4
    signals = {"t": np.arange(n) * 1e-3, "x": np.zeros((n, 1))}
    return SimulationResult(signals, {}, {}, status, None if status == "ok" else 0.002)


def test_verdict_is_ok_only_for_a_verified_design_within_its_target():
    from fjmanip.arm_run import EXIT_CODES, verdict

    assert verdict(_result(), _design(True), {"x": 0.01}) == ("ok", [])
    status, why = verdict(_result(), _design(False), {"x": 0.01})
    assert status == "unverified" and "did not verify" in why[0] and "rates / 4" in why[0]
    status, why = verdict(_result(), _design(True), {"x": 0.2, "y": 0.01})
    assert status == "unverified" and "x 20 %" in why[0] and "y" not in why[0]
    status, why = verdict(_result(), _design(True), {"x": float("nan")})
    assert status == "unverified"
    assert verdict(_result("diverged"), _design(True), {"x": 0.0})[0] == "diverged"
    assert verdict(_result(), None, {"x": 0.5}) == ("ok", [])  # the paper's own gains
    status, why = verdict(_result(), None, {"x": 0.5}, target=0.04)  # a baseline
    assert status == "unverified" and "x 50 %" in why[0] and len(why) == 1
    assert verdict(_result(), None, {"x": 0.01}, target=0.04) == ("ok", [])
    assert EXIT_CODES["ok"] == 0 and len(set(EXIT_CODES.values())) == 3
