"""Every fjmanip error pickles as itself (errors raised in worker processes reach the parent)."""

from __future__ import annotations

import inspect
import pickle
from concurrent.futures import ProcessPoolExecutor

import pytest

import fjmanip.errors as E

SAMPLES = {
    "SimulationDiverged": (2.5, "tau", 3.0e6, None),
    "ControllerError": (1.0, "dsac", "inverse kinematics failed", None),
    "MemoryLimitError": (2**34, 2**33, "lower --duration"),
    "DimensionError": ("output", "m = 6", "m = 3", "choose six components"),
}


def _errors():
    for name in E.__all__:
        cls = getattr(E, name)
        if isinstance(cls, type) and issubclass(cls, E.FjmanipError):
            yield cls


def _make(cls):
    if cls.__name__ in SAMPLES:
        return cls(*SAMPLES[cls.__name__])
    sig = inspect.signature(cls.__init__)
    need = [
        p
        for p in list(sig.parameters.values())[1:]
        if p.default is inspect.Parameter.empty and p.kind == p.POSITIONAL_OR_KEYWORD
    ]
    return cls(*[f"arg{i}" for i in range(len(need))])  # fmt: skip


@pytest.mark.parametrize("cls", list(_errors()), ids=lambda c: c.__name__)
def test_every_error_pickles_with_its_message_and_data(cls):
    err = _make(cls)
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is cls and str(back) == str(err)
    public = {k: v for k, v in vars(err).items() if not k.startswith("_")}
    assert {k: v for k, v in vars(back).items() if not k.startswith("_")} == public
    assert isinstance(back, E.FjmanipError)


def _raise_in_worker():
    raise E.DimensionError("output", "m = 6", "m = 3", "choose six components")


def test_an_error_raised_in_a_worker_process_arrives_as_itself():
    with ProcessPoolExecutor(max_workers=1) as pool:
        with pytest.raises(E.DimensionError, match="m = 6") as info:
            pool.submit(_raise_in_worker).result()
    assert info.value.expected == "m = 6"


def test_an_error_whose_value_does_not_pickle_still_pickles_with_its_message():
    """A lambda as the offending value (a user's callable) no longer breaks a worker's error."""
    import pickle

    from fjmanip.errors import ParameterError

    err = ParameterError("trajectory", lambda t: t, "a Trajectory")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is ParameterError and back.name == "trajectory"
    assert "<lambda>" in str(back) and back.requirement == "a Trajectory"
