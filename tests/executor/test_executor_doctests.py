import doctest
import importlib

import pytest

MODULES = [
    "executor.configuration",
    "executor.core.outcome",
    "executor.context",
    "executor.verification.subproblem",
    "executor.knowledge",
    "executor.percepts",
    "executor.resolution.relative",
    "executor.resolution.priors",
    "executor.scenario",
    "executor.scenarios",
    "executor.skills.binding",
    "executor.skills.contract",
    "executor.skills.defaults",
]


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name) -> None:
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0
