"""A catalogue of named tiny planning cases with their expected outcome."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
WORLDS = ROOT / "worlds"
# The shared set sits beside the checkout (../shared), or beside the worktrees' folder.
BENCH = (
    next(
        (p / "shared" for p in ROOT.parents if (p / "shared" / "benchmarks").is_dir()),
        ROOT.parent / "shared",
    )
    / "benchmarks"
    / "contingent"
)


@dataclass(frozen=True)
class Case:
    name: str
    domain: Path
    problem: Path
    worlds: int
    branches: bool
    engine: str = "pyperplan"  # in-process and fast on tiny tasks


CASES = [
    Case(
        "suitcase",
        WORLDS / "suitcase/domain.pddl",
        WORLDS / "suitcase/problem.pddl",
        4,
        True,
    ),
    Case(
        "coffee", WORLDS / "coffee/domain.pddl", WORLDS / "coffee/problem.pddl", 2, True
    ),
    Case(
        "ebtcs-10",
        BENCH / "ebtcs/ebtcs-10/d.pddl",
        BENCH / "ebtcs/ebtcs-10/p.pddl",
        10,
        True,
    ),
    Case("ctp-p3", BENCH / "ctp/domain.pddl", BENCH / "ctp/chain/p3.pddl", 8, True),
    Case(
        "localize3",
        BENCH / "localize/localize3/d.pddl",
        BENCH / "localize/localize3/p.pddl",
        8,
        True,
        "fast-downward",
    ),  # pyperplan: no conditional effects
    Case(
        "blocks2",
        BENCH / "blocks/blocks2/d.pddl",
        BENCH / "blocks/blocks2/p.pddl",
        2,
        True,
    ),
]
