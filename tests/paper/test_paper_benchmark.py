"""The paper's full 60 s cases (slow): what the paper states and this project reproduces."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip.paper.benchmark import run_case

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("plant", ["nominal", "nonlinear"])
def test_full_runs_stay_stable_with_paper_initial_peaks(plant):
    out = {c: run_case(plant, c) for c in ("dmsac", "dsac")}
    for c, o in out.items():
        assert o.result.status == "ok", (plant, c, o.result.diverged_at)
        paper = o.summary()["paper"]["peak_torque_Nm"]
        np.testing.assert_allclose(o.metrics["peak_torque_Nm"], paper, rtol=0.01)
    if plant == "nonlinear":
        # Sec. VI: on the nonlinear plant DSAC tracks better along the sides
        assert out["dsac"].metrics["rms_error_m"] < out["dmsac"].metrics["rms_error_m"]
