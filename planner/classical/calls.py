"""Classical planner calls through unified-planning, each in a supervised child process.

:class:`ClassicalPlanner` turns queries of a ground task into unified-planning classical
problems (:mod:`planner.classical.problem`), groups them into product problems that plan many
worlds in one call (:mod:`planner.classical.product`) and runs each call in a child of a
:class:`planner.classical.process.Supervisor` (own process group, address-space limit, the
whole tree killed at the call's deadline). The engine names and the call vocabulary live in
:mod:`planner.classical.engines` and are re-exported here.
"""

from __future__ import annotations

import os
import time
import warnings
from collections.abc import Sequence

from unified_planning.model import Problem

from planner.classical.bounds import (
    DEFAULT_MEMORY_LIMIT,
    DEFAULT_PRODUCT,
    PRODUCT_ACTIONS,
    PRODUCT_ATOMS,
    negated_action,
    product_size,
)
from planner.classical.effect_cases import base_name
from planner.classical.engines import (
    COMPLETE_ENGINES,
    DEFAULT_ENGINE,
    ENGINES,
    CallResult,
    CallStatus,
    ClassicalEngine,
    EngineUnavailable,
    Query,
    available_engines,
    check_engine,
)
from planner.classical.problem import (  # before the engine layer: ConfigSpace deferred
    SOLVED,
    ClosedWorldProblem,
    CompilationKind,
    PlanGenerationResultStatus,
    classical_base,
    copy_base,
    mapped_back,
    needed_compilations,
    prepare_plan_reader,
    solve_compiled,
)
from planner.classical.process import ChildOutcome, Ended, Supervisor
from planner.classical.product import ProductError, WorldProduct, world_of
from planner.formula import Formula
from planner.grounding.ground import GroundTask

__all__ = [
    "COMPLETE_ENGINES",
    "DEFAULT_ENGINE",
    "DEFAULT_MEMORY_LIMIT",
    "DEFAULT_PRODUCT",
    "PRODUCT_ACTIONS",
    "PRODUCT_ATOMS",
    "ENGINES",
    "CallResult",
    "CallStatus",
    "ClassicalEngine",
    "ClassicalPlanner",
    "EngineUnavailable",
    "Query",
    "available_engines",
    "check_engine",
    "product_size",
]

#: Log fragments that mean the engine ran out of memory rather than out of plans.
_MEMORY_MARKERS = (
    "MemoryError",
    "failed to map",
    "bad_alloc",
    "out of memory",
    "Memory limit",
)
#: With ``adaptive_by_time``: a product must cost less than this fraction of a single call per
#: world, or it shrinks.
PRODUCT_PAYS = 0.75

#: One engine call: the indices of its queries in the batch, and the queries.
_Job = tuple[list[int], list[Query]]
#: How a child that did not return results becomes a call result.
_FAILED_CHILD = {
    Ended.TIMEOUT: CallResult(CallStatus.TIMEOUT, message="classical call timed out"),
    Ended.DIED: CallResult(CallStatus.ERROR, message="engine process died"),
    Ended.MEMORY: CallResult(CallStatus.ERROR, message="memory limit reached"),
}


class ClassicalPlanner:
    """Turn ground queries into unified-planning problems and solve them in child processes.

    Args:
        problem: the original (lifted) problem; its sensing actions are left out.
        task: its grounding (atoms and action labels).
        engine: a key of :data:`ENGINES`.
        memory_limit: address-space limit per call in bytes.
        product: at most this many queries share one engine call, as the worlds of a
            product problem (:mod:`planner.classical.product`); 1 turns products off. It is capped
            by the task's size (:data:`PRODUCT_ATOMS`, :data:`PRODUCT_ACTIONS`).
        adaptive_by_time: also shrink products whose measured wall time per world does not
            beat single calls (see :meth:`_learn`). Off by default: it makes the plan depend
            on the machine's load, where counts alone give the same plan every run.
    """

    def __init__(
        self,
        problem: Problem,
        task: GroundTask,
        engine: str = DEFAULT_ENGINE,
        memory_limit: int = DEFAULT_MEMORY_LIMIT,
        product: int = DEFAULT_PRODUCT,
        adaptive_by_time: bool = False,
    ) -> None:
        if product < 1:
            raise ValueError(f"product size must be >= 1, got {product}")
        self.engine = engine
        self.up_engine = check_engine(engine)
        self.task = task
        self.memory_limit = memory_limit
        self.supervisor: Supervisor[_Job] = Supervisor(memory_limit)
        self.base = classical_base(problem)
        self._fluent = {f.name: f for f in self.base.fluents}
        self._object = {o.name: o for o in self.base.all_objects}
        negated = negated_action(task)
        self.compilations = needed_compilations(self.base, self.up_engine, negated)
        self.goal_compilations: tuple[CompilationKind, ...] | None = None
        self.adaptive_by_time = adaptive_by_time
        self.product = product_size(task, product)
        self._product: WorldProduct | None = None
        self._product_compilations: dict[bool, tuple[CompilationKind, ...]] = {}
        prepare_plan_reader()
        self._plain_kind = None
        self._plain_kind = self.to_problem(Query(0)).kind
        self._product_kind = None
        self.call_time = 0.0
        self._singles = [0.0, 0]  # total time and number of solved single-world calls

    @property
    def calls(self) -> int:
        """Return the number of engine calls (child processes) made so far."""
        return self.supervisor.started

    @property
    def last_pids(self) -> list[int]:
        """Return the pids of the children of the last :meth:`solve`."""
        return self.supervisor.last_pids

    @property
    def last_workdirs(self) -> list[str]:
        """Return the work directories of the children of the last :meth:`solve`."""
        return self.supervisor.last_workdirs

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
                self.goal_compilations = needed_compilations(
                    self.to_problem(custom), self.up_engine
                )
        groups = self._groups(len(queries))
        if len(groups) < len(queries):
            self._prepare_product(queries)
            if self.product == 1:  # the product cannot be built for this problem
                groups = [[i] for i in range(len(queries))]
        out: list[CallResult | None] = [None] * len(queries)
        jobs: list[_Job] = [(g, [queries[i] for i in g]) for g in groups]

        def on_end(job: _Job, outcome: ChildOutcome, pending: list[_Job]) -> None:
            group = job[0]
            results = self._results_of(outcome, len(group))
            for i, result in zip(group, results, strict=True):
                out[i] = result
            if self._learn(len(group), outcome.seconds, results):
                k = self.product
                pending[:] = [
                    (g[j : j + k], qs[j : j + k])
                    for g, qs in pending
                    for j in range(0, len(g), k)
                ]

        self.supervisor.run(jobs, self._work, timeout, on_end)
        results = [CallResult(CallStatus.ERROR) if r is None else r for r in out]
        self.call_time += sum(r.time_s for r in results)
        return results

    @staticmethod
    def _results_of(outcome: ChildOutcome, size: int) -> list[CallResult]:
        """Return the ``size`` results of one call: its own, or its failure for each."""
        if outcome.ended is Ended.RETURNED and len(outcome.value) == size:
            return list(outcome.value)
        if outcome.ended is Ended.RETURNED:  # the whole call failed
            failure = (
                outcome.value[0] if outcome.value else CallResult(CallStatus.ERROR)
            )
        else:
            failure = _FAILED_CHILD.get(
                outcome.ended, CallResult(CallStatus.ERROR, message=outcome.message)
            )
        return [failure] * size

    def _work(self, job: _Job) -> list[CallResult]:
        """Run in the child: solve the queries of ``job``."""
        warnings.simplefilter("ignore")  # "cannot establish whether ... can solve"
        return self._run_group(job[1])

    def _learn(self, size: int, seconds: float, results: list[CallResult]) -> bool:
        """Learn from one finished call's time; return whether the product size shrank.

        Only with ``adaptive_by_time``; otherwise the size is fixed by :func:`product_size`.

        A product of ``k`` worlds is one engine call, but the engine's search grows faster
        than ``k`` on large groundings (16 colorballs-11 worlds: 10 s, against 0.35 s for
        one; unix4 gains nothing at any size). Each solved product's wall time per world is
        compared with the mean wall time of solved single-world calls; if it saves less than
        a quarter, the product size is halved below that product's size (and never grown
        back), and the calls of the batch not yet started are split to the new size.
        """
        if not self.adaptive_by_time:
            return False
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
                self._product_compilations[key] = needed_compilations(
                    self._product_problem(sample), self.up_engine
                )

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
        assert results is not None
        spent = (time.perf_counter() - start) / len(results)
        return [CallResult(r.status, r.plan, r.message, spent) for r in results]

    def _product_problem(self, group: list[Query]) -> Problem:
        assert self._product is not None
        task = self.task
        problem = self._product.problem(
            f"{self.base.name}-x{len(group)}",
            [[*sorted(task.static_true), *task.state_atoms(q.state)] for q in group],
            [task.goal if q.goal is None else q.goal for q in group],
            task.atoms,
            ClosedWorldProblem,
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
        result, maps = solve_compiled(
            problem, self._product_compilations[custom], self.up_engine
        )
        if result.status not in SOLVED:
            if result.status == PlanGenerationResultStatus.TIMEOUT:
                return [CallResult(CallStatus.TIMEOUT)] * len(group)
            return None
        plans: list[list[int]] = [[] for _ in group]
        for instance in mapped_back(result.plan.actions, maps):
            world, args = world_of(
                [p.object().name for p in instance.actual_parameters]
            )
            label = " ".join((base_name(instance.action.name).lower(), *args))
            plans[world].append(self.task.by_label[label])
        return [CallResult(CallStatus.SOLVED, tuple(plan)) for plan in plans]

    def to_problem(self, query: Query) -> Problem:
        """Build the unified-planning classical problem of ``query``."""
        problem = copy_base(self.base)
        for name, args in sorted(self.task.static_true):
            problem.set_initial_value(self._node(name, args), True)
        for name, args in self.task.state_atoms(query.state):
            problem.set_initial_value(self._node(name, args), True)
        if query.goal is not None:
            problem.clear_goals()
            problem.add_goal(self._formula(query.goal))
        else:
            problem.fixed_kind = self._plain_kind  # type: ignore[attr-defined]
        return problem

    def _run(self, query: Query) -> CallResult:
        kinds = (
            self.compilations if query.goal is None else self.goal_compilations or ()
        )
        result, maps = solve_compiled(self.to_problem(query), kinds, self.up_engine)
        status = result.status
        log = " ".join(str(m.message) for m in result.log_messages or [])
        if any(marker in log for marker in _MEMORY_MARKERS):
            return CallResult(CallStatus.ERROR, message="memory limit reached")
        if status in SOLVED:
            indices = []
            for instance in mapped_back(result.plan.actions, maps):
                label = " ".join(
                    (
                        base_name(instance.action.name).lower(),
                        *(p.object().name for p in instance.actual_parameters),
                    )
                )
                indices.append(self.task.by_label[label])
            return CallResult(CallStatus.SOLVED, tuple(indices))
        if status == PlanGenerationResultStatus.UNSOLVABLE_PROVEN:
            return CallResult(
                CallStatus.UNSOLVABLE, message=f"{self.engine} proved it unsolvable"
            )
        if status == PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY:
            if self.engine in COMPLETE_ENGINES:
                return CallResult(
                    CallStatus.UNSOLVABLE,
                    message=f"{self.engine}'s search exhausted the states its delete "
                    "relaxation does not rule out",
                )
            return CallResult(CallStatus.GAVE_UP)
        if status == PlanGenerationResultStatus.TIMEOUT:
            return CallResult(CallStatus.TIMEOUT)
        if status == PlanGenerationResultStatus.MEMOUT:
            return CallResult(CallStatus.ERROR, message="engine ran out of memory")
        return CallResult(
            CallStatus.ERROR,
            message=f"engine status {status.name} {log[-300:]}".strip(),
        )

    def _node(self, name: str, args: tuple[str, ...]):  # type: ignore[no-untyped-def]
        em = self.base.environment.expression_manager
        return em.FluentExp(self._fluent[name], [self._object[a] for a in args])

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
            return em.Not(self._formula(f[1]))
        parts = [self._formula(g) for g in f[1]]
        return em.And(parts) if tag == "and" else em.Or(parts)
