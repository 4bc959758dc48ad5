"""Fault injection: a run that raises, a worker that dies, a campaign killed mid-run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from faults import FAULTY

from fjmanip.campaign import ParameterSpace, campaign

HERE = Path(__file__).parent


def test_a_raising_run_and_a_dead_worker_fail_their_rows_not_the_campaign(tmp_path):
    space = ParameterSpace(grid={"fault": ["none", "raise", "kill"], "copy": [1.0, 2.0]})
    table = campaign(FAULTY, space, tmp_path, workers=2, progress=False)
    by = {(r["fault"], r["copy"]): r for r in table.rows}
    assert len(table.rows) == 6 and table.computed == 6
    for copy in (1.0, 2.0):
        assert by[("none", copy)]["status"] == "ok"
        raised, killed = by[("raise", copy)], by[("kill", copy)]
        assert raised["status"] == "failed" and "RuntimeError" in raised["diverged_quantity"]
        assert killed["status"] == "failed" and "worker process died" in killed["diverged_quantity"]
    again = campaign(FAULTY, space, tmp_path, workers=2, progress=False)
    assert again.computed == 0  # failed rows are finished rows: a resume keeps them


_CHILD = """
import sys
sys.path.insert(0, sys.argv[2])
from faults import FAULTY
from fjmanip.campaign import ParameterSpace, campaign
space = ParameterSpace(grid={"fault": ["none", "sleep"], "copy": [1.0, 2.0, 3.0]})
campaign(FAULTY, space, sys.argv[1], workers=2, progress=False)
"""


def _children(pid):
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux's /proc")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_a_killed_campaign_leaves_no_worker_behind(tmp_path, sig):
    proc = subprocess.Popen([sys.executable, "-c", _CHILD, str(tmp_path), str(HERE)])
    deadline = time.time() + 60
    workers = []
    while time.time() < deadline and len(workers) < 2:  # both workers started (sleeping)
        workers = _children(proc.pid)
        time.sleep(0.1)
    assert len(workers) >= 2, "the campaign's workers did not start"
    time.sleep(1.0)  # into the sleeping runs
    os.kill(proc.pid, sig)
    proc.wait(timeout=30)
    deadline = time.time() + 5
    while time.time() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if _alive(w)], "orphaned workers"


def test_ctrl_c_stops_a_campaign_at_once_with_its_workers(tmp_path):
    """Two workers hang in their runs (an hour each): Ctrl-C ends the campaign about at once,
    its queued runs dropped and its workers terminated, not waited for."""
    import multiprocessing
    import threading

    space = ParameterSpace(grid={"fault": ["sleep"], "copy": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]})
    threading.Timer(1.5, os.kill, (os.getpid(), signal.SIGINT)).start()  # a real Ctrl-C
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        campaign(FAULTY, space, tmp_path, workers=2, progress=False)
    assert time.perf_counter() - start < 30  # an hour per run had it waited for them
    assert multiprocessing.active_children() == []
