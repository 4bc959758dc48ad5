"""Result objects: save/load round trip, atomic writes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fjmanip import SimulationResult, simulate
from fjmanip.errors import ResultFileError
from fjmanip.io import atomic_write_bytes
from fjmanip.paper import paper_controller


def test_round_trip(tmp_path):
    r = simulate("paper_two_link", paper_controller("dsac"), duration=0.1)
    p = r.save(tmp_path / "run")
    assert p.suffix == ".npz" and p.with_suffix(".json").is_file()
    back = SimulationResult.load(p)
    for k, v in r.signals.items():
        np.testing.assert_array_equal(back.signals[k], v)
    for k, v in r.controller_log.items():
        np.testing.assert_array_equal(back.controller_log[k], v)
    assert back.metadata["plant"]["name"] == "nominal"
    assert back.status == "ok"
    json.loads(p.with_suffix(".json").read_text())


def test_failed_write_leaves_no_file(tmp_path):
    target = tmp_path / "x.npz"
    target.write_bytes(b"old")

    def boom(fh):
        fh.write(b"partial")
        raise RuntimeError("crash mid-write")

    with pytest.raises(RuntimeError):
        atomic_write_bytes(target, boom)
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.npz"]


def test_missing_result(tmp_path):
    with pytest.raises(ResultFileError):
        SimulationResult.load(tmp_path / "nothing.npz")


def test_unknown_signal():
    r = SimulationResult({"t": np.zeros(1)})
    with pytest.raises(AttributeError, match="no signal"):
        r.nope  # noqa: B018


def test_atomic_writes_get_an_ordinary_file_mode(tmp_path):
    import os

    from fjmanip.io import atomic_write_text

    p = tmp_path / "a.txt"
    atomic_write_text(p, "one")
    assert p.stat().st_mode & 0o777 == 0o644  # not mkstemp's private 0600
    os.chmod(p, 0o640)
    atomic_write_text(p, "two")  # a rewrite keeps the file's own mode
    assert p.stat().st_mode & 0o777 == 0o640 and p.read_text() == "two"
