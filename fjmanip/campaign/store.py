"""A campaign's run store: one SQLite database per folder, one transaction per finished run.

``runs.sqlite`` holds the campaign's definition (its fingerprint, columns and metadata) and
one typed row per finished run, keyed by ``run_id``. Each row is committed on its own
in a write-ahead log, so a campaign killed at any moment (SIGKILL included) keeps every
run it finished and nothing half-written; the next campaign on the folder skips them
with no repair step. A run recorded twice (a resumed run that had finished after all) is
one row. A file that is not this kind of database, fails SQLite's integrity check, or holds
another campaign is refused with its reason (:class:`~fjmanip.errors.RunStoreError`).

One campaign writes to a folder at a time: the runner holds the folder's lock
(:func:`~fjmanip.campaign.runner.folder_lock`) and a second is refused; readers
(``fjmanip campaign status``) may open the store at any time, the log letting them read
while a campaign writes.
"""

from __future__ import annotations

import csv
import json
import sqlite3
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from ..errors import OutputPathError, ParameterError, RunStoreError
from ..io import atomic_write_stream, to_jsonable

__all__ = ["STORE_FILE", "STORE_FORMAT", "RunStore", "column_type", "open_store"]

#: The store's file in a campaign folder.
STORE_FILE = "runs.sqlite"
#: The store's layout version (``PRAGMA user_version``).
STORE_FORMAT = 1

#: SQLite's ``synchronous`` level. In write-ahead-log mode NORMAL keeps every committed run
#: through the death of the process (SIGKILL included) and the file consistent through a
#: power cut, which may lose the last runs (they are run again); FULL would also sync the
#: log to the disk at each commit, a wait per run that a short run notices.
_SYNC = "NORMAL"

_TEXT = {"status", "diverged_quantity", "settled", "warning", "fjmanip_version",
         "pinocchio_version"}  # fmt: skip
_INTEGER = {"run_id", "seed"}


def column_type(name: str, parameters: Sequence[str] = ()) -> str:
    """The SQL type of a column: a parameter keeps the type it was given (numbers or names).

    Parameters
    ----------
    name : str
        The column.
    parameters : sequence of str, optional
        The space's parameter names.
    """
    if name in parameters:
        return ""  # no affinity: 500.0 stays a float, "dsac" a string
    if name in _INTEGER:
        return "INTEGER"
    return "TEXT" if name in _TEXT else "REAL"


def _value(v: Any) -> Any:
    """A value as SQLite stores it: NumPy scalars as Python ones, NaN and inf as NULL."""
    if isinstance(v, np.generic):
        v = v.item()
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return None
    if isinstance(v, (bool, int, float, str)):
        return v
    return str(v)


def _quote(name: str) -> str:
    return '"' + name.replace('"', '""') + '"'


class RunStore:
    """The finished runs of one campaign, in SQLite (a file, or memory for a folderless run).

    Parameters
    ----------
    path : pathlib.Path or None
        The database file (created if missing); ``None`` for a store in memory.
    meta : dict, optional
        The campaign's description, with its ``"fingerprint"``; a file holding another
        fingerprint is refused. ``None``: an existing store, read as it is (its columns
        too; :func:`open_store`).
    columns : sequence of str, optional
        The table's columns, ``run_id`` first (with ``meta``).
    parameters : sequence of str, optional
        The space's parameter names (stored untyped, see :func:`column_type`).

    Raises
    ------
    RunStoreError
        The file is not a run store, is corrupted, or is of a newer layout.
    ParameterError
        It holds another campaign (option ``--out``).
    OutputPathError
        It cannot be created or written.
    """

    def __init__(
        self,
        path: Path | None,
        meta: dict[str, Any] | None = None,
        columns: Sequence[str] = (),
        parameters: Sequence[str] = (),
    ) -> None:
        self.path = path
        self.columns = list(columns)
        where = ":memory:" if path is None else str(path)
        fresh = path is None or not path.exists() or path.stat().st_size == 0
        if fresh and meta is None:
            raise RunStoreError(where, "no run store: is this a campaign's folder (--out)?")
        try:
            self._db = sqlite3.connect(where, isolation_level=None, timeout=30.0)
        except sqlite3.Error as exc:
            raise OutputPathError(where, f"cannot open a run store there ({exc})") from None
        try:
            if fresh:
                assert meta is not None
                self._create(meta, parameters)
            else:
                self._check(meta)
        except BaseException:
            self._db.close()
            raise
        names = ", ".join(_quote(c) for c in self.columns)
        self._insert = (f"INSERT OR IGNORE INTO runs ({names}) "
                        f"VALUES ({', '.join('?' for _ in self.columns)})")  # fmt: skip
        self._select = f"SELECT {names} FROM runs"

    # -- opening --------------------------------------------------------------------------
    def _create(self, meta: dict[str, Any], parameters: Sequence[str]) -> None:
        db = self._db
        try:
            if self.path is not None:
                db.execute("PRAGMA journal_mode=WAL")
            db.execute(f"PRAGMA synchronous={_SYNC}")
            cols = ", ".join(
                f"{_quote(c)} {column_type(c, parameters)}".rstrip()
                + (" PRIMARY KEY" if c == "run_id" else "")
                for c in self.columns
            )
            with db:
                db.execute("BEGIN")
                db.execute("CREATE TABLE campaign (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
                db.execute(f"CREATE TABLE runs ({cols})")
                db.executemany(
                    "INSERT INTO campaign VALUES (?, ?)",
                    [("fingerprint", str(meta["fingerprint"])),
                     ("columns", json.dumps(self.columns)),
                     ("meta", json.dumps(to_jsonable(meta)))],
                )  # fmt: skip
                db.execute(f"PRAGMA user_version={STORE_FORMAT}")
        except sqlite3.Error as exc:
            raise OutputPathError(str(self.path), f"cannot write the run store ({exc})") from None

    def _check(self, meta: dict[str, Any] | None) -> None:
        path = str(self.path)
        try:
            with open(path, "rb") as fh:
                head = fh.read(16)
        except OSError as exc:
            raise OutputPathError(path, f"cannot read the run store ({exc.strerror})") from None
        if head != b"SQLite format 3\x00":
            raise RunStoreError(path, "not an SQLite database (another file in its place?)")
        try:
            ok = self._db.execute("PRAGMA quick_check").fetchone()[0]
            version = self._db.execute("PRAGMA user_version").fetchone()[0]
            stored = dict(self._db.execute("SELECT key, value FROM campaign").fetchall())
        except sqlite3.DatabaseError as exc:
            raise RunStoreError(path, f"not a readable run store ({exc})") from None
        if ok != "ok":
            raise RunStoreError(path, f"SQLite's integrity check failed: {ok}")
        if version > STORE_FORMAT:
            raise RunStoreError(
                path, f"layout {version}, newer than this fjmanip's {STORE_FORMAT}: upgrade"
            )
        if meta is None:  # read as it is
            self.columns = list(json.loads(stored.get("columns", "[]")))
        elif stored.get("fingerprint") != meta["fingerprint"]:
            raise ParameterError("out", path, "a new folder: it holds a different campaign")
        elif json.loads(stored.get("columns", "[]")) != self.columns:
            raise RunStoreError(path, "its columns are not this campaign's")
        self._db.execute(f"PRAGMA synchronous={_SYNC}")

    # -- writing --------------------------------------------------------------------------
    def add(self, row: dict[str, Any]) -> None:
        """Record one finished run in its own transaction (a run already there is kept).

        Raises
        ------
        OutputPathError
            The disk is full or the file cannot be written (the runs before are kept).
        """
        try:
            self._db.execute(self._insert, [_value(row.get(c)) for c in self.columns])
        except sqlite3.Error as exc:
            raise OutputPathError(str(self.path), f"{exc}") from None

    # -- reading --------------------------------------------------------------------------
    def __len__(self) -> int:
        return int(self._db.execute("SELECT COUNT(*) FROM runs").fetchone()[0])

    def done_ids(self) -> Iterator[int]:
        """The finished runs' ids, ascending (read as they are consumed)."""
        for (i,) in self._db.execute("SELECT run_id FROM runs ORDER BY run_id"):
            yield int(i)

    def rows(self, where: str = "", args: Sequence[Any] = ()) -> Iterator[dict[str, Any]]:
        """The finished rows by ``run_id``, as dicts of typed values (NULL as None).

        Parameters
        ----------
        where : str, optional
            An SQL condition (e.g. ``"status != 'ok'"``).
        args : sequence, optional
            Its parameters.
        """
        cond = f" WHERE {where}" if where else ""
        cur = self._db.execute(f"{self._select}{cond} ORDER BY run_id", tuple(args))
        for values in cur:
            yield dict(zip(self.columns, values, strict=True))

    def counts(self) -> dict[str, int]:
        """Finished runs by status."""
        cur = self._db.execute("SELECT status, COUNT(*) FROM runs GROUP BY status")
        return {str(s): int(n) for s, n in cur}

    def meta(self) -> dict[str, Any]:
        """The campaign's description as stored."""
        found = self._db.execute("SELECT value FROM campaign WHERE key = 'meta'").fetchone()
        if found is None:
            raise RunStoreError(str(self.path), "it holds no campaign description")
        return dict(json.loads(found[0]))

    def export_csv(self, path: Path) -> Path:
        """Write the finished rows to ``path`` as CSV, sorted by run, atomically.

        Rows are streamed from the store, so the table need not fit in memory.
        """

        def write(fh: IO[str]) -> None:
            writer = csv.writer(fh, lineterminator="\n")
            writer.writerow(self.columns)
            for row in self.rows():
                writer.writerow(["" if row[c] is None else row[c] for c in self.columns])

        atomic_write_stream(path, write)
        return path

    def close(self) -> None:
        """Close the database (the store stays readable on disk)."""
        self._db.close()

    def __enter__(self) -> RunStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_store(folder: Path) -> tuple[RunStore, dict[str, Any]]:
    """Open an existing campaign folder's store to read it, with the campaign's description.

    Parameters
    ----------
    folder : pathlib.Path
        A campaign folder (``fjmanip campaign status DIR``).

    Raises
    ------
    RunStoreError
        No store there, or one that cannot be read.
    """
    store = RunStore(Path(folder) / STORE_FILE)
    return store, store.meta()
