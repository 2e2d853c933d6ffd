"""Where the shipped scenarios keep their PDDL: a view of the scenario registry.

The PDDL of a scenario is its record's ``pddl`` folder (in ``worlds/``); this
module only selects the ones ``anchorplan plan`` and ``anchorplan bench planner``
use, without importing ``worlds`` (which loads pybullet and prints its banner).
"""

from __future__ import annotations

from pathlib import Path

from executor.scenarios import SCENARIOS

#: Scenario name -> its folder holding ``domain.pddl`` and ``problem.pddl``, for
#: the scenarios the planner benchmark plans.
PDDL_SCENARIOS: dict[str, Path] = {
    name: spec.pddl for name, spec in SCENARIOS.items() if spec.planner_benchmark
}
DEFAULT_SCENARIO = "suitcase"


def scenario_files(name: str) -> tuple[Path, Path]:
    """Return (domain, problem) of the shipped scenario ``name``."""
    return SCENARIOS[name].pddl_files()
