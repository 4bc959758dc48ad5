"""The run store: typed rows, one per run, streamed out; and ``fjmanip campaign status``."""

from __future__ import annotations

import csv
import subprocess
import sys
import time

import numpy as np
import pytest

from fjmanip.campaign import CampaignResult, PaperStudy, ParameterSpace, campaign, campaign_status
from fjmanip.campaign.point import failed_row
from fjmanip.campaign.store import STORE_FILE, RunStore, column_type, open_store
from fjmanip.cli import main

COLUMNS = ["run_id", "controller", "stiffness", "seed", "status", "rms_error", "settled"]
META = {"fingerprint": "abc", "runs": 3, "space": {"grid": {"controller": []}, "random": {}}}


def _store(path):
    return RunStore(path, META, COLUMNS, ["controller", "stiffness"])


def test_columns_are_typed_and_parameters_keep_theirs():
    assert column_type("run_id") == "INTEGER" and column_type("status") == "TEXT"
    assert column_type("rms_error") == "REAL" and column_type("stiffness", ["stiffness"]) == ""


def test_rows_go_in_once_and_come_out_typed_and_sorted(tmp_path):
    with _store(tmp_path / STORE_FILE) as store:
        for i in (2, 0, 1, 0):  # run 0 recorded twice: one row
            row = {"run_id": np.int64(i), "controller": "dsac", "stiffness": np.float64(500)}
            store.add({**row, "seed": i, "status": "ok", "rms_error": np.nan, "settled": "yes"})
        assert len(store) == 3 and list(store.done_ids()) == [0, 1, 2]
        rows = list(store.rows())
    assert [r["run_id"] for r in rows] == [0, 1, 2]
    assert rows[0] == {"run_id": 0, "controller": "dsac", "stiffness": 500.0, "seed": 0,
                       "status": "ok", "rms_error": None, "settled": "yes"}  # fmt: skip
    with _store(tmp_path / STORE_FILE) as again:  # reopened: the same campaign, resumed
        assert len(again) == 3 and again.counts() == {"ok": 3}
        out = again.export_csv(tmp_path / "table.csv")
    with open(out) as fh:
        table = list(csv.DictReader(fh))
    assert [t["run_id"] for t in table] == ["0", "1", "2"] and table[0]["rms_error"] == ""
    assert not list(tmp_path.glob(".table.csv.*"))  # written through a temporary file


def test_a_store_of_another_campaign_is_refused(tmp_path):
    from fjmanip.errors import ParameterError

    _store(tmp_path / STORE_FILE).close()
    with pytest.raises(ParameterError, match="different campaign"):
        RunStore(tmp_path / STORE_FILE, {**META, "fingerprint": "xyz"}, COLUMNS)


def test_a_folder_of_an_earlier_csv_campaign_is_refused_not_mixed(tmp_path):
    from fjmanip.errors import ParameterError

    (tmp_path / "runs.csv").write_text("run_id,stiffness\n0,500\n")
    study = PaperStudy(duration=0.5).prepare()
    with pytest.raises(ParameterError, match=r"fjmanip < 0\.5"):
        campaign(study, ParameterSpace(grid={"stiffness": [500.0]}), tmp_path, progress=False)


def test_a_folder_result_reads_its_rows_from_the_store(tmp_path):
    study = PaperStudy(duration=0.5).prepare()
    r = campaign(study, ParameterSpace(grid={"stiffness": [300.0, 500.0]}), tmp_path,
                 progress=False)  # fmt: skip
    assert isinstance(r, CampaignResult) and r.store == tmp_path / STORE_FILE
    assert [row["stiffness"] for row in r.iter_rows()] == [300.0, 500.0]
    assert r.rows == list(r.iter_rows())
    pd = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    back = pd.read_parquet(r.to_parquet(tmp_path / "table.parquet"))
    assert list(back["stiffness"]) == [300.0, 500.0] and list(back.columns) == r.columns
    assert main(["campaign", "export", str(tmp_path)]) == 0  # the command: the same file
    assert pd.read_parquet(tmp_path / "table.parquet").equals(back)
    assert main(["campaign", "export", str(tmp_path), str(tmp_path / "t.csv")]) == 0
    assert (tmp_path / "t.csv").read_text() == (tmp_path / "table.csv").read_text()


def test_the_parquet_schema_is_fixed_so_two_campaigns_concatenate(tmp_path):
    """A column of nulls (nothing diverged) is float64 as when something did."""
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    study = PaperStudy(duration=0.5).prepare()
    calm = campaign(study, ParameterSpace(grid={"gain_scale": [1.0]}), tmp_path / "a",
                    progress=False)  # fmt: skip
    wild = campaign(study, ParameterSpace(grid={"gain_scale": [30.0]}), tmp_path / "b",
                    progress=False)  # fmt: skip
    a = pq.read_table(calm.to_parquet(tmp_path / "a.parquet"))
    b = pq.read_table(wild.to_parquet(tmp_path / "b.parquet"))
    assert a.schema.field("diverged_at_s").type == pa.float64()
    assert a.schema.equals(b.schema)
    both = pa.concat_tables([a, b])
    assert both.num_rows == 2 and both.column("diverged_at_s").null_count == 1


def test_status_gives_progress_and_failures_and_exits_1_on_a_failed_run(tmp_path, capsys):
    study = PaperStudy(duration=0.5).prepare()
    space = ParameterSpace(grid={"gain_scale": [1.0, 30.0]})
    campaign(study, space, tmp_path, workers=1, progress=False)
    st = campaign_status(tmp_path)
    assert (st.runs, st.finished, st.counts, st.writer) == (2, 2, {"diverged": 1, "ok": 1}, None)
    assert [p["run_id"] for p in st.problems] == [1] and st.problems[0]["gain_scale"] == 30.0
    assert main(["campaign", "status", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "2 of 2 runs recorded (100.0 %), not running" in out
    assert "run 1 [gain_scale=30]: diverged at" in out
    store, _ = open_store(tmp_path)
    with store:  # a run whose worker died: status says so and exits 1
        store.add({**failed_row({"gain_scale": 9.0}, 2, 2, "its worker process died"),
                   "run_id": 2})  # fmt: skip
    assert main(["campaign", "status", str(tmp_path)]) == 1
    assert "run 2 [gain_scale=9]: failed (its worker process died)" in capsys.readouterr().out


_HOLD = """
import sys, time
from pathlib import Path
from fjmanip.campaign.runner import folder_lock
with folder_lock(Path(sys.argv[1])):
    print("held", flush=True)
    time.sleep(60)
"""


def test_status_names_the_process_writing_to_the_folder(tmp_path):
    study = PaperStudy(duration=0.5).prepare()
    campaign(study, ParameterSpace(grid={"stiffness": [500.0]}), tmp_path, progress=False)
    proc = subprocess.Popen([sys.executable, "-c", _HOLD, str(tmp_path)], stdout=subprocess.PIPE,
                            text=True)  # fmt: skip
    try:
        assert proc.stdout.readline().strip() == "held"
        assert campaign_status(tmp_path).writer == proc.pid
    finally:
        proc.kill()
        proc.wait()
    deadline = time.time() + 10
    while campaign_status(tmp_path).writer is not None and time.time() < deadline:
        time.sleep(0.05)
    assert campaign_status(tmp_path).writer is None


def test_status_of_a_folder_without_a_store_is_a_clear_error(tmp_path):
    from fjmanip.errors import RunStoreError

    with pytest.raises(RunStoreError, match="no run store"):
        campaign_status(tmp_path)
