"""Running a campaign: every point of a space on a scenario, locally or on a Dask cluster.

Each run is reduced to its metrics inside the worker (full results only on request) and
becomes one typed row (parameters, seed, metrics, versions) of the folder's run store
(:mod:`~fjmanip.campaign.store`, SQLite, one transaction per finished run): an interrupted
campaign loses at most the runs in flight, and :func:`campaign` on the same folder
**resumes**, skipping finished runs. Points are drawn as they are run and rows stay on
disk, so a campaign's memory does not grow with its number of runs. When every run is
done, ``table.csv`` (sorted by run) is exported atomically. The same scenario, space and
seed give the same table.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._optional import optional_import
from ..errors import MemoryLimitError, OutputPathError, ParameterError
from ..io import atomic_write_bytes, atomic_write_text, ensure_directory, to_jsonable
from ..io import folder_lock as _folder_lock
from ..loop.closed_loop import memory_budget
from ..versions import versions
from .executors import Task, iter_dask, iter_local
from .point import columns as _columns
from .point import failed_row, run_point
from .progress import Progress
from .scenario import Scenario
from .space import ParameterSpace
from .store import STORE_FILE, RunStore, open_store

__all__ = [
    "EXECUTORS",
    "CampaignResult",
    "CampaignStatus",
    "campaign",
    "campaign_status",
    "export_table",
    "failed_row",
    "folder_lock",
    "run_point",
]

#: Where runs execute.
EXECUTORS: tuple[str, ...] = ("local", "dask")

_LOCK = ".campaign.lock"
#: Bytes one row takes in memory per column, at most (a Python dict of typed values, and
#: its copy in the in-memory store of a campaign without a folder).
ROW_BYTES_PER_COLUMN = 200


class CampaignResult:
    """A campaign's table and how it was made.

    Attributes
    ----------
    columns : list of str
        The table's columns.
    computed : int
        Runs computed by this call (the others were already in the folder).
    skipped : int
        Runs found finished and not recomputed.
    wall_time_s : float
        This call's wall time, s.
    path : pathlib.Path or None
        The exported ``table.csv``, if the campaign had a folder.
    metadata : dict
        The campaign's description (scenario, space, runs, versions, fingerprint).
    """

    def __init__(
        self,
        rows: list[dict[str, Any]] | None,
        columns: list[str],
        computed: int,
        skipped: int,
        wall_time_s: float,
        path: Path | None = None,
        metadata: dict[str, Any] | None = None,
        store: Path | None = None,
    ) -> None:
        self._rows = rows
        self.columns = columns
        self.computed, self.skipped, self.wall_time_s = computed, skipped, wall_time_s
        self.path = path
        self.metadata = dict(metadata or {})
        self.store = store

    def iter_rows(self) -> Iterator[dict[str, Any]]:
        """The rows by ``run_id``, one at a time (from the folder's store when it has one)."""
        if self._rows is not None:
            yield from self._rows
            return
        assert self.store is not None
        store, _ = open_store(self.store.parent)
        with store:
            yield from store.rows()

    @property
    def rows(self) -> list[dict[str, Any]]:
        """One row per run, sorted by ``run_id`` (typed values, None where not computed).

        A folder's rows are read from its store on first use, after checking that they
        fit in memory (:class:`~fjmanip.errors.MemoryLimitError` otherwise: use
        :meth:`iter_rows` or ``table.csv``).
        """
        if self._rows is None:
            _check_rows_fit(int(self.metadata.get("runs", 0)), len(self.columns),
                            "iterate CampaignResult.iter_rows() or read table.csv")  # fmt: skip
            self._rows = list(self.iter_rows())
        return self._rows

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame (extra ``data``), ``attrs`` holding the metadata."""
        pd = optional_import("pandas", "data")
        frame = pd.DataFrame(self.rows, columns=self.columns)
        frame.attrs = dict(self.metadata)
        return frame

    def to_parquet(self, path: str | Path) -> Path:
        """Write the table as Parquet (pandas with pyarrow, extra ``data``), atomically.

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write.
        """
        pa = optional_import("pyarrow", "data")
        import pyarrow.parquet as pq  # type: ignore[import-untyped]

        target = Path(path)
        frame = self.to_pandas()
        frame.attrs = {}  # the description is campaign.json's and the store's
        schema = pa.schema([(c, _arrow_type(pa, c, frame[c])) for c in self.columns])
        table = pa.Table.from_pandas(frame, schema=schema, preserve_index=False)
        atomic_write_bytes(target, lambda fh: pq.write_table(table, fh))
        return target

    def __repr__(self) -> str:
        return (
            f"CampaignResult({self.metadata.get('runs', '?')} runs, {self.computed} computed, "
            f"{self.skipped} skipped, {self.wall_time_s:.3g} s, path={self.path})"
        )


def _check_rows_fit(runs: int, n_columns: int, hint: str) -> None:
    """Refuse to hold ``runs`` rows in memory where they would not fit (:func:`memory_budget`)."""
    needed = runs * n_columns * ROW_BYTES_PER_COLUMN
    avail, _, budget = memory_budget()
    if needed > budget:
        raise MemoryLimitError(needed, avail, f"{runs} rows do not fit in memory: {hint}")


def _fingerprint(scenario: Scenario, space: ParameterSpace, columns: Sequence[str]) -> str:
    """The campaign's identity: its scenario, its space's definition and its columns."""
    spec = {"scenario": scenario.describe(), "space": space.describe(),
            "columns": list(columns)}  # fmt: skip
    return hashlib.sha256(json.dumps(to_jsonable(spec), sort_keys=True).encode()).hexdigest()


def _todo(points: Iterator[dict[str, Any]], done: np.ndarray) -> Iterator[Task]:
    """The points not yet done, numbered; ``done`` holds the finished ids, ascending."""
    k = 0
    for i, point in enumerate(points):
        while k < len(done) and done[k] < i:
            k += 1
        if k < len(done) and done[k] == i:
            continue
        yield i, point


def campaign(
    scenario: Scenario,
    space: ParameterSpace,
    out: str | Path | None = None,
    *,
    executor: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    keep_results: bool = False,
    progress: bool = True,
) -> CampaignResult:
    """Run every point of ``space`` on ``scenario``; one row of metrics per run.

    Parameters
    ----------
    scenario : Scenario
        The base run (e.g. :class:`~fjmanip.campaign.PaperStudy`), picklable.
    space : ParameterSpace
        The points; names and ranges are checked against the scenario before any run.
        They are drawn as they are run: a space of any size costs no memory of its own.
    out : str or pathlib.Path, optional
        A folder for the run store ``runs.sqlite`` (one transaction per finished run),
        ``table.csv`` (exported at the end) and ``campaign.json``; an existing folder of
        the same campaign is resumed. ``None``: keep nothing on disk (the rows are then
        held in memory, and a space whose rows would not fit is refused at once).
    executor : {"local", "dask"}, optional
        ``"local"``: processes on this machine (``workers`` of them; inline for one);
        ``"dask"``: a Dask cluster (extra ``dask``), local unless ``scheduler`` is given.
    workers : int, optional
        Worker processes; the machine's cores by default.
    scheduler : str, optional
        An existing Dask scheduler's address, e.g. ``"tcp://HOST:8786"``.
    keep_results : bool, optional
        Also save every run's full result in ``out/results/``.
    progress : bool, optional
        Show a progress bar on standard error.

    Raises
    ------
    ParameterError
        A bad option, or a folder that holds another campaign.
    RunStoreError
        The folder's store is not one, is corrupted, or is of a newer layout.
    OutputPathError
        Another campaign is writing to the folder, or it cannot be written.
    MemoryLimitError
        ``out=None`` and the rows would not fit in memory.
    """
    if executor not in EXECUTORS:
        raise ParameterError("executor", executor, f"one of {', '.join(EXECUTORS)}")
    if scheduler and executor != "dask":
        raise ParameterError("scheduler", scheduler, "used with executor='dask'")
    scenario.check(space)
    if out is not None and Path(out).is_dir():  # a busy folder refused before any design
        holder = _writer(Path(out))
        if holder is not None:
            raise OutputPathError(
                str(out), f"another campaign (process {holder if holder > 0 else 'unknown'}) "
                "is writing to it; wait for it to finish, or give another folder (--out)",
            )  # fmt: skip
    scenario = scenario.prepare(space)
    first = next(space.iter_points())
    probe = scenario.build(first, space.seed)  # sizes for the columns; nothing runs
    columns = _columns(space, probe.n)
    runs = len(space)
    if out is None:
        _check_rows_fit(runs, len(columns), "give the campaign a folder (out=, --out)")
    t0 = time.perf_counter()
    folder = None if out is None else ensure_directory(out)
    meta = {
        "scenario": scenario.describe(),
        "space": space.describe(),
        "runs": runs,
        "versions": versions(),
        "fingerprint": _fingerprint(scenario, space, columns),
    }
    with contextlib.ExitStack() as held:
        keep = None
        if folder is not None:
            held.enter_context(folder_lock(folder))  # one campaign at a time in a folder
            store = held.enter_context(_open_folder(folder, meta, columns, space.names))
            keep = str(ensure_directory(folder / "results")) if keep_results else None
        else:
            store = held.enter_context(RunStore(None, meta, columns, space.names))
        done = np.fromiter(store.done_ids(), dtype=np.int64)
        tasks = _todo(space.iter_points(), done)
        bar = Progress(runs, len(done), enabled=progress)
        n_workers = workers or os.cpu_count() or 1
        args = (scenario, space.seed, keep)
        it = (
            iter_dask(tasks, args, n_workers, scheduler, runs - len(done))
            if executor == "dask"
            else iter_local(tasks, args, n_workers)
        )
        computed = 0
        for row in it:
            try:
                store.add(row)
            except OutputPathError as exc:  # a full disk, a folder made read-only mid-run
                raise OutputPathError(
                    exc.path, f"{exc.reason} after {len(done) + computed} of {runs} runs "
                    "were recorded; those rows are kept and the campaign resumes from them "
                    "when run again on this folder once it can be written",
                ) from None  # fmt: skip
            computed += 1
            bar.update()
        if folder is None:
            return CampaignResult(list(store.rows()), columns, computed, len(done),
                                  time.perf_counter() - t0, None, meta)  # fmt: skip
        table = store.export_csv(folder / "table.csv")
    wall = time.perf_counter() - t0
    return CampaignResult(None, columns, computed, len(done), wall, table, meta,
                          store=folder / STORE_FILE)  # fmt: skip


@dataclass(frozen=True)
class CampaignStatus:
    """Where a campaign folder stands (:func:`campaign_status`, ``fjmanip campaign status``).

    Attributes
    ----------
    folder : pathlib.Path
        The folder.
    runs : int
        Runs in the campaign.
    finished : int
        Runs recorded.
    counts : dict of str to int
        Recorded runs by status (``ok``, ``diverged``, ``failed``, ...).
    problems : list of dict
        The recorded runs that did not end ``ok`` (``run_id``, the parameters, ``status``,
        ``diverged_at_s``, ``diverged_quantity``), by run.
    writer : int or None
        The process id of a campaign writing to the folder now, if any.
    metadata : dict
        The campaign's description as stored.
    """

    folder: Path
    runs: int
    finished: int
    counts: dict[str, int]
    problems: list[dict[str, Any]]
    writer: int | None
    metadata: dict[str, Any]


def campaign_status(folder: str | Path) -> CampaignStatus:
    """Read a campaign folder's progress and its failures so far; safe while it runs.

    Parameters
    ----------
    folder : str or pathlib.Path
        The campaign's folder (``--out``).

    Raises
    ------
    RunStoreError
        No run store there, or one that cannot be read.
    """
    folder = Path(folder)
    store, meta = open_store(folder)
    with store:
        keep = ["run_id", *meta["space"]["grid"], *meta["space"]["random"], "status",
                "diverged_at_s", "diverged_quantity"]  # fmt: skip
        problems = [{k: r[k] for k in keep if k in r} for r in store.rows("status != 'ok'")]
        counts, finished = store.counts(), len(store)
    return CampaignStatus(folder, int(meta["runs"]), finished, counts, problems,
                          _writer(folder), meta)  # fmt: skip


def _arrow_type(pa: Any, name: str, values: Any) -> Any:
    """A column's Arrow type, fixed by its name, not by the data it happens to hold.

    The store's types (:func:`~fjmanip.campaign.store.column_type`): integers, text, and
    numbers (float64, also for a column of nulls, e.g. ``diverged_at_s`` when nothing
    diverged); a parameter column is text when its values are names, else float64. Two
    campaigns' exports therefore concatenate.
    """
    from .store import column_type

    kind = column_type(name)
    if kind == "INTEGER":
        return pa.int64()
    if kind == "TEXT":
        return pa.string()
    present = [v for v in values if v is not None and v == v]
    if present and all(isinstance(v, str) for v in present):
        return pa.string()
    return pa.float64()


def export_table(folder: str | Path, path: str | Path | None = None) -> Path:
    """Write a campaign folder's finished rows as CSV or Parquet, by ``path``'s suffix.

    Safe while the campaign runs (the rows finished so far). CSV is streamed from the
    store; Parquet needs pandas and pyarrow (extra ``data``) and the rows in memory.

    Parameters
    ----------
    folder : str or pathlib.Path
        The campaign's folder.
    path : str or pathlib.Path, optional
        The file to write; ``FOLDER/table.parquet`` by default.

    Raises
    ------
    ParameterError
        A suffix other than ``.csv`` or ``.parquet``.
    RunStoreError
        No readable store in ``folder``.
    """
    folder = Path(folder)
    target = folder / "table.parquet" if path is None else Path(path)
    if target.suffix not in (".csv", ".parquet"):
        raise ParameterError("path", str(target), "a .csv or .parquet file")
    store, meta = open_store(folder)
    with store:
        if target.suffix == ".csv":
            return store.export_csv(target)
        _check_rows_fit(len(store), len(store.columns), "export to .csv instead")
        rows = list(store.rows())
    return CampaignResult(rows, store.columns, 0, 0, 0.0, None, meta).to_parquet(target)


def _writer(folder: Path) -> int | None:
    """The process holding ``folder``'s lock (a campaign writing to it), or None."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        return None
    lock = folder / _LOCK
    if not lock.is_file():
        return None
    fd = os.open(lock, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        text = _lock_holder(fd)
        return int(text) if text.isdigit() else -1
    finally:
        os.close(fd)  # releases a lock taken here
    return None


def _lock_holder(fd: int) -> str:
    """The process id :func:`folder_lock` wrote in the lock file (empty if none)."""
    return os.pread(fd, 32, 0).decode(errors="replace").strip()


@contextlib.contextmanager
def folder_lock(folder: Path) -> Iterator[None]:
    """Hold ``folder`` for one campaign (:func:`fjmanip.io.folder_lock` on ``.campaign.lock``).

    Parameters
    ----------
    folder : pathlib.Path
        The campaign's folder.

    Raises
    ------
    OutputPathError
        If another process holds it (the message gives its process id).
    """
    with _folder_lock(folder, _LOCK, "campaign"):
        yield


def _open_folder(
    folder: Path, meta: dict[str, Any], columns: list[str], parameters: Sequence[str]
) -> RunStore:
    """The folder's run store (made if new), after checking it holds this campaign."""
    if (folder / "runs.csv").is_file() and not (folder / STORE_FILE).is_file():
        raise ParameterError(
            "out", str(folder), "a new folder, or this one without runs.csv: it holds a "
            "campaign of fjmanip < 0.5, whose rows runs.csv keeps (their table.csv is final)",
        )  # fmt: skip
    info = folder / "campaign.json"
    if info.is_file():
        try:
            known = json.loads(info.read_text()).get("fingerprint")
        except (ValueError, OSError):
            known = None  # the store decides
        if known is not None and known != meta["fingerprint"]:
            raise ParameterError("out", str(folder), "a new folder: it holds a different campaign")
    store = RunStore(folder / STORE_FILE, meta, columns, parameters)
    atomic_write_text(info, json.dumps(to_jsonable(meta), indent=2))
    return store
