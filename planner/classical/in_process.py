"""A bounded breadth-first search in this process, tried before the classical engine.

A classical query of the conditional search is one fully known state of the ground task and a
goal (:class:`planner.classical.engines.Query`). On most benchmark problems a world's own state
space is tiny (doors, localize, wumpus, ctp: the robot's position and little else), so a
breadth-first search over the ground task answers a query in milliseconds, where an engine call
costs a child process, unified-planning's compilation and fast-downward's translator (0.2 s at
the least, about 1 s for a product of five doors11 worlds). :class:`FirstSearch` wraps an engine:
each query is searched here first, within a budget counted in precondition tests (never in
seconds, so the plan is the same on every run), and only the queries the budget does not settle
are handed to the engine, in one batch (its products and processes as before).

The search is exact for the ground task the belief uses (our grounder's actions, conditional
effects included), finds a shortest plan, and proves unsolvability when it exhausts the
reachable states. Among shortest plans it takes the first found with the later actions tried
first (highest index): a fixed tie-break, under which the shipped scenarios keep the plans
fast-downward gives them (a test checks it). When the budget gives up on more queries
than it settles (at least :data:`GIVE_UP_AFTER`), the problem's worlds are too large for it and
every later query goes straight to the engine.

>>> from planner.classical.script import ScriptedEngine, from_table
>>> from planner.grounding.ground import ground
>>> from planner.reading.pddl import read_problem_text
>>> domain = '''(define (domain d) (:requirements :strips) (:predicates (p) (q))
...   (:action a :parameters () :precondition (p) :effect (q)))'''
>>> problem = '''(define (problem x) (:domain d) (:init (p)) (:goal (q)))'''
>>> task = ground(read_problem_text(domain, problem))
>>> engine = FirstSearch(task, ScriptedEngine(from_table({})))
>>> [r.plan for r in engine.solve([Query(task.init)], timeout=1.0)]
[(0,)]
>>> engine.searched, engine.calls
(1, 0)
"""

from __future__ import annotations

import operator
import time
from collections.abc import Sequence
from dataclasses import dataclass

from planner import formula as fm
from planner.classical.engines import CallResult, CallStatus, ClassicalEngine, Query
from planner.grounding.ground import GroundAction, GroundTask

#: Precondition tests one query may spend here (a few tenths of a second in this process).
MAX_TESTS = 400_000
#: States one query may store here.
MAX_STATES = 50_000
#: Give the in-process search up for the task after this many queries it could not settle,
#: once they outnumber those it settled.
GIVE_UP_AFTER = 3
#: The deadline is read every this many expanded states.
CLOCK_EVERY = 256


@dataclass(frozen=True, slots=True)
class Budget:
    """What one query may spend in the in-process search (counts, never the clock).

    Attributes:
        tests: precondition tests (an expanded state costs one per action keyed on
            one of its true atoms, see :func:`key_actions`).
        states: states stored.

    Raises:
        ValueError: for a budget below 1.
    """

    tests: int = MAX_TESTS
    states: int = MAX_STATES

    def __post_init__(self) -> None:
        if self.tests < 1 or self.states < 1:
            raise ValueError(f"a search budget is at least 1, got {self}")


class FirstSearch:
    """A classical engine that searches each query here before asking ``engine``.

    Args:
        task: the ground task whose states the queries name.
        engine: the engine for the queries the budget does not settle.
        budget: what one query may spend here.
        later_first: among shortest plans, take the first found with the later actions
            (higher index) tried first; False: the earlier ones.

    Attributes:
        searched: queries answered here (solved, or proven unsolvable).
        handed_on: queries handed to ``engine``.
    """

    def __init__(
        self,
        task: GroundTask,
        engine: ClassicalEngine,
        budget: Budget | None = None,
        later_first: bool = True,
    ) -> None:
        self.task = task
        self.engine = engine
        self.budget = budget or Budget()
        self.later_first = later_first
        self.searched = 0
        self.handed_on = 0
        self._gave_up = 0
        self._always, self._by_atom = key_actions([a for a in task.actions if a.is_classical])
        self._goals: dict[object, object] = {}

    @property
    def calls(self) -> int:
        """Return the engine's calls (child processes); searches here are not calls."""
        return self.engine.calls

    @property
    def product(self) -> int:
        """Return the engine's product size (the search batches by it)."""
        return self.engine.product

    @property
    def active(self) -> bool:
        """Return whether queries are still searched here first."""
        return not (
            self._gave_up >= GIVE_UP_AFTER and self._gave_up > self.searched
        )

    def solve(self, queries: Sequence[Query], timeout: float) -> list[CallResult]:
        """Return one result per query, in order: searched here, the rest by the engine."""
        deadline = time.monotonic() + timeout
        results: list[CallResult | None] = []
        rest: list[int] = []
        for i, query in enumerate(queries):
            answer = self._search(query, deadline) if self.active else None
            if answer is not None and answer.status is CallStatus.TIMEOUT:
                return [answer] * len(queries)
            if answer is None or answer.status is CallStatus.GAVE_UP:
                self._gave_up += answer is not None
                rest.append(i)
                results.append(None)
            else:
                self.searched += 1
                results.append(answer)
        if rest:
            self.handed_on += len(rest)
            remaining = max(deadline - time.monotonic(), 1e-3)
            answers = self.engine.solve([queries[i] for i in rest], remaining)
            for i, answer in zip(rest, answers, strict=True):
                results[i] = answer
        return [r for r in results if r is not None]

    def _goal(self, query: Query):  # type: ignore[no-untyped-def]
        if query.goal is None:
            return self.task.goal_test
        test = self._goals.get(query.goal)
        if test is None:
            test = self._goals[query.goal] = fm.compile_test(query.goal)
        return test

    def _search(self, query: Query, deadline: float) -> CallResult:
        """Breadth-first search from ``query.state``; GAVE_UP past the budget."""
        goal = self._goal(query)
        if goal(query.state):  # type: ignore[operator]
            return CallResult(CallStatus.SOLVED, ())
        always, by_atom = self._always, self._by_atom
        parent: dict[int, tuple[int, int] | None] = {query.state: None}
        layer = [query.state]
        tests = 0
        expanded = 0
        while layer:
            following: list[int] = []
            for state in layer:
                expanded += 1
                if expanded % CLOCK_EVERY == 0 and time.monotonic() > deadline:
                    return CallResult(CallStatus.TIMEOUT, message="time limit reached")
                candidates = list(always)
                rest = state
                while rest:  # the actions keyed on an atom true in ``state``
                    low = rest & -rest
                    rest ^= low
                    keyed = by_atom.get(low.bit_length() - 1)
                    if keyed is not None:
                        candidates.extend(keyed)
                tests += len(candidates)
                candidates.sort(key=_index_of, reverse=self.later_first)
                for action in candidates:
                    if not action.test(state):
                        continue
                    after = action.apply(state)
                    if after in parent:
                        continue
                    parent[after] = (state, action.index)
                    if goal(after):  # type: ignore[operator]
                        return CallResult(CallStatus.SOLVED, _path(parent, after))
                    following.append(after)
                if tests > self.budget.tests or len(parent) > self.budget.states:
                    return CallResult(
                        CallStatus.GAVE_UP, message="over the in-process budget"
                    )
            layer = following
        return CallResult(
            CallStatus.UNSOLVABLE,
            message="breadth-first search in this process exhausted its "
            f"{len(parent)} reachable states",
        )


_index_of = operator.attrgetter("index")


def key_actions(
    actions: list[GroundAction],
) -> tuple[list[GroundAction], dict[int, list[GroundAction]]]:
    """Key each action on one atom its precondition needs true, the rarest one.

    An expanded state then tests only the actions keyed on its true atoms (a doors move
    is keyed on the robot's cell), plus those whose precondition needs no atom true.

    Returns:
        The actions tested in every state, and atom -> the actions keyed on it (both
        in index order).

    >>> from planner.grounding.ground import GroundAction
    >>> a = GroundAction("a", (), ("atom", 0), 0, 0, (), (), 0)
    >>> b = GroundAction("b", (), ("and", (("atom", 0), ("atom", 1))), 0, 0, (), (), 1)
    >>> always, by_atom = key_actions([a, b])
    >>> always, sorted((k, [x.name for x in v]) for k, v in by_atom.items())
    ([], [(0, ['a']), (1, ['b'])])
    """
    needs: list[list[int]] = []
    uses: dict[int, int] = {}
    for action in actions:
        masks = fm.literal_masks(action.pre)
        atoms = [] if masks is None else _bits(masks[0])
        needs.append(atoms)
        for atom in atoms:
            uses[atom] = uses.get(atom, 0) + 1
    always: list[GroundAction] = []
    by_atom: dict[int, list[GroundAction]] = {}
    for action, atoms in zip(actions, needs, strict=True):
        if not atoms:
            always.append(action)
            continue
        key = min(atoms, key=lambda a: (uses[a], a))
        by_atom.setdefault(key, []).append(action)
    return always, by_atom


def _bits(mask: int) -> list[int]:
    """Return the indices of the set bits of ``mask``, lowest first.

    >>> _bits(0b10110)
    [1, 2, 4]
    """
    return [i for i in range(mask.bit_length()) if mask >> i & 1]


def _path(parent: dict[int, tuple[int, int] | None], state: int) -> tuple[int, ...]:
    steps: list[int] = []
    link = parent[state]
    while link is not None:
        state, index = link
        steps.append(index)
        link = parent[state]
    return tuple(reversed(steps))
