"""The generated tables of the README and the docs are what the code prints (slow: all rerun).

Every column but the wall time is compared exactly. That holds on any processor and BLAS
kernel because no table prints a rounding-sensitive digit: a campaign run that oscillates
without settling is shown as such (``fjmanip.analysis.metrics.settled``), not by its error;
the docs say how this was checked under another instruction set and OpenBLAS kernel. The
generator is ``docs/tables.py`` (not part of the package).
"""

from __future__ import annotations

import pytest
from generated_tables import BATTERY_TABLES, BLOCKS, GEN, differing_pages


def test_the_pages_carry_every_generated_table_and_no_unknown_one():
    names = {name for _, name, _ in BLOCKS}
    assert names == set(GEN.TABLES)
    readme = {name for page, name, _ in BLOCKS if page.name == "README.md"}
    assert "paper-comparison" in readme  # the headline table
    assert set(BATTERY_TABLES) <= names


def test_write_replaces_only_the_named_blocks(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("a\n<!-- table: x -->\nold\n<!-- /table -->\nb\n<!-- table: y -->\nkeep\n"
                    "<!-- /table -->\n")  # fmt: skip
    assert GEN.write({"x": "| new |"}, [page]) == [page]
    expected = "a\n<!-- table: x -->\n| new |\n<!-- /table -->\nb\n"
    assert page.read_text() == expected + "<!-- table: y -->\nkeep\n<!-- /table -->\n"
    assert GEN.write({"x": "| new |"}, [page]) == []  # nothing changed the second time


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in GEN.TABLES if n not in BATTERY_TABLES])
def test_generated_tables_are_regenerated_exactly(name):
    """One test a table, so that the workers share them out (batteries: test_arm_run.py)."""
    fresh = GEN.TABLES[name](None)
    differ = differing_pages(name, fresh)
    assert not differ, f"{name} differs from the code's in {', '.join(differ)}:\n{fresh}"
