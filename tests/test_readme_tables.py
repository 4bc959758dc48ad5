"""The generated tables of the README and the docs are what the code prints (slow: all rerun).

Every column but the wall time is compared exactly. That holds on any processor and BLAS
kernel because no table prints a rounding-sensitive digit: a campaign run that oscillates
without settling is shown as such (``fjmanip.analysis.metrics.settled``), not by its error;
the docs say how this was checked under another instruction set and OpenBLAS kernel. The
generator is ``docs/tables.py`` (not part of the package).
"""

from __future__ import annotations

import pytest
from generated_tables import BATTERY_TABLES, BLOCKS, DATA_TABLES, GEN, differing_pages

from fjmanip.paper.compare import CONTROLLERS, SCENARIOS, compare_table, run_compare

#: Tables checked in parts, one test a part, so that the workers share them out: the
#: robustness comparison, one row (a scenario and a controller, each case run twice) a part
#: (the whole takes longer than the rest; by scenario, one worker was left with the last).
SPLIT_TABLES = ("compare",)


def _rows(text: str) -> list[list[str]]:
    """A Markdown table's body rows (header and rule dropped), as lists of stripped cells."""
    return [[c.strip() for c in line.strip().strip("|").split("|")] for line in
            text.strip().splitlines()[2:]]  # fmt: skip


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
    fresh = tmp_path / "new.md"  # a new page's empty blocks: each filled, none swallowed
    fresh.write_text(
        "<!-- table: x -->\n<!-- /table -->\ntext\n<!-- table: y -->\n<!-- /table -->\n"
    )
    GEN.write({"x": "| x |", "y": "| y |"}, [fresh])
    assert fresh.read_text() == ("<!-- table: x -->\n| x |\n<!-- /table -->\ntext\n"
                                 "<!-- table: y -->\n| y |\n<!-- /table -->\n")  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize(
    "name", [n for n in GEN.TABLES if n not in BATTERY_TABLES + SPLIT_TABLES + DATA_TABLES]
)
def test_generated_tables_are_regenerated_exactly(name):
    """One test a table, so that the workers share them out (batteries: test_arm_run.py)."""
    fresh = GEN.TABLES[name](None)
    differ = differing_pages(name, fresh)
    assert not differ, f"{name} differs from the code's in {', '.join(differ)}:\n{fresh}"


def test_the_comparison_blocks_have_one_row_per_scenario_and_controller_in_table_order():
    """So that the per-scenario checks below, together, cover every row of the table."""
    blocks = [text for _, name, text in BLOCKS if name == "compare"]
    assert blocks
    expected = [[s, c] for s in SCENARIOS for c in CONTROLLERS]
    for text in blocks:
        assert [row[:2] for row in _rows(text)] == expected
        assert text.strip().splitlines()[0] == compare_table({"rows": []}).splitlines()[0]


@pytest.mark.slow
@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_the_comparison_is_regenerated_exactly_one_row_at_a_time(scenario, controller):
    """``docs/tables.py``'s ``compare`` table, one row (the same runs: a row's runs do not
    depend on the others')."""
    summary = run_compare(None, scenarios=[scenario], controllers=[controller], log=lambda _: None)
    fresh = _rows(compare_table(summary))
    for page, name, text in BLOCKS:
        if name == "compare":
            mine = [row for row in _rows(text) if row[:2] == [scenario, controller]]
            assert mine == fresh, f"{page.name}: the ({scenario}, {controller}) row differs"
