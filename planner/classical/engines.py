"""The classical engines: their one name table, availability, and what a call looks like.

A classical engine answers :class:`Query` values (a fully known state of a ground task and a
goal) with :class:`CallResult` values. :class:`planner.classical.calls.ClassicalPlanner` does it
through unified-planning in supervised child processes; :class:`planner.classical.script.
ScriptedEngine` does it in-process from a script, for tests. The search talks to either
through :class:`ClassicalEngine`.

This module imports nothing of unified-planning until the available engines are listed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from importlib.util import find_spec
from typing import Protocol

from planner.formula import Formula

#: CLI engine name -> unified-planning engine name (the one table of engine names).
ENGINES: dict[str, str] = {
    "fast-downward": "fast-downward",
    "pyperplan": "pyperplan",
    "tamer": "tamer",
}
#: Engines whose "unsolvable, incompletely" answer is still a proof: pyperplan's greedy search
#: runs in-process and exhausts the finite state space (it prunes only states whose relaxed goal
#: distance is infinite). fast-downward's own proofs come as "unsolvable, proven"; its
#: "incompletely" also covers a crashed driver, so it proves nothing.
COMPLETE_ENGINES = frozenset({"pyperplan"})
DEFAULT_ENGINE = "fast-downward"
#: CLI engine name -> the Python package that provides it (as unified-planning's factory
#: table says): :func:`check_engine` looks for it without loading the factory.
PACKAGES: dict[str, str] = {
    "fast-downward": "up_fast_downward",
    "pyperplan": "up_pyperplan",
    "tamer": "up_tamer",
}


class CallStatus(Enum):
    """How a classical call ended."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"  # proven: the engine exhausted the search space
    GAVE_UP = "gave-up"  # unsolvable as far as the (incomplete) engine could tell
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass(frozen=True, slots=True)
class Query:
    """One classical problem: a fully known state and a goal (``None``: the task's).

    ``avoid``: atoms whose value the asker does not know; among shortest plans, one with
    the fewest actions whose precondition reads them is preferred (a hint: engines that
    cannot weigh it ignore it).
    """

    state: int
    goal: Formula | None = None
    avoid: int = 0


@dataclass(frozen=True, slots=True)
class CallResult:
    """A classical call's outcome: the plan as ground action indices, or why there is none."""

    status: CallStatus
    plan: tuple[int, ...] = ()
    message: str = ""
    time_s: float = 0.0


class ClassicalEngine(Protocol):
    """What the conditional search needs of a classical engine.

    Attributes:
        calls: engine calls made so far.
        product: at most this many queries are planned in one call.
    """

    @property
    def calls(self) -> int:
        """Return the engine calls made so far."""
        ...

    @property
    def product(self) -> int:
        """Return how many queries are planned in one call, at most."""
        ...

    def solve(self, queries: Sequence[Query], timeout: float) -> list[CallResult]:
        """Return one result per query, in order; ``timeout`` bounds each call (seconds)."""
        ...


class EngineUnavailable(ValueError):
    """The named engine is unknown or not installed."""


class EngineLimitation(EngineUnavailable):
    """The engine cannot handle a feature of the problem (another engine may)."""


def available_engines() -> list[str]:
    """Return the engine names of :data:`ENGINES` that are installed."""
    from planner.lazy import configspace

    configspace.defer()  # before the engine layer imports it
    from unified_planning.environment import get_environment

    installed = set(get_environment().factory.engines)
    return [name for name, up_name in ENGINES.items() if up_name in installed]


def check_engine(name: str) -> str:
    """Return the unified-planning name of engine ``name``.

    The engine's package is looked for (:data:`PACKAGES`), not imported: unified-planning's
    factory, which imports every installed engine, is loaded only to name the available ones
    when ``name`` is not one of them.

    Raises:
        EngineUnavailable: naming the available engines.
    """
    package = PACKAGES.get(name)
    if name in ENGINES and package is not None and find_spec(package) is not None:
        return ENGINES[name]
    available = available_engines()
    if name not in ENGINES or name not in available:
        raise EngineUnavailable(
            f"unknown or unavailable engine {name!r}; available: {', '.join(available)}"
        )
    return ENGINES[name]
