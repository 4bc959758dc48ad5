from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parent.parent))  # the benchmarks/ package

from closed_form import TwoLink

from fjmanip import load_robot, paper


@pytest.fixture(scope="session")
def paper_robot():
    return paper.paper_robot()


@pytest.fixture(scope="session")
def closed_form():
    p = paper.PAPER
    return TwoLink(p.link_length, p.link_length, p.link_mass, p.link_mass)


@pytest.fixture(scope="session")
def ur5():
    return load_robot("ur5")


@pytest.fixture(scope="session")
def panda():
    return load_robot("panda")


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)
