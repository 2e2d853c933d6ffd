import doctest
import importlib

import pytest

MODULES = [
    "executor.configuration",
    "executor.context",
    "executor.core.config",
    "executor.core.outcome",
    "executor.core.state",
    "executor.knowledge",
    "executor.percepts",
    "executor.resolution.priors",
    "executor.resolution.relative",
    "executor.scenario",
    "executor.scenarios",
    "executor.skills.binding",
    "executor.skills.contract",
    "executor.skills.defaults",
    "executor.verification.comparison",
    "executor.verification.readings",
    "executor.verification.subproblem",
]


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name) -> None:
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0
