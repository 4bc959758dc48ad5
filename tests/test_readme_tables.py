"""The README's tables of the paper's benchmark are what the code prints (slow: 12 runs)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from fjmanip.tables import TABLES, tables

README = (Path(__file__).parents[1] / "README.md").read_text()
BLOCKS = dict(re.findall(r"<!-- table: (\S+) -->\n(.*?)\n<!-- /table -->", README, re.S))


def test_the_readme_carries_every_generated_table():
    assert set(BLOCKS) >= set(TABLES)


@pytest.mark.slow
def test_readme_tables_are_regenerated_exactly():
    fresh = tables()
    for name in TABLES:
        assert fresh[name] == BLOCKS[name], (
            f"README table {name!r} differs from the code's:\n{fresh[name]}"
        )
