"""Whether the compiled and the Python engine computed the same run, for the engine tests."""

from __future__ import annotations

import numpy as np


def same_run(a, b, tol=1e-12, tol_torque=1e-9):
    """States and outputs to ``tol``; torques and gains, which the adaptive laws' high gains
    amplify rounding into, to ``tol_torque`` of their scale. ``a`` ran on the Python
    engine, ``b`` on the compiled one."""
    assert a.metadata["engine"] == "python" and b.metadata["engine"] == "compiled"
    assert len(a) == len(b) and a.status == b.status
    for key in ("q", "qm", "dq", "dqm", "x", "xdot", "y", "e_y"):
        assert np.abs(a.signal(key) - b.signal(key)).max() <= tol, key
    scale = max(1.0, np.abs(a.tau).max())
    assert np.abs(a.tau - b.tau).max() <= tol_torque * scale
    assert set(a.controller_log) == set(b.controller_log)
    for key, v in a.controller_log.items():
        w = b.controller_log[key]
        assert np.shape(v) == np.shape(w), key
        big = max(1.0, np.abs(v).max())
        assert np.abs(np.asarray(v) - np.asarray(w)).max() <= tol_torque * big, key
