"""The execution core: walk a conditional plan, anchoring every symbol before use.

Before each action the executor resolves its symbol arguments to anchors (Find the
first time, the tracked anchor while it is current, Reacquire once it is obsolete),
runs the registered skill, reports what happened to the context-aware module and
applies its decisions. A sensing action's truth values pick the branch. A definite
description that Find finds ambiguous is disambiguated by planning and running a
contingent sub-problem (:mod:`executor.disambiguate`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import anchoring
import planner
from executor.acquisition import AccuracyAcquisition
from executor.configuration import AnchoringConfig
from executor.context import MODES, Event, Occurrence, Verdict, decide
from executor.core.outcome import (
    GoalContradicted,
    Outcome,
    PlanFailed,
    Status,
    StepFailure,
)
from executor.errors import SetupError
from executor.goal_check import check_goal, goal_report, referents
from executor.identify import disambiguate
from executor.knowledge import DEFAULT_MAX_REPLANS, KnowledgeBase, KnowledgeError
from executor.plans import fail_leaf_reason, plan_symbols, plan_text
from executor.port import WorldPort
from executor.resolve import ResolutionError, Resolver
from executor.skills import (
    SKILLS,
    Binding,
    Skill,
    SkillCall,
    SkillConfig,
    SkillContext,
    SkillError,
    bindings,
    split_atom,
)
from executor.symbols import SymbolTable, SymbolTableError, map_anchor
from executor.trace import Trace
from executor.transient import rule_out
from executor.verify import Verifier, needs_verification, verify_partial
from planner.plan import iter_nodes

#: Plans a contingent problem given as (domain text, problem text).
Solver = Callable[[str, str], "planner.Node | None"]


class Executor:
    """Carries out conditional plans in one world.

    Args:
        world: The world port.
        table: Groundings and descriptions of the symbols.
        skills: Skill name -> skill (default :data:`executor.skills.SKILLS`).
        actions: Action name -> the skill that carries it out (a skill name, a
            ``(skill, argument positions)`` pair or a
            :class:`~executor.skills.Binding`); an action not listed is the
            skill of its own name.
        mode: One of :data:`executor.context.MODES`.
        skill_config: Parameters of the default skills.
        trace: Where every step and operation is recorded.
        expected: Prior (x, y) of symbols, to look toward when not in view.
        solver: Plans contingent problems (the ambiguity sub-problems and the
            replans); None disables both.
        knowledge: The knowledge base of the plan's problem: preconditions are
            monitored against it and replans are stated from it. None runs the
            plan unmonitored.
        max_replans: Replans allowed before the run gives up.
        anchoring_config: Find / Track / Reacquire parameters, constraints, prediction,
            retries and event observers; None for the defaults.
        map_symbols: Symbol -> (x, y) of symbols anchored to map coordinates,
            never perceived (traffic's road nodes).

    Raises:
        SetupError: For a bad mode, ``max_replans`` or action table.
    """

    def __init__(
        self,
        world: WorldPort,
        table: SymbolTable,
        *,
        skills: Mapping[str, Skill] | None = None,
        actions: Mapping[str, str | Binding | tuple[str, tuple[int, ...]]]
        | None = None,
        mode: str = "absolute",
        skill_config: SkillConfig | None = None,
        trace: Trace | None = None,
        expected: Mapping[str, tuple[float, float]] | None = None,
        solver: Solver | None = None,
        knowledge: KnowledgeBase | None = None,
        max_replans: int = DEFAULT_MAX_REPLANS,
        anchoring_config: AnchoringConfig | None = None,
        map_symbols: Mapping[str, tuple[float, float]] | None = None,
    ) -> None:
        if max_replans < 0:
            raise SetupError(f"max_replans must be >= 0, got {max_replans}")
        if mode not in MODES:
            raise SetupError(f"unknown mode {mode!r}; choose from {', '.join(MODES)}")
        self.world = world
        self.table = table
        self.skills = dict(SKILLS if skills is None else skills)
        try:
            self.actions = bindings(actions)
        except ValueError as error:
            raise SetupError(str(error)) from None
        self.map_symbols = dict(map_symbols or {})
        self.mode = mode
        self.skill_config = skill_config or SkillConfig()
        self.trace = trace or Trace()
        self.solver = solver
        self.knowledge = knowledge
        self.max_replans = max_replans
        self.replans = 0
        self.resolver = Resolver(
            world,
            table,
            mode,
            self.trace,
            expected,
            config=anchoring_config,
            on_moved=self._robot_moved,
        )
        odometry = (anchoring_config or AnchoringConfig()).odometry
        self.accuracy = (
            AccuracyAcquisition(self.resolver, odometry) if mode == "accuracy" else None
        )
        self.recoveries = 0
        self.held: dict[str, tuple[float, float, float]] = {}
        self.observations: dict[str, bool] = {}
        self.steps = 0
        #: Disambiguation sub-problems stated so far (names their candidates).
        self.subproblems = 0
        self.verifier = Verifier()
        #: Goal atoms sensed by the goal check at the end of a run.
        self.checked: set[str] = set()

    def binding(self, action: str) -> Binding:
        """Return how the action named ``action`` is carried out."""
        return self.actions.get(action) or Binding(action)

    def check(self, plan: planner.Node | None) -> None:
        """Check that every action has a skill and every symbol a description.

        Raises:
            SetupError: Naming every action without a skill at once, or the
                first action whose skill takes other arguments, or the first
                object that cannot be anchored.
        """
        names, _ = plan_symbols(plan)
        missing = sorted(n for n in names if self.binding(n).skill not in self.skills)
        if missing:
            listed = ", ".join(
                repr(n)
                if self.binding(n).skill == n
                else f"{n!r} (as {self.binding(n).skill!r})"
                for n in missing
            )
            raise SetupError(
                f"no skill registered for action{'s' if len(missing) > 1 else ''} "
                f"{listed} (registered: {', '.join(sorted(self.skills))})"
            )
        anchored: set[str] = set()
        unstated: set[str] = set()
        for node in iter_nodes(plan):
            name, args = split_atom(node.action)
            binding = self.binding(name)
            skill = self.skills[binding.skill]
            try:
                skill_args = binding.skill_args(args)
                if skill.arity is not None and len(skill_args) != skill.arity:
                    raise SkillError(
                        f"skill {binding.skill!r} takes {skill.arity} argument(s), "
                        f"given {len(skill_args)}"
                    )
                needed = skill.anchored(skill_args)
                anchored.update(s for s, _ in needed)
            except SkillError as error:
                raise SetupError(f"action {node.action!r}: {error}") from None
            if needed and not (skill.needs is not None and skill.needs.stated):
                unstated.add(binding.skill)
        if self.accuracy is not None and unstated:
            raise SetupError(
                "--mode accuracy: skill(s) "
                f"{', '.join(map(repr, sorted(unstated)))} state no tolerance for "
                "the objects they need (Needs.tolerances)"
            )
        # Only what a skill needs anchored must have a perceptual description.
        for symbol in sorted(s for s in anchored if self.needs_description(s)):
            try:
                self.table.description(symbol)
            except SymbolTableError as error:
                raise SetupError(str(error)) from None

    def needs_description(self, symbol: str) -> bool:
        """Return whether ``symbol`` must have a perceptual description to be anchored.

        Every anchored symbol but the map symbols (anchored to coordinates).
        """
        return symbol not in self.map_symbols

    def context(self, skill: Skill) -> SkillContext:
        """Return what ``skill`` sees of this run (never the executor itself)."""
        relative = self.resolver.relative
        return SkillContext(
            world=self.world,
            trace=self.trace,
            table=self.table,
            skill_config=self.skill_config,
            held=self.held,
            current_percept=self.resolver.current_percept,
            relations=None if relative is None else relative.net,
            image=self.resolver.image if skill.tracks else None,
            manager=self.resolver.manager if skill.tracks else None,
        )

    def execute(self, plan: planner.Node | None) -> Outcome:
        """Check ``plan``, then carry it out, replanning after failures.

        A failed skill, an unmet precondition, an observation the plan has no
        branch for or a lost anchor makes the executor state a new problem from
        its knowledge base and plan again, up to ``max_replans`` times.

        Raises:
            SetupError: If the plan cannot be executed at all (see :meth:`check`).
        """
        self.check(plan)
        self._notify(Occurrence(Event.TASK_STARTED))
        while True:
            try:
                self.walk(plan, self.knowledge)
                if self.knowledge is not None:
                    check_goal(self, self.knowledge)
                break
            except GoalContradicted as error:
                if error.final:
                    return self._fail(str(error))
                replanned, plan, reason = self._replan(str(error))
                if not replanned:
                    return self._fail(reason)
            except PlanFailed as error:
                return self._fail(str(error))
            except (StepFailure, ResolutionError) as error:
                replanned, plan, reason = self._replan(str(error))
                if not replanned:
                    return self._fail(reason)
        self._notify(Occurrence(Event.TASK_FINISHED))
        self.trace.emit("outcome", self.world.time, success=True)
        return self._outcome(Status.SUCCEEDED, "")

    def _fail(self, reason: str) -> Outcome:
        self._notify(Occurrence(Event.TASK_ABORTED))
        self.trace.emit("outcome", self.world.time, success=False, reason=reason)
        return self._outcome(Status.FAILED, reason)

    def _outcome(self, status: Status, reason: str) -> Outcome:
        goal = () if self.knowledge is None else goal_report(self, self.knowledge)
        goal += referents(self, goal)
        return Outcome(
            status,
            self.steps - self.verifier.steps,
            reason,
            dict(self.observations),
            self.replans,
            goal,
            {
                "acquisitions": self.verifier.acquisitions,
                "steps": self.verifier.steps,
                "sensing": self.verifier.sensed + len(self.checked),
                "looks": self.verifier.looks,
            },
        )

    def _replan(self, reason: str) -> tuple[bool, planner.Node | None, str]:
        """Return (True, new plan, reason) from the knowledge base, or (False, ...)."""
        if self.knowledge is None or self.solver is None:
            return False, None, reason
        if self.replans >= self.max_replans:
            self.trace.emit("replan", self.world.time, reason=reason, given_up=True)
            return False, None, f"{reason} (gave up after {self.replans} replans)"
        self.replans += 1
        self.trace.emit("replan", self.world.time, reason=reason, number=self.replans)
        try:
            plan = self.solver(self.knowledge.domain, self.knowledge.problem_text())
            self.check(plan)
        except (SetupError, KnowledgeError) as error:
            self.trace.emit("replan", self.world.time, reason=str(error), given_up=True)
            return False, None, f"{reason}; replanning failed: {error}"
        self.trace.emit("plan", self.world.time, purpose="replan", plan=plan_text(plan))
        return True, plan, reason

    def walk(self, plan: planner.Plan, knowledge: KnowledgeBase | None = None) -> None:
        """Carry out ``plan`` (already checked) until its goal leaf.

        Args:
            plan: The plan.
            knowledge: Monitor preconditions against it and record effects and
                observations in it (None for sub-plans outside the problem).

        Raises:
            StepFailure: If a skill fails or an observation has no branch.
            PlanFailed: At the plan's ``(:fail)`` leaf.
            ResolutionError: If a symbol cannot be anchored.
        """
        node = plan
        observed: list[tuple[str, bool]] = []  # on the way, for a (:fail) leaf
        while node is not None:
            if isinstance(node, planner.FailNode):
                raise PlanFailed(fail_leaf_reason(observed))
            name, args = split_atom(node.action)
            if knowledge is not None:
                unmet = knowledge.check(node.action)
                if unmet is not None:
                    raise StepFailure(unmet)
            binding = self.binding(name)
            skill = self.skills[binding.skill]
            skill_args = binding.skill_args(args)
            needed = skill.anchored(skill_args)
            anchors = self._anchors(skill, skill_args, needed)
            observes = node.observes if isinstance(node, planner.SenseNode) else ()
            call = SkillCall(name, skill_args, anchors, observes)
            self.trace.emit(
                "step",
                self.world.time,
                action=node.action,
                anchors={s: a.position for s, a in anchors.items()},
                roles=dict(needed),
            )
            started = self.world.time
            try:
                result = skill.run(self.context(skill), call)
                if not result.success and self._skipped(anchors):
                    call = self._recover(node.action, call, result.message)
                    result = skill.run(self.context(skill), call)
            except SkillError as error:
                raise StepFailure(f"{node.action}: {error}") from None
            self.steps += 1
            self.trace.emit(
                "skill",
                self.world.time,
                action=node.action,
                success=result.success,
                message=result.message,
                observations=dict(result.observations),
            )
            if result.moved:
                self._robot_moved(since=started if result.pushed else None)
            for symbol in result.manipulated:
                self._notify(Occurrence(Event.OBJECT_MANIPULATED, symbol))
            if result.replaced:
                # The images show the old object: none of them is current now.
                self.resolver.forget_images()
            for symbol in result.replaced:
                self._notify(Occurrence(Event.OBJECT_REPLACED, symbol))
            if not result.success:
                raise StepFailure(f"{node.action} failed: {result.message}")
            if isinstance(node, planner.SenseNode):
                missing = [a for a in node.observes if a not in result.observations]
                if missing:
                    raise StepFailure(f"{node.action} did not observe {missing}")
                outcome = tuple(result.observations[a] for a in node.observes)
                self.observations.update(result.observations)
                if knowledge is not None:
                    knowledge.apply(node.action)  # its effects, then what it observed
                    try:
                        for atom, value in zip(node.observes, outcome, strict=True):
                            knowledge.observe(atom, value)
                    except KnowledgeError as error:
                        raise StepFailure(f"{node.action}: {error}") from None
                found, child = node.branch(outcome)
                observed.extend(zip(node.observes, outcome, strict=True))
                self.trace.emit(
                    "branch",
                    self.world.time,
                    action=node.action,
                    observed=dict(zip(node.observes, outcome, strict=True)),
                )
                if not found:
                    raise StepFailure(
                        f"{node.action}: observed {outcome}, for which the plan has "
                        "no branch"
                    )
                node = child
            else:
                if knowledge is not None:
                    knowledge.apply(node.action)
                node = node.next

    def _anchors(
        self, skill: Skill, args: tuple[str, ...], needed: tuple[tuple[str, str], ...]
    ) -> dict[str, anchoring.Anchor]:
        """Return the anchors a skill needs (``accuracy``: detecting only what falls short)."""
        if self.accuracy is None or skill.needs is None:
            return {symbol: self.anchor(symbol) for symbol, _ in needed}
        return self.accuracy.anchors(
            needed,
            skill.tolerance_of(args),
            lambda symbol: self.anchor(symbol, detect=True),
        )

    def _skipped(self, anchors: Mapping[str, anchoring.Anchor]) -> list[str]:
        """Return the symbols among ``anchors`` given without a head-camera image."""
        if self.accuracy is None:
            return []
        return sorted(s for s in anchors if s in self.accuracy.skipped)

    def _recover(self, action: str, call: SkillCall, message: str) -> SkillCall:
        """Detect what a failed skill was given without an image; the call to retry.

        The skipped acquisition proved needed: it is recorded (``recovery`` in the
        trace, :attr:`recoveries`), the objects are detected and the skill is
        run once more with their fresh anchors.
        """
        skipped = self._skipped(call.anchors)
        self.recoveries += 1
        self.trace.emit(
            "recovery", self.world.time, action=action, skipped=skipped, reason=message
        )
        anchors = dict(call.anchors)
        for symbol in skipped:
            self.accuracy.skipped.discard(symbol)  # type: ignore[union-attr]
            anchors[symbol] = self.anchor(symbol, detect=True)
        return SkillCall(call.name, call.args, anchors, call.observes)

    def anchor(self, symbol: str, detect: bool = False) -> anchoring.Anchor:
        """Return the anchor of ``symbol``, disambiguating an ambiguous Find.

        A map symbol is anchored to its coordinates (a fixed, exact anchor that
        no percept ever updates).

        Raises:
            ResolutionError: If the symbol cannot be anchored.
        """
        if symbol in self.map_symbols:
            return map_anchor(symbol, self.map_symbols[symbol], self.world.time)
        try:
            if symbol in self.verifier.failed:  # not tried again on a replan
                raise ResolutionError(self.verifier.failed[symbol])
            result = self.resolver.resolve(symbol, detect)
            if isinstance(result, anchoring.Ambiguous):
                result = rule_out(self, symbol, result)  # spurious candidates
            if isinstance(result, anchoring.Ambiguous):
                result = disambiguate(self, symbol, result)
                self.verifier.verified.add(symbol)
            elif needs_verification(self, symbol, result):
                result = verify_partial(self, symbol, result)
        except ResolutionError:
            self._notify(Occurrence(Event.ACQUISITION_FAILED, symbol))
            raise
        self._notify(Occurrence(Event.ACQUISITION_SUCCEEDED, symbol))
        return result

    def describe_candidate(
        self, name: str, symbol: str, predicates: frozenset[str]
    ) -> None:
        """Add ``name``, a candidate of ``symbol`` described by ``predicates``."""
        self.table = self.table.with_symbol(
            name,
            anchoring.describe(predicates, object_type=self.table.types[symbol]),
        )
        self.resolver.table = self.table

    def _robot_moved(self, since: float | None = None) -> None:
        self.resolver.robot_moved()
        self._notify(Occurrence(Event.ROBOT_MOVED), since=since)

    def _notify(self, occurrence: Occurrence, since: float | None = None) -> None:
        anchored = list(self.resolver.manager.anchors)
        decisions = decide(occurrence, self.mode, anchored)
        self.trace.emit(
            "event",
            self.world.time,
            event=occurrence.event.value,
            symbol=occurrence.symbol,
            obsolete=[d.symbol for d in decisions if d.verdict is Verdict.OBSOLETE],
        )
        for decision in decisions:
            self.resolver.invalidate(decision.symbol, decision.reason, since)
            if decision.relations:
                self.resolver.manipulated(decision.symbol)
