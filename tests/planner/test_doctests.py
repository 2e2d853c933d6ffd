import doctest
import importlib

import pytest

MODULES = [
    "planner.formula",
    "planner.sexpr",
    "planner.formats.lisp",
    "planner.formats.tree",
    "planner.formats.dot",
    "planner.formats.common",
    "planner.formats.json_deep",
    "planner.formats.json_plan",
    "planner.classical.effect_cases",
    "planner.classical.bounds",
    "worlds.library.problem_pddl",
]


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0
