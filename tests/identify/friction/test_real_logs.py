"""The claims of the real-friction docs tables, on the shared measured logs (when present).

Measured data no simulator wrote (``shared/data/real-friction``, not part of the project;
``$FJMANIP_REAL_FRICTION`` points elsewhere): a Franka's joint 2 at three speeds and a
FAIRINO cobot's joints on four slow trajectories. Each log is fitted alone and validated on
the other logs of its joint, as ``docs/tables.py`` does for the docs.
"""

from __future__ import annotations

import numpy as np
import pytest
from generated_tables import GEN

DATA = GEN.real_friction_dir()
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not DATA.is_dir(), reason=f"the shared real logs are not at {DATA}"),
]


def test_the_real_friction_claims_hold():
    """One test (the logs are fitted once, on one worker), every claim of the docs' tables.

    On each log a physical model fits at or below every model column of the file (the
    authors' classical fits against the same friction column); on the Franka joint the
    card model, fitted at one speed, validates on the others no worse than a plain
    least-squares fit of its class fitted at the same speed, as such a fit is used.
    """
    reports = GEN.real_friction_reports()
    failures = []
    for stem, report in reports.items():
        joint = report["joints"][0]
        models = joint["models"]
        best = min(m["rms"] for m in models.values())
        theirs = min(x for x in GEN.real_friction_file_rms(stem).values() if x is not None)
        print(stem, "best here", best, "the file's best", theirs,
              "published", GEN.REAL_FRICTION_PUBLISHED[stem])  # fmt: skip
        if best > theirs:
            failures.append(f"{stem}: best fit {best:.4g} above the file's {theirs:.4g}")
        if stem.startswith("franka"):
            card = models[joint["card_model"]]
            ours = float(np.mean(list(card["validation_rms"].values())))
            plain = float(np.mean(list(card["plain_validation_rms"].values())))
            print(stem, joint["card_model"], "validation", ours, "plain LS", plain)
            if ours > plain:
                failures.append(f"{stem}: validation {ours:.4g} above plain LS {plain:.4g}")
    assert not failures, failures
