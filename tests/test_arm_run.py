"""Any arm out of the box: the battery of arms, each designed, verified and tracking."""

import numpy as np
import pytest

from fjmanip.arm_run import BATTERY, OTHER_ARMS, parse_output, run_battery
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


@pytest.mark.slow
@pytest.mark.parametrize("arms", [BATTERY, OTHER_ARMS], ids=["battery", "other-arms"])
def test_every_arm_is_stable_and_tracks_within_5_percent_of_its_travel(arms):
    rows = run_battery(arms)
    assert len(rows) == 2 * len(arms)
    for r in rows:
        who = f"{r['label']} {r['law']}"
        assert r["status"] == "ok" and r["diverged_at_s"] is None, who
        shares = np.array(list(r["rms_error_share_of_travel"].values()))
        assert np.all(shares <= 0.05), (who, shares)
        assert r["checks"]["verified"], who
