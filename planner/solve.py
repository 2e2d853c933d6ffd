"""The planner facade: ``planner.solve(...)`` returns a :class:`PlanResult` with a status."""

from __future__ import annotations

import sys
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any

from planner.belief.factored import Belief, TooManyWorlds, initial_belief
from planner.classical.bounds import DEFAULT_MEMORY_LIMIT
from planner.classical.deferred import DeferredPlanner
from planner.classical.engines import DEFAULT_ENGINE, ClassicalEngine, check_engine
from planner.classical.in_process import FirstSearch
from planner.deadline import DeadlineReached, check_timeout, time_limit
from planner.grounding.ground import GroundTask, ground_lifted
from planner.grounding.lifted import LiftedProblem
from planner.plan import FailNode, Node, Plan, plan_stats
from planner.reading.pddl import read_pair
from planner.search.conditional import (
    ConditionalSearch,
    SearchFailed,
    SearchLimits,
    SearchTimeout,
    Unsolvable,
)
from planner.search.fatal import without_fatal_effects
from planner.search.limits import UnsolvableProof

if TYPE_CHECKING:
    from unified_planning.model import Problem


class Status(Enum):
    """How a planning call ended (the JSON ``status`` field)."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass(frozen=True, slots=True)
class PlanResult:
    """The outcome of :func:`solve`.

    Attributes:
        status: solved, unsolvable, timeout or error.
        engine: the classical engine used.
        time_s: wall-clock seconds of the whole call.
        plan: the conditional plan (``None`` if not solved, or if the goal holds initially).
        nodes, sensing, depth: size of the plan (distinct nodes, sensing nodes, longest path).
        classical_calls: classical engine calls made (child processes).
        searched: classical queries answered by the in-process search instead
            (:mod:`planner.classical.in_process`).
        worlds: initial worlds in the belief.
        failed_worlds: initial worlds whose path ends in a fail leaf (``allow_fail``);
            each was shown to admit no plan (counted on every world; on the validator's
            sample beyond its limit, and then ``message`` says so).
        message: why the plan is missing, when it is.
        proof: for a proven ``unsolvable``: the initial world that admits no plan, the
            relaxation shown to have none and the search that showed it; ``None`` when the
            incomplete search only gave up.

    Raises:
        ValueError: for a proof on a status other than ``unsolvable``.
    """

    status: Status
    engine: str
    time_s: float
    plan: Node | None = None
    nodes: int = 0
    sensing: int = 0
    depth: int = 0
    classical_calls: int = 0
    searched: int = 0
    worlds: int = 0
    failed_worlds: int = 0
    message: str = ""
    proof: UnsolvableProof | None = None
    task: GroundTask | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.proof is not None and self.status is not Status.UNSOLVABLE:
            raise ValueError(f"a proof of unsolvability on a {self.status.value} result")

    @property
    def proven(self) -> bool:
        """Return whether ``unsolvable`` is proven (see :attr:`proof`), not a give-up."""
        return self.proof is not None


def solve(
    problem: Problem,
    engine: str = DEFAULT_ENGINE,
    timeout: float = 60.0,
    memory_limit: int = DEFAULT_MEMORY_LIMIT,
    allow_fail: bool = False,
    adaptive_by_time: bool = False,
    started: float | None = None,
    in_process: bool = True,
) -> PlanResult:
    """Find a conditional plan that reaches the goal in every initial world of ``problem``.

    A classical ``Problem`` gives a plan without branches. With ``allow_fail``, a belief
    whose worlds admit no plan gets a fail leaf (``(:fail)``) instead, the plan still reaches
    the goal in every other world, and ``failed_worlds`` counts the worlds that fail.

    Args:
        problem: a unified-planning ``Problem`` or ``ContingentProblem``.
        engine: classical engine (a key of ``planner.classical.engines.ENGINES``).
        timeout: wall-clock limit in seconds for the whole call: grounding and the
            engine's compilations too, not only the search (a positive, finite number).
        memory_limit: address-space limit of each classical call (bytes, children included).
        allow_fail: end in a fail leaf where no plan exists instead of giving up.
        adaptive_by_time: let measured call times shrink products (the plan then depends on
            the machine's load); by default every choice follows counts, so the same
            problem gives the same plan, byte for byte.
        started: the ``time.monotonic()`` instant ``timeout`` counts from (default: now),
            e.g. when the command started, so that reading the files counts too.
        in_process: search each classical query in this process first, within a budget
            of counts (:mod:`planner.classical.in_process`); False hands every query to
            ``engine``.

    Returns:
        The result; never raises for unsolvable problems or timeouts.

    Raises:
        ValueError: for a timeout that is not a positive, finite number.
        planner.classical.engines.EngineUnavailable: for an unknown or missing engine.
        planner.grounding.ground.GroundingError: for unsupported problem features.
    """
    check_timeout(timeout)
    start = time.monotonic() if started is None else started
    try:
        with time_limit(start + timeout):
            from planner.grounding.from_up import boolean_problem, lifted_of

            boolean = boolean_problem(problem)
            return _solve(
                lambda: lifted_of(boolean),
                lambda: boolean,
                engine,
                start,
                timeout,
                memory_limit,
                adaptive_by_time,
                allow_fail=allow_fail,
                in_process=in_process,
            )
    except DeadlineReached:
        return _timed_out(engine, start, timeout)


def _timed_out(engine: str, start: float, timeout: float) -> PlanResult:
    return PlanResult(
        Status.TIMEOUT,
        engine,
        time.monotonic() - start,
        message=f"time limit reached ({timeout:g} s)",
    )


def _solve(
    lifted: Callable[[], LiftedProblem],
    problem: Callable[[], Problem],
    engine: str,
    start: float,
    timeout: float,
    memory_limit: int,
    adaptive_by_time: bool,
    allow_fail: bool = False,
    in_process: bool = True,
) -> PlanResult:
    """Do the work of :func:`solve` (the alarm of its time limit armed).

    ``lifted`` gives the problem as the grounder reads it; ``problem`` the problem in
    Boolean fluents as a unified-planning ``Problem``, for engine calls (called at the first
    of them only); ``start`` is the ``time.monotonic()`` instant ``timeout`` counts from; the
    other arguments are :func:`solve`'s.
    """
    check_engine(engine)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        task = ground_lifted(lifted())

    def result(status: Status, **kw) -> PlanResult:  # type: ignore[no-untyped-def]
        return PlanResult(status, engine, time.monotonic() - start, task=task, **kw)

    try:
        worlds = initial_belief(task)
    except TooManyWorlds as error:
        return result(
            Status.ERROR,
            message=f"one group of linked hidden atoms has {error}: a factor lists "
            "its values",
        )
    except ValueError as error:  # no initial world: the problem states nothing to plan for
        return result(Status.ERROR, message=f"{error}: the problem has no initial world")
    # Built on the first engine call: the in-process search often answers every query.
    planner_: ClassicalEngine = DeferredPlanner(
        _engine_calls(
            problem,
            task,
            engine,
            memory_limit=memory_limit,
            adaptive_by_time=adaptive_by_time,
        ),
        task,
    )
    # The search plans for the task with goal-destroying effects made preconditions (an
    # exact rewrite for plans that reach the goal, `fatal.py`); the plan is validated on
    # the task as given.
    searched = task if allow_fail else without_fatal_effects(task)
    first = FirstSearch(searched, planner_) if in_process else None
    limits = SearchLimits(deadline=start + timeout, allow_fail=allow_fail)

    def counts() -> dict[str, int]:
        return {
            "worlds": worlds.count,
            "classical_calls": planner_.calls,
            "searched": 0 if first is None else first.searched,
        }

    try:
        plan = _search(searched, worlds, first, planner_, limits)
    except Unsolvable as error:
        return result(
            Status.UNSOLVABLE,
            message=f"no conditional plan exists: {error}",
            proof=error.proof,
            **counts(),
        )
    except SearchFailed as error:
        return result(
            Status.UNSOLVABLE,
            message=f"no conditional plan found (the search is incomplete): {error}",
            **counts(),
        )
    except SearchTimeout as error:
        return result(
            Status.TIMEOUT,
            message=str(error),
            **counts(),
        )
    failed, note = 0, ""
    if allow_fail:
        failed, problem_text, note = _check_fail_leaves(task, plan)
        if problem_text:
            return result(Status.UNSOLVABLE, message=problem_text, **counts())
    assert not isinstance(plan, FailNode)  # a fail leaf at the root is unsolvable
    stats = plan_stats(plan)
    return result(
        Status.SOLVED,
        plan=plan,
        nodes=stats.nodes,
        sensing=stats.sensing,
        depth=stats.depth,
        failed_worlds=failed,
        message=note,
        **counts(),
    )


def _engine_calls(
    problem: Callable[[], Problem], task: GroundTask, engine: str, **kw: Any
) -> Callable[[], ClassicalEngine]:
    """Return what builds the engine-calling ``ClassicalPlanner`` when it is first needed.

    The import is inside, and so is the unified-planning problem: they load
    unified-planning and its engine layer, which a problem that the in-process search
    answers never needs.
    """

    def build() -> ClassicalEngine:
        from planner.classical.calls import ClassicalPlanner

        return ClassicalPlanner(problem(), task, engine, **kw)

    return build


def _search(
    task: GroundTask,
    worlds: Belief,
    first: FirstSearch | None,
    engine: ClassicalEngine,
    limits: SearchLimits,
) -> Plan:
    """Run the conditional search: with ``first`` (the in-process search), then without.

    The search is incomplete and follows the sample worlds' plans, so which of several
    shortest plans the in-process search returns can decide whether it finds a conditional
    plan (wumpus05). When it gives up with ties broken toward the later actions, it runs
    again with ties broken toward the earlier ones, then on the engine's plans alone, in
    the time left: the in-process search never loses a problem the engine solves.

    Raises:
        Unsolvable: some initial world has no plan (a proof: by either engine).
        SearchFailed: neither run found a plan.
        SearchTimeout: the deadline passed.
    """
    with _recursion_room(FRAMES_PER_LEVEL * limits.max_depth):
        if first is not None:
            for later_first in (True, False):
                first.later_first = later_first
                try:
                    return ConditionalSearch(task, first, limits).run(worlds)
                except SearchFailed:
                    pass
        return ConditionalSearch(task, engine, limits).run(worlds)


#: Python frames the conditional search takes per level of nested sub-plans, at most
#: (a belief's search, its walk, the nodes built after it, the stuck walk's way).
FRAMES_PER_LEVEL = 6


@contextmanager
def _recursion_room(frames: int) -> Iterator[None]:
    """Let the recursion go ``frames`` deeper than it may now, for the ``with`` block.

    The search recurses once per level of sub-plans that the sample worlds' plans do not
    walk (a sensing outcome planned anew); ``SearchLimits.max_depth`` bounds those levels,
    not Python's default limit of a thousand frames. From CPython 3.11 on, Python-to-Python
    calls take no C stack, so the deeper limit costs memory only where it is used; before,
    they do, and the limit stays as it is (a deeper search ends in ``RecursionError``).
    """
    before = sys.getrecursionlimit()
    if sys.version_info >= (3, 11):
        sys.setrecursionlimit(before + frames)
    try:
        yield
    finally:
        sys.setrecursionlimit(before)


def _check_fail_leaves(task: GroundTask, plan: Plan) -> tuple[int, str, str]:
    """Count the worlds that end in a fail leaf; say why the plan cannot stand, if so.

    The search marks a state dead when the engine proves it has no plan, but a state
    reached on the way might be dead although its initial world was not: the validator
    accepts a fail leaf only where the initial world has no plan.

    Returns:
        The worlds that fail, why the plan cannot stand (empty if it can), and a note
        when the count is of a sample of the worlds only.
    """
    assert not isinstance(plan, FailNode)  # every world dead: the search's Unsolvable
    from planner.validation.validate import (  # allow_fail only
        DEFAULT_MAX_WORLDS,
        validate,
    )

    report = validate(task, plan, max_worlds=DEFAULT_MAX_WORLDS)
    if not report.valid:
        first = report.first_failure()
        assert first is not None
        return (
            0,
            "no conditional plan found (the search is incomplete): "
            f"the plan found fails at step {first.step}: {first.reason}",
            "",
        )
    note = (
        f"{report.failed} of a sample of {report.checked} worlds end in (:fail)"
        if report.sampled
        else ""
    )
    return report.failed, "", note


def solve_files(
    domain: str | Path,
    problem: str | Path,
    engine: str = DEFAULT_ENGINE,
    timeout: float = 60.0,
    allow_fail: bool = False,
    started: float | None = None,
) -> PlanResult:
    """Read ``domain`` and ``problem`` PDDL files and :func:`solve` them.

    ``timeout`` covers the reading too, counted from ``started`` (a ``time.monotonic()``
    instant, default now: a command passes its own start, so imports count as well).

    Raises:
        planner.reading.pddl.PddlError: for a file that cannot be read or parsed.
    """
    check_timeout(timeout)
    start = time.monotonic() if started is None else started
    try:
        with time_limit(start + timeout):
            pair = read_pair(domain, problem)
            lifted = pair.lifted()
            if lifted is None:  # beyond the lifted builder: unified-planning reads it
                return solve(
                    pair.problem(),
                    engine=engine,
                    timeout=timeout,
                    started=start,
                    allow_fail=allow_fail,
                )
            built: list[Problem] = []

            def boolean() -> Problem:  # for engine calls only, read once
                if not built:
                    from planner.grounding.from_up import boolean_problem

                    built.append(boolean_problem(pair.problem(warn=False)))
                return built[0]

            return _solve(
                lambda: lifted,
                boolean,
                engine,
                start,
                timeout,
                DEFAULT_MEMORY_LIMIT,
                False,
                allow_fail=allow_fail,
            )
    except DeadlineReached:
        return _timed_out(engine, start, timeout)
