"""Reading real torque-sensor logs: jittered and dropped stamps, gaps, refusals by name."""

from __future__ import annotations

import numpy as np
import pytest
from friction_logs import stamps, stribeck_log, write_log

from fjmanip.errors import FjmanipError, ParameterError
from fjmanip.identify.friction import FrictionLog, read_friction_log
from fjmanip.identify.friction.log import GAP_FACTOR, MIN_SEGMENT


def test_jitter_and_dropped_samples_are_used_as_stamped_and_a_gap_splits(tmp_path):
    log = read_friction_log(stribeck_log(tmp_path / "a.csv.gz", seed=1, seconds=10.0))
    timing = log.timing()
    assert timing["gaps"] == 1 and timing["segments"] == 2
    assert timing["jitter_s"] > 1e-4  # the stamps are used as they are, not snapped
    assert timing["max_period_s"] > 0.4  # the half-second gap
    segs = log.segments()
    for s in segs:  # no segment reaches across the gap
        assert np.max(np.diff(log.t[s.slice])) < GAP_FACTOR * log.period
    assert timing["samples_used"] == sum(s.stop - s.start for s in segs) == log.t.size


def test_a_stretch_too_short_to_fit_is_left_out(tmp_path):
    t = np.concatenate([np.arange(100) * 1e-3, 1.0 + np.arange(MIN_SEGMENT - 1) * 1e-3])
    log = FrictionLog(t, ("j1",), np.sin(t)[:, None], tauf=np.zeros((t.size, 1)))
    assert [(s.start, s.stop) for s in log.segments()] == [(0, 100)]


@pytest.mark.parametrize(
    ("edit", "row"), [("duplicate", 6), ("decrease", 6)], ids=["duplicated", "decreasing"]
)
def test_duplicated_or_decreasing_stamps_are_refused_naming_the_row(tmp_path, edit, row):
    t = stamps(1000.0, 1.0, np.random.default_rng(0))
    t[5] = t[4] if edit == "duplicate" else t[4] - 1e-4
    path = write_log(tmp_path / "bad.csv", t, {"q_j1": np.sin(t), "tauf_j1": np.cos(t)})
    with pytest.raises(ParameterError, match=rf"row {row}") as err:
        read_friction_log(path)
    assert "bad.csv" in str(err.value)


def test_columns_are_renamed_and_a_log_without_torque_is_refused(tmp_path):
    t = np.arange(200) * 1e-3
    path = write_log(tmp_path / "raw.csv", t, {"angle": np.sin(t), "torque": np.cos(t)})
    log = read_friction_log(path, columns=["q_j2=angle", "tauf_j2=torque"])
    assert log.joints == ("j2",) and np.allclose(log.tauf[:, 0], np.cos(t), atol=1e-8)
    with pytest.raises(FjmanipError, match=r"tauf_|tauj_"):
        read_friction_log(write_log(tmp_path / "q.csv", t, {"q_j1": np.sin(t)}))


def test_non_utf8_and_nan_are_refused_with_the_file_named(tmp_path):
    bad = tmp_path / "bytes.csv"
    bad.write_bytes(b"t,q_j1,tauf_j1\n0,0,\xff\n")
    with pytest.raises(FjmanipError, match=r"bytes\.csv"):
        read_friction_log(bad)
    t = np.arange(100) * 1e-3
    tau = np.cos(t)
    tau[50] = np.nan
    with pytest.raises(FjmanipError, match=r"nan\.csv"):
        read_friction_log(write_log(tmp_path / "nan.csv", t, {"q_j1": t, "tauf_j1": tau}))


def test_a_log_over_the_row_limit_is_refused_before_it_is_parsed(tmp_path):
    t = np.arange(500) * 1e-3
    path = write_log(tmp_path / "big.csv", t, {"q_j1": t, "tauf_j1": t})
    with pytest.raises(FjmanipError, match=r"500|rows") as err:
        read_friction_log(path, max_rows=100)
    assert "big.csv" in str(err.value)
