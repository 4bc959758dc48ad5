"""Reading a campaign folder's run store as another process would, while a campaign writes."""

from __future__ import annotations

import sqlite3
from pathlib import Path


def finished(folder: Path) -> tuple[int, int]:
    """(rows, distinct run ids) in ``folder``'s store; (0, 0) before it exists."""
    path = Path(folder) / "runs.sqlite"
    if not path.is_file():
        return 0, 0
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=30)
    try:
        return db.execute("SELECT COUNT(*), COUNT(DISTINCT run_id) FROM runs").fetchone()
    except sqlite3.OperationalError:  # the table is being made
        return 0, 0
    finally:
        db.close()
