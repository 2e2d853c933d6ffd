"""Where the shipped scenarios keep their PDDL (scenarios own their domains, in ``worlds/``)."""

from __future__ import annotations

from importlib.util import find_spec
from pathlib import Path

# Located without importing ``worlds`` (which loads pybullet and prints its banner).
_spec = find_spec("worlds")
assert _spec is not None and _spec.submodule_search_locations is not None
WORLDS_DIR = Path(next(iter(_spec.submodule_search_locations))).resolve()
#: Scenario name -> its directory holding ``domain.pddl`` and ``problem.pddl``.
PDDL_SCENARIOS: dict[str, Path] = {
    name: WORLDS_DIR / name for name in ("suitcase", "coffee", "library")
}
DEFAULT_SCENARIO = "suitcase"


def scenario_files(name: str) -> tuple[Path, Path]:
    """Return (domain, problem) of the shipped scenario ``name``."""
    folder = PDDL_SCENARIOS[name]
    return folder / "domain.pddl", folder / "problem.pddl"
