"""A Dask scheduler that is malformed or does not answer is one clear error naming --scheduler."""

from __future__ import annotations

import pytest

import fjmanip.campaign.runner as runner
from fjmanip.errors import ParameterError

distributed = pytest.importorskip("distributed")


@pytest.mark.parametrize(
    ("address", "says"), [("not a url:::", "malformed"), ("tcp://127.0.0.1:1", "none answered")]
)
def test_a_bad_scheduler_address_is_a_clear_error(monkeypatch, address, says):
    monkeypatch.setattr(runner, "SCHEDULER_TIMEOUT_S", 1.0)
    with pytest.raises(ParameterError, match=f"--scheduler.*{says}"):
        runner._connect(distributed, address)


def test_a_client_that_cannot_start_is_the_same_clear_error():
    class Broken:  # distributed.Client whose IO loop did not start (seen on a loaded CI)
        @staticmethod
        def Client(*args, **kwargs):
            raise AssertionError

    with pytest.raises(ParameterError, match=r"--scheduler.*could not start.*AssertionError"):
        runner._connect(Broken, "tcp://127.0.0.1:8786")
