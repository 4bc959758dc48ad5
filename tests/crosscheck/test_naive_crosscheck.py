"""fjmanip's optimised loop against the independent plain-NumPy implementation.

``benchmarks/naive.py`` shares nothing with fjmanip but the paper's numbers: closed-form
dynamics, np.linalg.solve, RK4, and the adaptation laws written literally with the
stacked-identity matrices. The two must produce the same trajectory to rounding.
"""

from __future__ import annotations

import numpy as np

from benchmarks.naive import run_dsac
from fjmanip import simulate
from fjmanip.paper import paper_controller, paper_initial_configuration


def test_same_trajectory_as_the_naive_implementation():
    q0 = paper_initial_configuration()
    t, q, tau = run_dsac(q0, duration=3.0)
    r = simulate("paper_two_link", paper_controller("dsac"), plant="nominal", duration=3.0, q0=q0)
    np.testing.assert_array_equal(t, r.t)
    print(
        "max |q - q_naive|:",
        np.abs(q - r.q).max(),
        "max |tau - tau_naive|:",
        np.abs(tau - r.tau).max(),
    )
    assert np.abs(q - r.q).max() < 1e-12
    assert np.abs(tau - r.tau).max() < 1e-9
