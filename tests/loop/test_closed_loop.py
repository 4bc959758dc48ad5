"""The closed loop as a value: built once, inspected, copied, pickled, run on engines."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import fjmanip
from fjmanip.errors import ParameterError, SimulationDiverged, UnknownNameError
from fjmanip.loop import ENGINES, ClosedLoop, DivergenceCheck, Engine, PythonEngine, run_loop
from fjmanip.paper import (
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_plant,
    paper_trajectory,
)
from fjmanip.registry import Registry
from fjmanip.steppers import native_available


def _loop(duration=0.3, **kw):
    return fjmanip.build_loop(
        paper_plant("nominal"),
        paper_controller("dsac"),
        output=paper_output(),
        trajectory=paper_trajectory(),
        ideal_model=paper_ideal_model(),
        duration=duration,
        q0=paper_initial_configuration(),
        **kw,
    )


def test_the_loop_holds_its_resolved_pieces():
    loop = _loop()
    assert isinstance(loop, ClosedLoop)
    assert loop.samples == 300 and loop.n == 2 and loop.duration == pytest.approx(0.3)
    np.testing.assert_array_equal(loop.z0[:2], paper_initial_configuration())
    np.testing.assert_array_equal(loop.z0[2:4], paper_initial_configuration())  # q_m = q
    t, U, XM, YM = loop.reference()
    assert t.shape == (300,) and U.shape == (300, 4) and XM.shape == (300, 4)
    np.testing.assert_allclose(YM, XM @ loop.ideal_model.C.T)
    meta = loop.describe()
    assert meta["plant"]["name"] == "nominal" and meta["dt"] == 1e-3
    with pytest.raises(AttributeError):
        loop.dt = 2e-3  # frozen


def test_running_a_loop_twice_gives_the_same_run():
    loop = _loop()
    a, b = run_loop(loop), run_loop(loop)
    for key in ("q", "qm", "tau", "x"):
        np.testing.assert_array_equal(a.signals[key], b.signals[key])
    assert a.metadata["engine"] == ("compiled" if native_available() else "python")


def test_a_pickled_or_copied_loop_runs_the_same(tmp_path):
    loop = _loop()
    ref = run_loop(loop)
    for other in (pickle.loads(pickle.dumps(loop)), loop.copy()):
        assert other is not loop and other.plant is not loop.plant
        r = run_loop(other)
        np.testing.assert_array_equal(r.q, ref.q)
        np.testing.assert_array_equal(r.tau, ref.tau)


def test_simulate_runs_a_loop_or_a_plant():
    loop = _loop()
    np.testing.assert_array_equal(fjmanip.simulate(loop).q, run_loop(loop).q)
    r = fjmanip.simulate(
        paper_plant("nominal"), paper_controller("dsac"), duration=0.3,
        q0=paper_initial_configuration(),
    )  # fmt: skip
    np.testing.assert_array_equal(r.q, run_loop(loop).q)


def test_engine_choice_and_registry():
    loop = _loop(duration=0.05)
    with pytest.raises(UnknownNameError, match="engine") as ei:
        run_loop(loop, "gpu")
    assert isinstance(ei.value, KeyError) and ei.value.known == ENGINES.names()

    class Picky(Engine):
        name = "picky"

        @classmethod
        def unsupported_reason(cls, loop):
            return "runs nothing"

        def run(self, loop, *, profile=False, progress=None):  # pragma: no cover
            raise AssertionError("never chosen")

    engines = Registry("engine", {"picky": Picky, "python": PythonEngine})
    assert run_loop(loop, "auto", engines=engines).metadata["engine"] == "python"
    with pytest.raises(ParameterError, match="runs nothing"):
        run_loop(loop, "picky", engines=engines)


def test_divergence_check_names_the_quantity():
    check = DivergenceCheck(10.0, 2)
    z = np.zeros(8)
    assert check(0, 0.0, 1e-3, np.ones(2), z) is None
    bad = check(4, 0.004, 1e-3, np.zeros(2), np.array([0, 0, 0, 11.0, 0, 0, 0, 0]))
    assert bad.quantity == "qm[1]" and bad.value == 11.0 and bad.samples == 5
    assert bad.time == pytest.approx(0.005)
    assert check(4, 0.004, 1e-3, np.array([np.nan, 0.0]), z).quantity.startswith("tau")
    assert check(4, 0.004, 1e-3, np.array([20.0, 0.0]), z).quantity == "tau"
    with pytest.raises(ParameterError, match="divergence_limit"):
        DivergenceCheck(0.0, 2)


def test_a_diverging_loop_keeps_its_partial_result():
    with pytest.raises(SimulationDiverged) as ei:
        run_loop(_loop(duration=1.0, divergence_limit=20.0))
    exc = ei.value
    assert exc.quantity == "tau" and exc.time == 0.0
    assert exc.result.status == "diverged" and len(exc.result) == 1


def test_build_loop_checks_before_running():
    with pytest.raises(ParameterError, match="divergence_limit"):
        _loop(divergence_limit=0.0)
    with pytest.raises(ParameterError, match="plant"):
        fjmanip.build_loop(
            "paper_two_link", paper_controller("dsac"), output=paper_output(),
            trajectory=paper_trajectory(), ideal_model=paper_ideal_model(), duration=1.0,
        )  # fmt: skip
