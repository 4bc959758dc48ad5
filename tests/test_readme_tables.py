"""The generated tables of the README and the docs are what the code prints (slow: all rerun).

Every column but the wall time is compared exactly. That holds on any processor and BLAS
kernel because no table prints a rounding-sensitive digit: a campaign run that oscillates
without settling is shown as such (``fjmanip.analysis.metrics.settled``), not by its error;
the docs say how this was checked under another instruction set and OpenBLAS kernel. The
generator is ``docs/tables.py`` (not part of the package).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]


def _generator():
    spec = importlib.util.spec_from_file_location("fjmanip_docs_tables", ROOT / "docs/tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


GEN = _generator()
BLOCKS = GEN.blocks()


def test_the_pages_carry_every_generated_table_and_no_unknown_one():
    names = {name for _, name, _ in BLOCKS}
    assert names == set(GEN.TABLES)
    readme = {name for page, name, _ in BLOCKS if page.name == "README.md"}
    assert "paper-comparison" in readme  # the headline table


def test_write_replaces_only_the_named_blocks(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("a\n<!-- table: x -->\nold\n<!-- /table -->\nb\n<!-- table: y -->\nkeep\n"
                    "<!-- /table -->\n")  # fmt: skip
    assert GEN.write({"x": "| new |"}, [page]) == [page]
    expected = "a\n<!-- table: x -->\n| new |\n<!-- /table -->\nb\n"
    assert page.read_text() == expected + "<!-- table: y -->\nkeep\n<!-- /table -->\n"
    assert GEN.write({"x": "| new |"}, [page]) == []  # nothing changed the second time


@pytest.mark.slow
@pytest.mark.parametrize("name", list(GEN.TABLES))
def test_generated_tables_are_regenerated_exactly(name):
    fresh = GEN.TABLES[name](None)  # one test a table, so that the workers share them out
    differ = sorted(
        str(page.relative_to(ROOT))
        for page, block, text in BLOCKS
        if block == name and _mask(name, fresh) != _mask(name, text)
    )
    assert not differ, f"{name} differs from the code's in {', '.join(differ)}:\n{fresh}"


def _mask(name: str, table: str) -> str:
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
