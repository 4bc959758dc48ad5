"""The docs' table of hostile inputs and faults names only tests that exist."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "robustness.md"


def _tests_in(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    return {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}


def test_every_test_the_robustness_page_names_exists():
    named = re.findall(r"`(tests/[\w/]+\.py)::(\w+)`", PAGE.read_text())
    assert len(named) >= 30
    missing = [f"{f}::{t}" for f, t in named if t not in _tests_in(ROOT / f)]
    assert missing == []


def test_every_row_names_a_test():
    rows = [r for r in PAGE.read_text().splitlines() if r.startswith("| ") and "---" not in r]
    cases = [r for r in rows if not r.startswith("| input or fault")]
    assert cases and all("::test_" in r.split("|")[-2] for r in cases)
