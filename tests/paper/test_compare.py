"""The robustness comparison: every controller designed on the nominal plant, by name."""

import fjmanip
from fjmanip.outputs import TaskSpaceOutput
from fjmanip.paper.compare import CONTROLLERS, design_controllers


def test_every_controller_of_the_comparison_is_designed_on_the_papers_task_output():
    made = design_controllers(duration=2.0)
    assert set(made) == set(CONTROLLERS)
    fl = made["feedback_linearization"]()
    assert isinstance(fl, fjmanip.FeedbackLinearization)
    assert isinstance(fl.output, TaskSpaceOutput) and fl.output.components == ("x", "y")
    corrected = made["dmsac_manifold"]()
    assert isinstance(corrected, fjmanip.CorrectedComposite)
    assert isinstance(corrected.law, fjmanip.DMSAC)
    assert made["dmsac_manifold"]() is not corrected  # a fresh controller per call
    assert isinstance(made["torque_impedance"](), fjmanip.TorqueFeedbackImpedance)
    dynamic = made["dynamic_feedback_linearization"]()
    assert isinstance(dynamic, fjmanip.DynamicFeedbackLinearization)
    assert dynamic.depth == 0 and dynamic.predict_hold  # the nominal plant: d = 0


def test_the_table_shows_a_run_that_does_not_settle_without_its_digits():
    from fjmanip.paper.compare import compare_table

    row = {"scenario": "s", "controller": "c", "status": "ok", "diverged_at_s": None,
           "overshoot_m": [0.1, 0.2, 0.3], "rms_error_m": 0.05, "peak_torque_Nm": [9.0, 8.0],
           "peak_torque_after_1s_Nm": [7.0, 6.0]}  # fmt: skip
    settled = compare_table({"rows": [{**row, "settled": True}]}).splitlines()[-1]
    assert settled == "| s | c | ok | 0.100, 0.200, 0.300 | 0.050 | 9.0, 8.0 | 7.0, 6.0 |"
    loose = compare_table({"rows": [{**row, "settled": False}]}).splitlines()[-1]
    assert loose == "| s | c | does not settle | — | — | — | — |"
    chaotic = compare_table({"rows": [{**row, "settled": True, "reproducible": False}]})
    assert chaotic.splitlines()[-1] == "| s | c | ok, not reproducible | — | — | — | — |"
    blown = {**row, "status": "diverged", "diverged_at_s": 3.5, "reproducible": False}
    assert "| diverged, not reproducible |" in compare_table({"rows": [blown]})
    assert compare_table({"rows": [row]}).splitlines()[-1] == settled  # an older compare.json


def test_a_run_whose_figures_a_nudged_start_changes_is_marked_not_reproducible():
    """Feedback linearisation under the 30 N·m limit goes chaotic (its digits changed
    with the engine); DSAC there does not. The rerun from 1e-10 rad away tells them apart."""
    from fjmanip.paper.compare import compare_table, run_compare

    s = run_compare(None, scenarios=["saturation"], duration=20.0, log=lambda _: None,
                    controllers=["feedback_linearization", "dsac"])  # fmt: skip
    fl, dsac = s["rows"]
    assert fl["status"] == "ok" and fl["reproducible"] is False
    assert dsac["status"] == "ok" and dsac["reproducible"] is True and dsac["settled"]
    lines = compare_table(s).splitlines()
    assert "| saturation | feedback_linearization | ok, not reproducible | — |" in lines[2]
    assert lines[3].startswith("| saturation | dsac | ok | ")
    unchecked = run_compare(None, scenarios=["nominal"], controllers=["dsac"], duration=1.0,
                            log=lambda _: None, check=False)  # fmt: skip
    assert "reproducible" not in unchecked["rows"][0]
