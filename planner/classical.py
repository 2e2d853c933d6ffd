"""Classical planner calls through unified-planning, each in its own process group.

Each call runs in a forked child that starts a new session (process group), works in a private
temporary directory (unified-planning's fast-downward writes ``output.sas`` into the working
directory, so calls sharing one corrupt each other) and runs under an address-space limit that
its own children (the fast-downward translator and search) inherit. When a call runs past its
time limit, the parent kills the whole process group: no process outlives a call. Several
calls can run side by side, one child each.
"""

from __future__ import annotations

import os
import resource
import shutil
import signal
import tempfile
import time
import traceback
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from multiprocessing import get_context
from multiprocessing.connection import Connection, wait

from unified_planning.engines import CompilationKind, PlanGenerationResultStatus
from unified_planning.model import Problem
from unified_planning.shortcuts import And, Compiler, FluentExp, Not, OneshotPlanner, Or

from planner.formula import Formula
from planner.grounding import GroundTask
from planner.product import ProductError, WorldProduct, world_of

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
#: Log fragments that mean the engine ran out of memory rather than out of plans.
_MEMORY_MARKERS = (
    "MemoryError",
    "failed to map",
    "bad_alloc",
    "out of memory",
    "Memory limit",
)
DEFAULT_ENGINE = "fast-downward"
#: Default number of worlds planned in one call (:mod:`planner.product`).
DEFAULT_PRODUCT = 32
#: Products stay under this many ground atoms (worlds times atoms per world).
PRODUCT_ATOMS = 4000
#: A product must cost less than this fraction of a single call per world, or it shrinks.
PRODUCT_PAYS = 0.75
#: Default address-space limit of one classical call (bytes), children included.
DEFAULT_MEMORY_LIMIT = 4 * 1024**3

_COMPILATIONS = (
    CompilationKind.GROUNDING,
    CompilationKind.QUANTIFIERS_REMOVING,
    CompilationKind.DISJUNCTIVE_CONDITIONS_REMOVING,
    CompilationKind.CONDITIONAL_EFFECTS_REMOVING,
    CompilationKind.NEGATIVE_CONDITIONS_REMOVING,
)


class CallStatus(Enum):
    """How a classical call ended."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"  # proven: the engine exhausted the search space
    GAVE_UP = "gave-up"  # unsolvable as far as the (incomplete) engine could tell
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass(frozen=True, slots=True)
class Query:
    """One classical problem: a fully known state and a goal (``None``: the task's)."""

    state: int
    goal: Formula | None = None


@dataclass(frozen=True, slots=True)
class CallResult:
    """A classical call's outcome: the plan as ground action indices, or why there is none."""

    status: CallStatus
    plan: tuple[int, ...] = ()
    message: str = ""
    time_s: float = 0.0


class EngineUnavailable(ValueError):
    """The named engine is unknown or not installed."""


def available_engines() -> list[str]:
    """Return the engine names of :data:`ENGINES` that are installed."""
    from unified_planning.environment import get_environment

    installed = set(get_environment().factory.engines)
    return [name for name, up_name in ENGINES.items() if up_name in installed]


def check_engine(name: str) -> str:
    """Return the unified-planning name of engine ``name``.

    Raises:
        EngineUnavailable: naming the available engines.
    """
    available = available_engines()
    if name not in ENGINES or name not in available:
        raise EngineUnavailable(
            f"unknown or unavailable engine {name!r}; available: {', '.join(available)}"
        )
    return ENGINES[name]


class ClassicalPlanner:
    """Turn ground queries into unified-planning problems and solve them in child processes.

    Args:
        problem: the original (lifted) problem; its sensing actions are left out.
        task: its grounding (atoms and action labels).
        engine: a key of :data:`ENGINES`.
        memory_limit: address-space limit per call in bytes.
        product: at most this many queries share one engine call, as the worlds of a
            product problem (:mod:`planner.product`); 1 turns products off.
    """

    def __init__(
        self,
        problem: Problem,
        task: GroundTask,
        engine: str = DEFAULT_ENGINE,
        memory_limit: int = DEFAULT_MEMORY_LIMIT,
        product: int = DEFAULT_PRODUCT,
    ) -> None:
        if product < 1:
            raise ValueError(f"product size must be >= 1, got {product}")
        self.engine = engine
        self.up_engine = check_engine(engine)
        self.task = task
        self.memory_limit = memory_limit
        self.base = _classical_base(problem)
        self._fluent = {f.name: f for f in self.base.fluents}
        self._object = {o.name: o for o in self.base.all_objects}
        self.compilations = _needed_compilations(self.base, self.up_engine)
        self.goal_compilations: tuple[CompilationKind, ...] | None = None
        # Products only where the product stays small for the engine's translator.
        size = len(task.atoms) + len(task.static_true)
        self.product = max(1, min(product, PRODUCT_ATOMS // max(1, size)))
        self._product: WorldProduct | None = None
        self._product_compilations: dict[bool, tuple[CompilationKind, ...]] = {}
        _prepare_plan_reader()
        self._plain_kind = None
        self._plain_kind = self.to_problem(Query(0)).kind
        self._product_kind = None
        self.calls = 0
        self.call_time = 0.0
        self._singles = [0.0, 0]  # total time and number of solved single-world calls
        self.last_pids: list[int] = []
        self.last_workdirs: list[str] = []

    def solve(self, queries: Sequence[Query], timeout: float) -> list[CallResult]:
        """Solve ``queries`` side by side (one child each, at most ``os.cpu_count()`` at once).

        Args:
            queries: the classical problems.
            timeout: wall-clock limit per call, seconds.

        Returns:
            One result per query, in order.
        """
        if self.goal_compilations is None:
            custom = next((q for q in queries if q.goal is not None), None)
            if custom is not None:  # a disjunctive goal may need more compilations
                self.goal_compilations = _needed_compilations(
                    self.to_problem(custom), self.up_engine
                )
        groups = self._groups(len(queries))
        if len(groups) < len(queries):
            self._prepare_product(queries)
            if self.product == 1:  # the product cannot be built for this problem
                groups = [[i] for i in range(len(queries))]
        out: list[CallResult | None] = [None] * len(queries)
        running: dict[Connection, tuple[list[int], object, float, str, float]] = {}
        self.last_pids = []
        self.last_workdirs = []
        try:
            self._run_all(queries, groups, running, out, timeout)
        finally:  # interrupted (Ctrl-C, SIGTERM): leave no engine running
            for entry in running.values():
                _kill_tree(entry[1].pid)  # type: ignore[attr-defined]
        results = [CallResult(CallStatus.ERROR) if r is None else r for r in out]
        self.call_time += sum(r.time_s for r in results)
        return results

    def _learn(self, size: int, seconds: float, results: list[CallResult]) -> bool:
        """Learn from one finished call; return whether the product size shrank.

        A product of ``k`` worlds is one engine call, but the engine's search grows faster
        than ``k`` on large groundings (16 colorballs-11 worlds: 10 s, against 0.35 s for
        one; unix4 gains nothing at any size). Each solved product's wall time per world is
        compared with the mean wall time of solved single-world calls; if it saves less than
        a quarter, the product size is halved below that product's size (and never grown
        back), and the calls of the batch not yet started are split to the new size.
        """
        if any(r.status is not CallStatus.SOLVED for r in results):
            return False  # a failed product was halved inside: its time says little
        if size == 1:
            self._singles[0] += seconds
            self._singles[1] += 1
            return False
        if not self._singles[1]:
            return False
        single = self._singles[0] / self._singles[1]
        if seconds / size <= PRODUCT_PAYS * single or self.product <= size // 2:
            return False
        self.product = max(1, size // 2)
        return True

    def _groups(self, n: int) -> list[list[int]]:
        """Split query indices into calls: one per core, each at most ``product`` worlds."""
        if self.product == 1 or n <= 1:
            return [[i] for i in range(n)]
        count = max(min(os.cpu_count() or 1, n), -(-n // self.product))
        return [list(range(i, n, count)) for i in range(count)]

    def _prepare_product(self, queries: Sequence[Query]) -> None:
        """Build the product domain and its compilations once, before forking."""
        if self._product is None:
            try:
                self._product = WorldProduct(self.base)
            except ProductError:
                self.product = 1
                return
        plain = Query(queries[0].state)
        samples = {False: [plain, plain]}
        custom = next((q for q in queries if q.goal is not None), None)
        if custom is not None:  # a disjunctive goal may need more compilations
            samples[True] = [plain, custom]
        for key, sample in samples.items():
            if key not in self._product_compilations:
                self._product_compilations[key] = _needed_compilations(
                    self._product_problem(sample), self.up_engine
                )

    def _run_all(self, queries, pending, running, out, timeout) -> None:  # type: ignore[no-untyped-def]
        """Run the calls of ``pending`` (lists of query indices), filling ``out``."""
        ctx = get_context("fork")
        jobs = max(1, min(len(pending), os.cpu_count() or 1))
        while pending or running:
            while pending and len(running) < jobs:
                group = pending.pop(0)
                parent, child = ctx.Pipe(duplex=False)
                # The parent owns the work directory: a killed child cannot clean up.
                workdir = tempfile.mkdtemp(prefix="anchorplan-")
                proc = ctx.Process(
                    target=self._child,
                    args=(child, [queries[i] for i in group], workdir),
                    daemon=False,
                )
                started = time.monotonic()
                proc.start()
                self.calls += 1
                assert proc.pid is not None  # start() has set it
                self.last_pids.append(proc.pid)
                self.last_workdirs.append(workdir)
                child.close()
                running[parent] = (group, proc, started + timeout, workdir, started)
            now = time.monotonic()
            next_deadline = min(entry[2] for entry in running.values())
            ready = wait(list(running), timeout=max(0.0, next_deadline - now))
            now = time.monotonic()
            for conn in list(running):
                group, proc, deadline, workdir, started = running[conn]
                if conn in ready:
                    try:
                        results = conn.recv()
                    except EOFError:
                        results = [
                            CallResult(CallStatus.ERROR, message="engine process died")
                        ]
                elif now >= deadline:
                    results = [
                        CallResult(
                            CallStatus.TIMEOUT, message="classical call timed out"
                        )
                    ]
                else:
                    continue
                _kill_tree(proc.pid)  # type: ignore[attr-defined]
                proc.join()  # type: ignore[attr-defined]
                shutil.rmtree(workdir, ignore_errors=True)
                conn.close()
                del running[conn]
                if len(results) != len(group):  # the whole call failed
                    results = [results[0] if results else CallResult(CallStatus.ERROR)]
                    results = results * len(group)
                for i, result in zip(group, results, strict=True):
                    out[i] = result
                if self._learn(len(group), now - started, results):
                    k = self.product
                    pending[:] = [
                        g[j : j + k] for g in pending for j in range(0, len(g), k)
                    ]

    def _child(self, conn: Connection, group: list[Query], workdir: str) -> None:
        os.setsid()
        _become_subreaper()  # orphaned engine processes stay below us, where we find them
        warnings.simplefilter("ignore")  # "cannot establish whether ... can solve"
        try:
            resource.setrlimit(
                resource.RLIMIT_AS, (self.memory_limit, self.memory_limit)
            )
            os.chdir(workdir)  # engines write their files here
            conn.send(self._run_group(group))
        except MemoryError:
            conn.send([CallResult(CallStatus.ERROR, message="memory limit reached")])
        except BaseException as error:  # report, never hang the parent
            last = traceback.format_exception_only(type(error), error)[-1].strip()
            conn.send([CallResult(CallStatus.ERROR, message=last)])
        finally:
            conn.close()
            os._exit(0)

    def _run_group(self, group: list[Query]) -> list[CallResult]:
        """Solve ``group`` in this process: as one product, halved while that fails."""
        start = time.perf_counter()
        results: list[CallResult] | None
        if len(group) == 1:
            results = [self._run(group[0])]
        else:
            results = self._run_product(group)
            if results is None:  # some world failed: find it by halving
                half = len(group) // 2
                return self._run_group(group[:half]) + self._run_group(group[half:])
        spent = (time.perf_counter() - start) / len(results)
        return [CallResult(r.status, r.plan, r.message, spent) for r in results]

    def _product_problem(self, group: list[Query]) -> Problem:
        assert self._product is not None
        task = self.task
        problem = self._product.problem(
            f"{self.base.name}-x{len(group)}",
            [[*task.static_true, *task.state_atoms(q.state)] for q in group],
            [task.goal if q.goal is None else q.goal for q in group],
            task.atoms,
            _ClosedWorldProblem,
        )
        if all(q.goal is None for q in group):  # the number of worlds leaves it alone
            if self._product_kind is None:
                self._product_kind = problem.kind
            problem.fixed_kind = self._product_kind
        return problem

    def _run_product(self, group: list[Query]) -> list[CallResult] | None:
        """Plan every query of ``group`` in one call; None if the product is not solved."""
        problem = self._product_problem(group)
        custom = any(q.goal is not None for q in group)
        result, maps = self._solve_up(problem, self._product_compilations[custom])
        if result.status not in _SOLVED:
            if result.status == PlanGenerationResultStatus.TIMEOUT:
                return [CallResult(CallStatus.TIMEOUT)] * len(group)
            return None
        plans: list[list[int]] = [[] for _ in group]
        for instance in _mapped_back(result.plan.actions, maps):
            world, args = world_of(
                [p.object().name for p in instance.actual_parameters]
            )
            label = " ".join((instance.action.name.lower(), *args))
            plans[world].append(self.task.by_label[label])
        return [CallResult(CallStatus.SOLVED, tuple(plan)) for plan in plans]

    def _solve_up(self, problem: Problem, kinds):  # type: ignore[no-untyped-def]
        """Compile ``problem`` by ``kinds`` and solve it; return the result and map-backs."""
        maps = []
        for kind in kinds:
            with Compiler(problem_kind=problem.kind, compilation_kind=kind) as compiler:
                compiled = compiler.compile(problem, kind)
            problem = compiled.problem
            maps.append(compiled.map_back_action_instance)
        with OneshotPlanner(name=self.up_engine) as planner:
            planner.skip_checks = True  # checked once, on the base problem
            return planner.solve(problem), maps

    def to_problem(self, query: Query) -> Problem:
        """Build the unified-planning classical problem of ``query``."""
        problem = _copy_base(self.base)
        for name, args in self.task.static_true:
            problem.set_initial_value(self._node(name, args), True)
        for name, args in self.task.state_atoms(query.state):
            problem.set_initial_value(self._node(name, args), True)
        if query.goal is not None:
            problem.clear_goals()
            problem.add_goal(self._formula(query.goal))
        else:
            problem.fixed_kind = self._plain_kind
        return problem

    def _run(self, query: Query) -> CallResult:
        kinds = (
            self.compilations if query.goal is None else self.goal_compilations or ()
        )
        result, maps = self._solve_up(self.to_problem(query), kinds)
        status = result.status
        log = " ".join(str(m.message) for m in result.log_messages or [])
        if any(marker in log for marker in _MEMORY_MARKERS):
            return CallResult(CallStatus.ERROR, message="memory limit reached")
        if status in _SOLVED:
            indices = []
            for instance in _mapped_back(result.plan.actions, maps):
                label = " ".join(
                    (
                        instance.action.name.lower(),
                        *(p.object().name for p in instance.actual_parameters),
                    )
                )
                indices.append(self.task.by_label[label])
            return CallResult(CallStatus.SOLVED, tuple(indices))
        if status == PlanGenerationResultStatus.UNSOLVABLE_PROVEN:
            return CallResult(CallStatus.UNSOLVABLE)
        if status == PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY:
            proven = self.engine in COMPLETE_ENGINES
            return CallResult(CallStatus.UNSOLVABLE if proven else CallStatus.GAVE_UP)
        if status == PlanGenerationResultStatus.TIMEOUT:
            return CallResult(CallStatus.TIMEOUT)
        if status == PlanGenerationResultStatus.MEMOUT:
            return CallResult(CallStatus.ERROR, message="engine ran out of memory")
        log = " ".join(str(m.message) for m in result.log_messages or [])[-300:]
        return CallResult(
            CallStatus.ERROR, message=f"engine status {status.name} {log}".strip()
        )

    def _node(self, name: str, args: tuple[str, ...]):  # type: ignore[no-untyped-def]
        return FluentExp(self._fluent[name], [self._object[a] for a in args])

    def _formula(self, f: Formula):  # type: ignore[no-untyped-def]
        tag = f[0]
        em = self.base.environment.expression_manager
        if tag == "T":
            return em.TRUE()
        if tag == "F":
            return em.FALSE()
        if tag == "atom":
            return self._node(*self.task.atoms[f[1]])
        if tag == "not":
            return Not(self._formula(f[1]))
        parts = [self._formula(g) for g in f[1]]
        return And(parts) if tag == "and" else Or(parts)


class _ClosedWorldProblem(Problem):
    """A classical problem whose ``initial_values`` lists only the explicit (true) atoms.

    unified-planning's ``initial_values`` enumerates every grounding of every fluent (all object
    tuples for untyped predicates) and its PDDL writer calls it once per problem: seconds on the
    benchmark domains, for atoms that are false anyway. Every fluent defaults to false here, so
    the explicit values are the whole initial state under the closed-world assumption.
    """

    #: The problem kind, when known in advance (see :attr:`kind`).
    fixed_kind = None

    @property
    def initial_values(self):  # type: ignore[no-untyped-def,override]
        """Return the explicit initial values (all true atoms; the rest default to false)."""
        return self.explicit_initial_values

    @property
    def kind(self):  # type: ignore[no-untyped-def,override]
        """Return ``fixed_kind`` if set, else the kind unified-planning computes.

        unified-planning recomputes the kind (a walk over every action) each time it is
        asked, seven times per engine call; the queries of one task differ only in their
        boolean initial values, which do not change it, so it is computed once per task
        (and once per product of that task) before the children fork.
        """
        if self.fixed_kind is not None:
            return self.fixed_kind
        return super().kind


_SOLVED = (
    PlanGenerationResultStatus.SOLVED_SATISFICING,
    PlanGenerationResultStatus.SOLVED_OPTIMALLY,
)


def _mapped_back(steps, maps):  # type: ignore[no-untyped-def]
    """Yield the base action instances of compiled plan ``steps`` (auxiliary ones dropped)."""
    for step in steps:
        instance = step
        for back in reversed(maps):
            instance = back(instance)
            if instance is None:
                break  # an auxiliary action of a compilation
        if instance is not None:
            yield instance


def _copy_base(base: Problem) -> Problem:
    copy = _ClosedWorldProblem(base.name, base.environment)
    for fluent in base.fluents:
        copy.add_fluent(fluent, default_initial_value=False)
    copy.add_objects(base.all_objects)
    copy.add_actions(base.actions)
    for goal in base.goals:
        copy.add_goal(goal)
    return copy


def _classical_base(problem: Problem) -> Problem:
    """Copy ``problem`` without sensing actions, initial state or uncertainty."""
    from unified_planning.model.action import SensingAction

    base = _ClosedWorldProblem(f"{problem.name}-classical", problem.environment)
    for fluent in problem.fluents:
        base.add_fluent(fluent, default_initial_value=False)
    base.add_objects(problem.all_objects)
    for action in problem.actions:
        if isinstance(action, SensingAction):
            continue
        base.add_action(action)
    for goal in problem.goals:
        base.add_goal(goal)
    return base


def _needed_compilations(base: Problem, up_engine: str) -> tuple[CompilationKind, ...]:
    """Return the compilations ``up_engine`` needs for ``base``'s kind (checked once)."""
    kinds: list[CompilationKind] = []
    problem = base
    with OneshotPlanner(name=up_engine) as planner:
        for kind in _COMPILATIONS:
            if planner.supports(problem.kind):
                return tuple(kinds)
            try:
                with Compiler(
                    problem_kind=problem.kind, compilation_kind=kind
                ) as compiler:
                    problem = compiler.compile(problem, kind).problem
            except Exception:  # a compiler that does not apply to this problem
                continue
            kinds.append(kind)
    return tuple(kinds)


_PLAN_READER = None


def _prepare_plan_reader() -> None:
    """Build one PDDL reader before forking, for the engines to parse their plan files.

    unified-planning's PDDL planners build a new ``PDDLReader`` (its whole pyparsing grammar,
    about 0.2 s) to read every plan file; a child forked after this inherits the built one.
    """
    global _PLAN_READER
    if _PLAN_READER is not None:
        return
    import unified_planning.engines.pddl_planner as pddl_planner
    from unified_planning.io import PDDLReader

    reader = PDDLReader()
    _PLAN_READER = reader

    def shared_reader(environment=None):  # type: ignore[no-untyped-def]
        return reader if environment in (None, reader._env) else PDDLReader(environment)

    pddl_planner.PDDLReader = shared_reader  # type: ignore[attr-defined,assignment]


def _become_subreaper() -> None:
    """Make orphaned descendants re-parent to this process (Linux), not to init."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        pass


def _parents() -> dict[int, int]:
    """Return ``pid -> parent pid`` for every process, read from ``/proc``."""
    out: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            out[int(entry)] = int(fields[1])
    return out


def descendants(pid: int) -> list[int]:
    """Return the pids of every process below ``pid``."""
    children: dict[int, list[int]] = {}
    for child, parent in _parents().items():
        children.setdefault(parent, []).append(child)
    found: list[int] = []
    stack = [pid]
    while stack:
        for child in children.get(stack.pop(), ()):
            found.append(child)
            stack.append(child)
    return found


def _kill_tree(pid: int) -> None:
    """Kill ``pid`` and everything below it, whatever session or group they moved to.

    unified-planning starts fast-downward with ``start_new_session=True``, so killing the
    call's process group alone misses the driver, translator and search. The tree is frozen
    first (SIGSTOP), so nothing forks while it is collected, then killed.
    """
    victims: set[int] = set()
    for _ in range(3):
        new = [p for p in [pid, *descendants(pid)] if p not in victims]
        if not new:
            break
        for p in new:
            _signal(p, signal.SIGSTOP)
        victims.update(new)
    for p in victims:
        _signal(p, signal.SIGKILL)
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def _signal(pid: int, sig: int) -> None:
    try:
        os.kill(pid, sig)
    except (ProcessLookupError, PermissionError):
        pass
