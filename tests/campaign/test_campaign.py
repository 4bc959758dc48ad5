"""Campaigns: spaces, checks before running, local and Dask execution, resume, tables."""

from __future__ import annotations

import csv
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from store_reader import finished as _finished

from fjmanip.campaign import (
    LogUniform,
    Normal,
    PaperStudy,
    ParameterSpace,
    Progress,
    Uniform,
    campaign,
)
from fjmanip.errors import ParameterError, UnknownNameError


@pytest.fixture(scope="module")
def study():
    return PaperStudy(duration=1.0).prepare()


SPACE = ParameterSpace(
    grid={"controller": ["dsac", "fixed_gain"], "stiffness": [150.0, 500.0]},
    random={"link_mass_scale": Uniform(0.8, 1.2)},
    samples=2,
    seed=3,
)


def _strip(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def test_spaces_are_deterministic_and_checked():
    assert len(SPACE) == 8 and SPACE.points() == SPACE.points()
    assert SPACE.points() != ParameterSpace(SPACE.grid, SPACE.random, 2, seed=4).points()
    pts = ParameterSpace(random={"x": LogUniform(1.0, 100.0)}, samples=200, seed=0).points()
    v = np.array([p["x"] for p in pts])
    assert v.min() >= 1.0 and v.max() <= 100.0 and 5 < np.median(v) < 20  # about 10
    with pytest.raises(ParameterError, match="low < high"):
        ParameterSpace(random={"x": Uniform(2.0, 1.0)})
    with pytest.raises(ParameterError, match="grid or random"):
        ParameterSpace(grid={"x": [1.0]}, random={"x": Uniform(0.0, 1.0)})


@pytest.mark.parametrize(
    ("space", "error", "match"),
    [
        (ParameterSpace(grid={"stifness": [1.0]}), UnknownNameError, "stifness.*stiffness"),
        (ParameterSpace(grid={"stiffness": [-5.0]}), ParameterError, "positive"),
        (ParameterSpace(random={"stiffness": Uniform(-1.0, 100.0)}), ParameterError, "positive"),
        (ParameterSpace(random={"link_mass_scale": Normal(1.0, 0.1)}), ParameterError, "clipped"),
        (ParameterSpace(grid={"controller": ["pid"]}), ParameterError, "dsac"),
    ],
)
def test_a_bad_name_or_range_is_refused_before_anything_runs(study, tmp_path, space, error, match):
    with pytest.raises(error, match=match):
        campaign(study, space, tmp_path / "c", progress=False)
    assert not (tmp_path / "c").exists()  # nothing was written, nothing ran


def test_local_processes_and_a_dask_local_cluster_give_the_same_table(study):
    pytest.importorskip("distributed")
    inline = campaign(study, SPACE, None, workers=1, progress=False)
    procs = campaign(study, SPACE, None, workers=2, progress=False)
    dask = campaign(study, SPACE, None, executor="dask", workers=2, progress=False)
    assert _strip(inline.rows) == _strip(procs.rows) == _strip(dask.rows)
    assert [r["run_id"] for r in dask.rows] == list(range(8))
    assert {r["controller"] for r in dask.rows} == {"dsac", "fixed_gain"}


def test_a_diverging_run_is_recorded_not_fatal(study, tmp_path):
    space = ParameterSpace(grid={"gain_scale": [1.0, 30.0]})
    r = campaign(study, space, tmp_path, workers=1, progress=False)
    ok, bad = r.rows
    assert ok["status"] == "ok" and bad["status"] == "diverged"
    assert bad["diverged_quantity"] == "tau" and 0 < bad["diverged_at_s"] < 1.0
    with open(tmp_path / "table.csv") as fh:
        assert [row["status"] for row in csv.DictReader(fh)] == ["ok", "diverged"]


_KILLED = """
import sys
from fjmanip.campaign import PaperStudy, ParameterSpace, campaign
K = [150.0, 200.0, 300.0, 400.0, 500.0, 600.0, 800.0, 1000.0]
space = ParameterSpace(grid={"stiffness": K})
campaign(PaperStudy(duration=2.0).prepare(), space, sys.argv[1], workers=1, progress=False)
"""


def test_a_killed_campaign_resumes_with_only_the_missing_runs(tmp_path):
    out = tmp_path / "c"
    proc = subprocess.Popen([sys.executable, "-c", _KILLED, str(out)])
    deadline = time.time() + 120
    while time.time() < deadline:  # wait for some finished rows, then kill it hard
        if _finished(out)[0] >= 2:
            break
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    finished, distinct = _finished(out)
    assert 2 <= finished < 8 and distinct == finished
    space = ParameterSpace(
        grid={"stiffness": [150.0, 200.0, 300.0, 400.0, 500.0, 600.0, 800.0, 1000.0]}
    )
    study = PaperStudy(duration=2.0).prepare()
    resumed = campaign(study, space, out, workers=1, progress=False)
    assert resumed.skipped == finished and resumed.computed == 8 - finished
    fresh = campaign(study, space, None, workers=1, progress=False)
    assert _strip(resumed.rows) == _strip(fresh.rows)
    again = campaign(study, space, out, workers=1, progress=False)
    assert again.computed == 0 and again.skipped == 8
    assert _finished(out) == (8, 8)  # no run twice


def test_a_folder_of_another_campaign_is_refused(study, tmp_path):
    campaign(study, ParameterSpace(grid={"stiffness": [500.0]}), tmp_path, progress=False)
    with pytest.raises(ParameterError, match="different campaign"):
        campaign(study, ParameterSpace(grid={"stiffness": [400.0]}), tmp_path, progress=False)


def test_the_table_as_pandas(study):
    pytest.importorskip("pandas")
    r = campaign(study, ParameterSpace(grid={"stiffness": [300.0, 500.0]}), None, progress=False)
    frame = r.to_pandas()
    assert list(frame["stiffness"]) == [300.0, 500.0] and "rms_error" in frame
    assert frame.attrs["runs"] == 2


def test_progress_line():
    import io

    buf = io.StringIO()
    bar = Progress(4, stream=buf)
    for _ in range(4):
        bar.update()
    assert "4/4 runs" in buf.getvalue() and "runs/s" in buf.getvalue()


def test_a_space_whose_rows_cannot_be_held_is_refused_at_once_without_a_folder(study):
    from fjmanip.errors import MemoryLimitError

    huge = ParameterSpace(random={"stiffness": Uniform(150.0, 1000.0)}, samples=10**12)
    with pytest.raises(MemoryLimitError, match=r"give the campaign a folder \(out=, --out\)"):
        campaign(study, huge, None, workers=1, progress=False)


def test_a_huge_space_is_streamed_into_its_folder(study, tmp_path, monkeypatch):
    """10⁸ points: drawn as they run, rows on disk; memory stays that of a few runs."""
    import tracemalloc

    from fjmanip.campaign.store import RunStore

    huge = ParameterSpace(random={"stiffness": Uniform(150.0, 1000.0)}, samples=10**8)
    assert len(huge) == 10**8
    real, added = RunStore.add, []

    def add(self, row):
        real(self, row)
        added.append(row["run_id"])
        if len(added) == 3:
            raise KeyboardInterrupt  # stop the campaign after three runs

    monkeypatch.setattr(RunStore, "add", add)
    tracemalloc.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            campaign(study, huge, tmp_path, workers=1, progress=False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert added == [0, 1, 2] and _finished(tmp_path) == (3, 3)
    assert peak < 64 * 2**20  # a list of 10⁸ points alone would take tens of GB


def test_a_second_campaign_on_a_folder_in_use_is_refused_and_a_killed_one_frees_it(tmp_path):
    from fjmanip.errors import OutputPathError

    out = tmp_path / "c"
    proc = subprocess.Popen([sys.executable, "-c", _KILLED, str(out)])
    deadline = time.time() + 120
    while time.time() < deadline and _finished(out)[0] < 1:
        time.sleep(0.02)
    space = ParameterSpace(
        grid={"stiffness": [150.0, 200.0, 300.0, 400.0, 500.0, 600.0, 800.0, 1000.0]}
    )
    study = PaperStudy(duration=2.0).prepare()
    try:
        with pytest.raises(OutputPathError, match=rf"another campaign \(process {proc.pid}\)"):
            campaign(study, space, out, workers=1, progress=False)
    finally:
        os.kill(proc.pid, signal.SIGKILL)  # the kernel drops its lock with it
        proc.wait()
    resumed = campaign(study, space, out, workers=1, progress=False)
    assert resumed.computed + resumed.skipped == 8
    ids = [r["run_id"] for r in resumed.rows]
    assert ids == list(range(8)) and _finished(out) == (8, 8)  # every run once


@pytest.mark.parametrize(
    ("damage", "error", "says"),
    [
        ("another file in its place", "RunStoreError", "not an SQLite database"),
        ("pages overwritten", "RunStoreError", "run store"),
        ("truncated", "RunStoreError", "run store"),
        ("a newer layout", "RunStoreError", "newer than this fjmanip"),
        ("another campaign's store", "ParameterError", "different campaign"),
    ],
)
def test_a_damaged_or_foreign_store_is_refused_with_its_reason(
    study, tmp_path, damage, error, says
):
    import sqlite3

    from fjmanip import errors

    space = ParameterSpace(grid={"stiffness": [300.0, 500.0]})
    campaign(study, space, tmp_path, workers=1, progress=False)
    path = tmp_path / "runs.sqlite"
    data = bytearray(path.read_bytes())
    if damage == "another file in its place":
        path.write_text("run_id,stiffness\n0,300\n")
    elif damage == "pages overwritten":
        data[100 : len(data) - 100] = b"\xff" * (len(data) - 200)
        path.write_bytes(bytes(data))
    elif damage == "truncated":
        path.write_bytes(bytes(data[: len(data) // 2 + 7]))
    elif damage == "a newer layout":
        db = sqlite3.connect(path)
        db.execute("PRAGMA user_version = 99")
        db.close()
    else:
        other = tmp_path / "other"
        campaign(study, ParameterSpace(grid={"stiffness": [400.0]}), other, progress=False)
        (tmp_path / "campaign.json").unlink()  # only the store can tell
        path.write_bytes((other / "runs.sqlite").read_bytes())
    with pytest.raises(getattr(errors, error), match=says):
        campaign(study, space, tmp_path, workers=1, progress=False)


def test_rows_keep_their_types_in_the_store(study, tmp_path):
    space = ParameterSpace(grid={"controller": ["dsac"], "stiffness": [300.0, 500.0]})
    fresh = campaign(study, space, None, workers=1, progress=False)
    stored = campaign(study, space, tmp_path, workers=1, progress=False)
    again = campaign(study, space, tmp_path, workers=1, progress=False)
    for r in (fresh.rows, stored.rows, again.rows):
        assert [type(r[0][c]) for c in ("run_id", "controller", "stiffness", "seed")] == [
            int, str, float, int,
        ]  # fmt: skip
        assert isinstance(r[0]["rms_error"], float) and r[0]["status"] == "ok"
    assert _strip(fresh.rows) == _strip(stored.rows) == _strip(again.rows)


_FULL_DISK = """
import resource, signal, sys
from pathlib import Path
from fjmanip.campaign import PaperStudy, ParameterSpace, campaign
from fjmanip.campaign.store import RunStore
from fjmanip.errors import OutputPathError

real, calls = RunStore.add, []

def add(self, row):
    calls.append(row["run_id"])
    if len(calls) == 3:  # the disk fills up: no file may grow any more
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails instead
        wal = (Path(sys.argv[1]) / "runs.sqlite-wal").stat().st_size
        resource.setrlimit(resource.RLIMIT_FSIZE, (wal, resource.RLIM_INFINITY))
    real(self, row)

RunStore.add = add
space = ParameterSpace(grid={"stiffness": [300.0, 400.0, 500.0, 800.0]})
try:
    campaign(PaperStudy(duration=1.0).prepare(), space, sys.argv[1], workers=1, progress=False)
except OutputPathError as exc:
    print(exc)
    sys.exit(3)
"""


def test_a_full_disk_mid_campaign_is_one_error_saying_what_was_kept(study, tmp_path):
    """A real write failure: the process may not grow any file (RLIMIT_FSIZE) after 2 runs."""
    done = subprocess.run(
        [sys.executable, "-c", _FULL_DISK, str(tmp_path)], capture_output=True, text=True
    )
    assert done.returncode == 3, done.stderr
    assert re.search(r"after 2 of 4 runs were recorded; those rows are kept", done.stdout)
    assert _finished(tmp_path) == (2, 2)
    space = ParameterSpace(grid={"stiffness": [300.0, 400.0, 500.0, 800.0]})
    resumed = campaign(study, space, tmp_path, workers=1, progress=False)
    assert resumed.skipped == 2 and resumed.computed == 2


def test_the_papers_plant_takes_the_per_joint_scales_its_check_accepts():
    """rotor_inertia_scale[1] and friction_scale[0] pass the name check: each acts on its
    joint alone (the shared perturbation of fjmanip.campaign.perturb)."""
    study = PaperStudy(plant="nonlinear")
    base = study._plant({})
    p = study._plant({"rotor_inertia_scale[1]": 2.0, "friction_scale[0]": 3.0})
    np.testing.assert_allclose(p.motor.rotor_inertia, base.motor.rotor_inertia * [1.0, 2.0])
    v = np.array([0.4, -0.3])
    np.testing.assert_allclose(
        p.motor.friction.torque(v), base.motor.friction.torque(v) * [3.0, 1.0], rtol=1e-12
    )
    with pytest.raises(ParameterError, match="tanh friction"):
        PaperStudy()._plant({"friction_scale[1]": 2.0})  # the nominal plant has none


def test_per_run_seeds_are_independent_streams_of_the_campaign_seed():
    """SeedSequence(seed).spawn: run i of seed 8 no longer shares run i + 1 of seed 7's noise."""
    import numpy as np

    from fjmanip.campaign.executors import run_seed

    seeds = {(s, i): run_seed(s, i) for s in (7, 8) for i in range(50)}
    assert len(set(seeds.values())) == len(seeds)  # no two runs share a stream
    assert all(seeds[(8, i)] != seeds[(7, i + 1)] for i in range(49))
    child = np.random.SeedSequence(8).spawn(3)[2]
    assert run_seed(8, 2) == int(child.generate_state(1, np.uint32)[0])  # the spawned child
    assert run_seed(8, 2) == run_seed(8, 2)  # reproducible


def test_a_busy_folder_is_refused_before_the_scenario_is_designed(tmp_path):
    """The second campaign was refused only after its design (20 s on an arm)."""
    from fjmanip.campaign.runner import folder_lock
    from fjmanip.errors import OutputPathError

    class Designing(PaperStudy):
        def prepare(self, space=None):
            raise AssertionError("designed before the folder was checked")

    out = tmp_path / "c"
    out.mkdir()
    with folder_lock(out):
        with pytest.raises(OutputPathError, match=rf"another campaign \(process {os.getpid()}\)"):
            campaign(Designing(duration=0.5), ParameterSpace(grid={"stiffness": [500.0]}), out,
                     progress=False)  # fmt: skip
