"""A real Dask cluster on loopback (scheduler and workers as separate processes): a campaign
runs on it and survives a worker killed mid-run with every row present, once."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest
from store_reader import finished as _rows

from fjmanip.campaign import PaperStudy, ParameterSpace, campaign

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.slow


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def cluster():
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    flags = ["--no-dashboard"]
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", str(port), *flags], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    workers = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_worker",
                address,
                "--nthreads",
                "1",
                "--no-nanny",
                *flags,
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        for _ in range(2)
    ]
    try:
        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, workers
    finally:
        for p in [*workers, scheduler]:
            if p.poll() is None:
                p.kill()
            p.wait()


def test_a_campaign_on_a_real_cluster_survives_a_worker_killed_mid_run(cluster, tmp_path):
    address, workers = cluster
    study = PaperStudy(duration=10.0).prepare()
    space = ParameterSpace(grid={"stiffness": [150.0 + 50.0 * i for i in range(16)]})
    killed: list[int] = []

    def kill_one_when_some_rows_are_in():
        deadline = time.time() + 120
        while time.time() < deadline and _rows(tmp_path)[0] < 3:
            time.sleep(0.02)
        os.kill(workers[0].pid, signal.SIGKILL)
        killed.append(workers[0].pid)

    watcher = threading.Thread(target=kill_one_when_some_rows_are_in, daemon=True)
    watcher.start()
    result = campaign(study, space, tmp_path, executor="dask", scheduler=address, progress=False)
    watcher.join(timeout=5)
    assert killed and workers[0].wait(timeout=10) == -signal.SIGKILL
    assert result.computed == 16 and _rows(tmp_path) == (16, 16)
    assert [r["run_id"] for r in result.rows] == list(range(16))
    assert {r["status"] for r in result.rows} <= {"ok", "diverged"}  # none lost with the worker
    local = campaign(study, space, None, workers=1, progress=False)
    strip = [{k: v for k, v in r.items() if k != "wall_time_s"} for r in local.rows]
    assert strip == [{k: v for k, v in r.items() if k != "wall_time_s"} for r in result.rows]
