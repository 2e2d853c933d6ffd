"""Shared pytest configuration: the opt-in ``--slow`` flag, the tests' own scenario.

Property tests run without Hypothesis's per-example deadline: speed is measured
in the benchmarks, and a loaded machine must not fail a correct property.

The crates scenario (``tests/executor/scenarios/crates/``) is registered for the
whole session, with the line a shipped scenario has in ``REGISTERED``: the tests
that go over the registry run it as they run the shipped ones.
"""

import pytest
from hypothesis import settings

from executor.scenarios import SCENARIOS, register

settings.register_profile("anchorplan", deadline=None)
settings.load_profile("anchorplan")

#: The tests' scenario, by the entry point of its record (not shipped).
TEST_SCENARIO = "tests.executor.scenarios.crates:SCENARIO"

if "crates" not in SCENARIOS:
    register(TEST_SCENARIO)


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--slow", action="store_true", help="run slow tests too")


def pytest_collection_modifyitems(config: pytest.Config, items: list) -> None:
    if config.getoption("--slow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
