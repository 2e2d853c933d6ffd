"""Where the shipped scenarios keep their PDDL (scenarios own their domains, in ``worlds/``)."""

from __future__ import annotations

from pathlib import Path

import worlds

WORLDS_DIR = Path(worlds.__file__).resolve().parent
#: Scenario name -> its directory holding ``domain.pddl`` and ``problem.pddl``.
PDDL_SCENARIOS: dict[str, Path] = {
    name: WORLDS_DIR / name for name in ("suitcase", "coffee", "library")
}
DEFAULT_SCENARIO = "suitcase"


def scenario_files(name: str) -> tuple[Path, Path]:
    """Return (domain, problem) of the shipped scenario ``name``."""
    folder = PDDL_SCENARIOS[name]
    return folder / "domain.pddl", folder / "problem.pddl"
