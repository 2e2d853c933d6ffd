"""A bounded breadth-first search in this process, tried before the classical engine.

A classical query of the conditional search is one fully known state of the ground task and a
goal (:class:`planner.classical.engines.Query`). On most benchmark problems a world's own state
space is tiny (doors, localize, wumpus, ctp: the robot's position and little else), so a
breadth-first search over the ground task answers a query in milliseconds, where an engine call
costs a child process, unified-planning's compilation and fast-downward's translator (0.2 s at
the least, about 1 s for a product of five doors11 worlds). :class:`FirstSearch` wraps an engine:
each query is searched here first, within a budget counted in precondition tests (never in
seconds, so the plan is the same on every run), and only the queries the budget does not settle
are handed to the engine, in one batch (in its products and processes).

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
from planner.classical.greedy import MAX_EXPANSIONS, GreedySearch
from planner.classical.state_space import key_actions, keyed, plan_path, written_atoms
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
            one of its true atoms, see
            :func:`planner.classical.state_space.key_actions`).
        states: states stored.
        greedy: states the greedy search (:mod:`planner.classical.greedy`) may expand
            once the breadth-first search is over its budget (0: none).

    Raises:
        ValueError: for a breadth-first budget below 1 or a negative greedy one.
    """

    tests: int = MAX_TESTS
    states: int = MAX_STATES
    greedy: int = MAX_EXPANSIONS

    def __post_init__(self) -> None:
        if self.tests < 1 or self.states < 1 or self.greedy < 0:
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
        # Queries breadth-first search gave up on (then searched greedily), and those it
        # settled: past GIVE_UP_AFTER, once the former outnumber the latter, the greedy
        # search is tried at once.
        self._wide = 0
        self._narrow = 0
        ordinary = [a for a in task.actions if a.is_classical]
        self._always, self._by_atom = key_actions(ordinary, written_atoms(task.actions))
        self._greedy = GreedySearch(
            ordinary, len(task.atoms), self._candidates, max(self.budget.greedy, 1)
        )
        self._goals: dict[object, object] = {}
        self._reads = [_atoms_mask(a.pre) for a in task.actions]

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
        """Breadth-first, then greedy search from ``query.state``; GAVE_UP past both budgets."""
        atoms = _positive_atoms(self.task.goal if query.goal is None else query.goal)
        greedy = self._greedy.usable and atoms is not None and self.budget.greedy > 0
        if not greedy or not (
            self._wide >= GIVE_UP_AFTER and self._wide > self._narrow
        ):
            answer = self._breadth_first(query, deadline)
            if answer.status is not CallStatus.GAVE_UP or not greedy:
                self._narrow += answer.status is not CallStatus.GAVE_UP
                return answer
            self._wide += 1
        else:
            answer = CallResult(CallStatus.GAVE_UP)
        assert atoms is not None
        found = self._greedy.search(query.state, atoms, deadline)
        if found.status is CallStatus.GAVE_UP:
            return answer
        return found

    def _candidates(self, state: int) -> list[GroundAction]:
        """Return the actions keyed on an atom true in ``state`` and the unkeyed ones."""
        return keyed(state, self._always, self._by_atom)

    def _breadth_first(self, query: Query, deadline: float) -> CallResult:
        """Breadth-first search from ``query.state``; GAVE_UP past the budget.

        With ``query.avoid``, among the shortest plans, the one with the fewest steps whose
        precondition reads those atoms: each state keeps the parent with the fewest such
        steps (the first found on ties), and the layer where the goal is first reached is
        finished before its cheapest goal state is taken. Without, the first goal state
        found ends the search.
        """
        goal = self._goal(query)
        if goal(query.state):  # type: ignore[operator]
            return CallResult(CallStatus.SOLVED, ())
        always, by_atom = self._always, self._by_atom
        avoid, reads = query.avoid, self._reads
        parent: dict[int, tuple[int, int] | None] = {query.state: None}
        cost = {query.state: 0}
        layer = [query.state]
        tests = 0
        expanded = 0
        while layer:
            following: list[int] = []
            fresh: set[int] = set()  # reached from this layer (avoid only)
            goals: list[int] = []
            for state in layer:
                expanded += 1
                if expanded % CLOCK_EVERY == 0 and time.monotonic() > deadline:
                    return CallResult(CallStatus.TIMEOUT, message="time limit reached")
                candidates = keyed(state, always, by_atom)
                tests += len(candidates)
                candidates.sort(key=_index_of, reverse=self.later_first)
                here = cost[state]
                for action in candidates:
                    if not action.test(state):
                        continue
                    after = action.apply(state)
                    c = here + 1 if reads[action.index] & avoid else here
                    if after in parent:
                        if avoid and after in fresh and c < cost[after]:
                            parent[after] = (state, action.index)
                            cost[after] = c
                        continue
                    parent[after] = (state, action.index)
                    cost[after] = c
                    if avoid:
                        fresh.add(after)
                    if goal(after):  # type: ignore[operator]
                        if not avoid:
                            return CallResult(CallStatus.SOLVED, plan_path(parent, after))
                        goals.append(after)
                    following.append(after)
                if tests > self.budget.tests or len(parent) > self.budget.states:
                    return CallResult(
                        CallStatus.GAVE_UP, message="over the in-process budget"
                    )
            if goals:
                best = min(goals, key=lambda g: cost[g])
                return CallResult(CallStatus.SOLVED, plan_path(parent, best))
            layer = following
        return CallResult(
            CallStatus.UNSOLVABLE,
            message="breadth-first search in this process exhausted its "
            f"{len(parent)} reachable states",
        )


def _positive_atoms(goal: fm.Formula) -> tuple[int, ...] | None:
    """Return the atoms of a conjunction of positive atoms (or of one atom), else None.

    >>> _positive_atoms(("and", (("atom", 3), ("atom", 1))))
    (3, 1)
    >>> _positive_atoms(("or", (("atom", 3), ("atom", 1)))) is None
    True
    """
    parts = goal[1] if goal[0] == "and" else (goal,)
    if any(p[0] != "atom" for p in parts):
        return None
    return tuple(p[1] for p in parts)


def _atoms_mask(f: fm.Formula) -> int:
    m = 0
    for a in fm.atoms_of(f):
        m |= 1 << a
    return m


_index_of = operator.attrgetter("index")
