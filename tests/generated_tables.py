"""The docs' table generator (``docs/tables.py``, outside the package) and its check.

:func:`differing_pages` compares a freshly generated table with its blocks in the pages,
every column but the machine-dependent one (wall time). ``tests/test_readme_tables.py``
checks every table this way; the arm batteries' tables are checked by
``tests/test_arm_run.py`` from the same rows its physical checks use, so that each
battery runs once.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).parents[1]


def _generator():
    spec = importlib.util.spec_from_file_location("fjmanip_docs_tables", ROOT / "docs/tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


GEN = _generator()
BLOCKS = GEN.blocks()

#: The tables made from :func:`fjmanip.arm_run.run_battery` rows: checked with the battery.
BATTERY_TABLES = ("any-arm", "other-arms", "larger-robots", "any-arm-laws")
#: The tables of measured data that is not part of the project (``shared/data``): checked
#: by ``tests/identify/friction/test_real_logs.py`` against the claims, where the data are.
DATA_TABLES = ("real-friction", "real-friction-claims", "real-friction-speeds")


def mask(name: str, table: str) -> str:
    """The table without its machine-dependent column (wall time), if it has one."""
    col = GEN.VOLATILE_COLUMN.get(name)
    if col is None:
        return table
    rows = []
    for line in table.splitlines():
        cells = line.strip("|").split("|")
        cells[col] = " * "
        rows.append("|".join(cells))
    return "\n".join(rows)


def differing_pages(name: str, fresh: str) -> list[str]:
    """The pages whose block ``name`` differs from ``fresh`` (wall time aside)."""
    return sorted(
        str(page.relative_to(ROOT))
        for page, block, text in BLOCKS
        if block == name and mask(name, fresh) != mask(name, text)
    )
