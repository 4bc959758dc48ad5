"""One front door: fjmanip.simulate runs designed gains too, and every run has its summary."""

import numpy as np
import pytest

import fjmanip
from fjmanip.arm_run import arm_summary, prepare_arm, run_arm_loop
from fjmanip.errors import ParameterError, SimulationDiverged
from fjmanip.loop import build_loop, run_loop
from fjmanip.paper import paper_controller, paper_dsac_gains


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    return str(fjmanip.write_planar_chain(tmp_path_factory.mktemp("a") / "c2.urdf",
                                          [0.5, 0.4], [2.0, 1.0]))  # fmt: skip


def test_designed_gains_through_simulate_equal_the_arm_run_steps(arm):
    r = fjmanip.simulate(arm, "dmsac", duration=6.0)
    s = r.summary()
    assert s["law"] == "dmsac" and s["status"] == "ok" and s["checks"]["verified"]
    run = prepare_arm(arm, law="dmsac", duration=6.0)
    again = run_arm_loop(run)
    assert np.array_equal(r.q, again.q)  # the same design and run, step by step
    expected = arm_summary(run, again, None)
    assert s["rms_error_share_of_travel"] == pytest.approx(expected["rms_error_share_of_travel"])
    assert s["peak_effort"] == pytest.approx(expected["peak_effort"])
    assert len(s["refinement"]) == len(expected["refinement"])


def test_every_result_of_simulate_has_its_summary_and_run_loop_none(tmp_path):
    r = fjmanip.simulate("paper_two_link", paper_controller("dsac"), duration=1.0)
    s = r.summary()
    assert s["status"] == "ok" and s["robot"] == "paper_two_link" and "gains" not in s
    assert set(s["rms_error_share_of_travel"]) == {"x", "y"}
    loaded = fjmanip.SimulationResult.load(r.save(tmp_path / "r.npz"))
    assert loaded.summary() == s
    loop = build_loop(fjmanip.paper.paper_plant("nominal"),
                      paper_controller("dsac"), output=fjmanip.paper.paper_output(),
                      trajectory=fjmanip.paper.paper_trajectory(),
                      ideal_model=fjmanip.paper.paper_ideal_model(), duration=0.2,
                      q0=fjmanip.paper.paper_initial_configuration())  # fmt: skip
    with pytest.raises(ParameterError, match="summary"):
        run_loop(loop).summary()


def test_a_divergence_raises_with_the_summary_of_the_partial_run(arm):
    g = paper_dsac_gains().to_dict()
    g["gamma_pe"] = [v * 1e4 for v in g["gamma_pe"]]
    with pytest.raises(SimulationDiverged) as info:
        fjmanip.simulate("paper_two_link", fjmanip.DSAC(fjmanip.DSACGains(**g)), duration=5.0)
    s = info.value.result.summary()
    assert s["status"] == "diverged" and s["diverged_at_s"] == pytest.approx(info.value.time)


def test_designed_gains_refuse_what_the_design_chooses(arm):
    with pytest.raises(ParameterError, match="left out with designed gains"):
        fjmanip.simulate(arm, "dsac", plant="soft")
    with pytest.raises(ParameterError, match="dsac"):
        fjmanip.simulate(arm, "pid")
    with pytest.raises(ParameterError, match="strings go with designed gains"):
        fjmanip.simulate(arm, paper_controller("dsac"), output="joint")
