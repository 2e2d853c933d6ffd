from __future__ import annotations

from pathlib import Path

import pytest

from planner.reading.pddl import read_problem
from planner.solve import solve

_cache: dict = {}


def solved(domain: Path, problem: Path, engine: str = "pyperplan"):
    """Solve once per (files, engine) for the whole session: planning is the slow part."""
    key = (str(domain), str(problem), engine)
    if key not in _cache:
        up_problem = read_problem(domain, problem)
        _cache[key] = (up_problem, solve(up_problem, engine=engine, timeout=60))
    return _cache[key]


@pytest.fixture
def solve_cached():
    return solved
