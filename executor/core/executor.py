"""The step runner: walk a conditional plan, anchoring every symbol before use.

Before each action the executor resolves its symbol arguments to anchors (Find the
first time, the tracked anchor while it is current, Reacquire once it is obsolete)
and hands what the resolver found to the grounding phases it was built with (a
partial match verified, an ambiguity told apart; :mod:`executor.core.phases`).
It runs the skill bound to the action, reports what happened to the
context-aware module and applies its decisions. A sensing action's truth values
pick the branch. At the plan's goal leaf the final phases check what the plan
assumed; a failure makes it plan again from its knowledge base.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from functools import partial

import anchoring
import planner
from executor.context import Event, Occurrence, Verdict, decide
from executor.core.config import ExecutorConfig
from executor.core.freshness import Freshness
from executor.core.outcome import (
    GoalContradicted,
    Outcome,
    PlanFailed,
    Status,
    StepFailure,
)
from executor.core.phases import Phases, RunPort, Step
from executor.core.plan_check import check_plan
from executor.core.state import RunState
from executor.errors import SetupError
from executor.knowledge import KnowledgeBase, KnowledgeError
from executor.plans import fail_leaf_reason, plan_text
from executor.port import WorldPort
from executor.resolution import AnchorConflict, IdentityLost, ResolutionError
from executor.resolution.accuracy import AccuracyAcquisition
from executor.resolution.resolver import Resolver
from executor.skills.binding import split_atom
from executor.skills.contract import (
    Skill,
    SkillCall,
    SkillContext,
    SkillError,
    SkillResult,
)
from executor.symbols import SymbolTable, map_anchor
from executor.trace import Trace


class Executor:
    """Carries out conditional plans in one world.

    Args:
        world: The world port.
        table: Groundings and descriptions of the symbols.
        config: Skills, action table, mode, priors, planner and anchoring
            parameters (:class:`~executor.core.config.ExecutorConfig`; None for
            the defaults).
        knowledge: The knowledge base of the plan's problem: preconditions are
            monitored against it and replans are stated from it. None runs the
            plan unmonitored.
        trace: Where every step and operation is recorded.
        phases: The verification phases (see :mod:`executor.core.phases`;
            :data:`executor.verification.PHASES` composes the default ones).
            None runs none: a partial match is taken as it is and an ambiguity
            fails the resolution.
    """

    def __init__(
        self,
        world: WorldPort,
        table: SymbolTable,
        config: ExecutorConfig | None = None,
        *,
        knowledge: KnowledgeBase | None = None,
        trace: Trace | None = None,
        phases: Phases | None = None,
    ) -> None:
        self.config = config or ExecutorConfig()
        self.knowledge = knowledge
        self.trace = trace or Trace()
        self.phases = phases or Phases()
        self.state = RunState()
        #: The age of identities (:mod:`executor.core.freshness`); the world
        #: port is watched for it (what each image showed, each move or wait).
        self.freshness = Freshness(
            self.state,
            self.trace,
            self.config.skills,
            self.config.map_symbols,
            lambda: self.resolver,
        )
        self.world: WorldPort = self.freshness.watch(world)
        self.resolver = Resolver(
            self.world,
            table,
            self.config.mode,
            self.trace,
            self.config.expected,
            config=self.config.anchoring_config,
            on_moved=self._robot_moved,
            place_unsure=self.freshness.unseen.place_unsure_since,
        )
        odometry = self.config.anchoring_config.odometry
        self.accuracy = (
            AccuracyAcquisition(self.resolver, odometry)
            if self.config.mode == "accuracy"
            else None
        )

    def check(
        self, plan: planner.Node | None, skills: Mapping[str, Skill] | None = None
    ) -> None:
        """Check that every action has a skill and every symbol a description.

        Args:
            plan: The plan.
            skills: The skills it would run with (default: the configured ones).

        Raises:
            SetupError: Naming every action without a skill at once, or the
                first action whose skill takes other arguments, or the first
                object that cannot be anchored.
        """
        skills = self.config.skills if skills is None else skills
        check_plan(plan, self.config, skills, self.resolver.table)

    def context(self, skill: Skill) -> SkillContext:
        """Return what ``skill`` sees of this run (never the executor itself)."""
        relative = self.resolver.relative
        return SkillContext(
            world=self.world,
            trace=self.trace,
            table=self.resolver.table,
            skill_config=self.config.skill_config,
            held=self.state.held,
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
                    port = self._port(self.config.skills)
                    for phase in self.phases.final:
                        phase(port, self.knowledge)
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
        report = self.phases.report
        goal = (
            ()
            if report is None
            else report(self._port(self.config.skills), self.knowledge)
        )
        verification = self.state.verification
        return Outcome(
            status,
            self.state.steps - verification.steps,
            reason,
            dict(self.state.observations),
            self.state.replans,
            goal,
            verification.costs(),
        )

    def _replan(self, reason: str) -> tuple[bool, planner.Node | None, str]:
        """Return (True, new plan, reason) from the knowledge base, or (False, ...).

        A symbol whose verification failed is found anew for the new plan
        (:meth:`Freshness.forget`): its candidates claim no place any more, and
        its Find, candidates and readings start again from fresh images, from
        where the robot stands now (a nose that read nothing it could judge
        from one stand-off may from another).
        """
        solver = self.config.solver
        if self.knowledge is None or solver is None:
            return False, None, reason
        if self.state.replans >= self.config.max_replans:
            self.trace.emit("replan", self.world.time, reason=reason, given_up=True)
            return False, None, f"{reason} (gave up after {self.state.replans} replans)"
        number = self.state.replan()
        self.trace.emit("replan", self.world.time, reason=reason, number=number)
        for symbol in list(self.state.verification.failed):
            self.freshness.forget(symbol, self.world.time, "its verification failed")
        try:
            plan = solver(self.knowledge.domain, self.knowledge.problem_text())
            self.check(plan)
        except (SetupError, KnowledgeError) as error:
            self.trace.emit("replan", self.world.time, reason=str(error), given_up=True)
            return False, None, f"{reason}; replanning failed: {error}"
        self.trace.emit("plan", self.world.time, purpose="replan", plan=plan_text(plan))
        return True, plan, reason

    def walk(
        self,
        plan: planner.Plan,
        knowledge: KnowledgeBase | None = None,
        skills: Mapping[str, Skill] | None = None,
        planned: bool = True,
    ) -> None:
        """Carry out ``plan`` (already checked) until its goal leaf.

        Args:
            plan: The plan.
            knowledge: Monitor preconditions against it and record effects and
                observations in it (None for sub-plans outside the problem).
            skills: The skills to run (default: the configured ones); a symbol
                anchored on the way goes through the grounding phases with them.
            planned: The run's own plan; False for a verification phase's
                sub-plan (:attr:`SkillCall.planned`).

        Raises:
            StepFailure: If a skill fails or an observation has no branch.
            PlanFailed: At the plan's ``(:fail)`` leaf.
            ResolutionError: If a symbol cannot be anchored.
        """
        skills = self.config.skills if skills is None else skills
        node = plan
        observed: list[tuple[str, bool]] = []  # on the way, for a (:fail) leaf
        while node is not None:
            if isinstance(node, planner.FailNode):
                raise PlanFailed(fail_leaf_reason(observed))
            result = self._step(node, knowledge, skills, planned)
            if isinstance(node, planner.SenseNode):
                node = self._branch(node, result, knowledge, observed)
            else:
                if knowledge is not None:
                    knowledge.apply(node.action)
                node = node.next

    def _step(
        self,
        node: planner.Node,
        knowledge: KnowledgeBase | None,
        skills: Mapping[str, Skill],
        planned: bool = True,
    ) -> SkillResult:
        """Run the skill of one plan node on its anchored arguments; its result.

        Raises:
            StepFailure: If a precondition is unmet or the skill failed.
            ResolutionError: If a symbol cannot be anchored.
            GoalContradicted: If a phase before the step finds a goal atom false.
        """
        name, args = split_atom(node.action)
        if knowledge is not None:
            unmet = knowledge.check(node.action)
            if unmet is not None:
                raise StepFailure(unmet)
        binding = self.config.binding(name)
        skill = skills[binding.skill]
        skill_args = binding.skill_args(args)
        if knowledge is not None and self.phases.before:
            port = self._port(skills)
            for phase in self.phases.before:
                phase(port, knowledge, Step(node, skill, skill_args))
        needed = skill.anchored(skill_args)
        anchors = self._anchors(skill, skill_args, needed, skills)
        if skill.commits:
            anchors = self._recheck(skill, skill_args, needed, skills, anchors)
        observes = node.observes if isinstance(node, planner.SenseNode) else ()
        call = SkillCall(name, skill_args, anchors, observes, planned)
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
                call = self._recover(node.action, call, result.message, skills)
                result = skill.run(self.context(skill), call)
        except SkillError as error:
            raise StepFailure(f"{node.action}: {error}") from None
        self.state.step()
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
        if result.replaced or result.manipulated:
            # The images show the old object, or an object where it was before
            # the skill moved it (a box now in the gripper): none is current.
            self.resolver.forget_images()
        for symbol in result.replaced:
            self._notify(Occurrence(Event.OBJECT_REPLACED, symbol))
        if not result.success:
            if skill.commits:
                self.freshness.not_there(anchors, self.world.time, result.message)
            raise StepFailure(f"{node.action} failed: {result.message}")
        return result

    def _recheck(
        self,
        skill: Skill,
        args: tuple[str, ...],
        needed: tuple[tuple[str, str], ...],
        skills: Mapping[str, Skill],
        anchors: dict[str, anchoring.Anchor],
    ) -> dict[str, anchoring.Anchor]:
        """Return the anchors a committing skill acts on, re-established if need be.

        A target whose identity may have changed since it was sensed (it and a
        look-alike out of sight together), or that a committing skill found not
        there and no fresh image has shown since, is found anew: Find and the
        grounding phases run as they did the first time.
        """
        lost = {
            s: why
            for s, a in anchors.items()
            if (why := self.freshness.lost(s, a)) is not None
        }
        if not lost:
            return anchors
        for symbol, why in lost.items():
            self.freshness.forget(symbol, self.world.time, why)
        return self._anchors(skill, args, needed, skills)

    def _branch(
        self,
        node: planner.SenseNode,
        result: SkillResult,
        knowledge: KnowledgeBase | None,
        observed: list[tuple[str, bool]],
    ) -> planner.Plan:
        """Record a sensing step's observations; the child of the branch they pick.

        Raises:
            StepFailure: If an atom was not observed, the knowledge base refuses
                an observation, or the plan has no branch for them.
        """
        missing = [a for a in node.observes if a not in result.observations]
        if missing:
            raise StepFailure(f"{node.action} did not observe {missing}")
        outcome = tuple(result.observations[a] for a in node.observes)
        self.state.observations.update(result.observations)
        for atom in result.observations:
            self.state.observed_at[atom] = self.world.time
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
                f"{node.action}: observed {outcome}, for which the plan has no branch"
            )
        return child

    def _anchors(
        self,
        skill: Skill,
        args: tuple[str, ...],
        needed: tuple[tuple[str, str], ...],
        skills: Mapping[str, Skill],
    ) -> dict[str, anchoring.Anchor]:
        """Return the anchors a skill needs (``accuracy``: detecting only what falls short)."""
        if self.accuracy is None or skill.needs is None:
            return {symbol: self.anchor(symbol, skills=skills) for symbol, _ in needed}
        return self.accuracy.anchors(
            needed,
            skill.tolerance_of(args),
            lambda symbol: self.anchor(symbol, detect=True, skills=skills),
        )

    def _skipped(self, anchors: Mapping[str, anchoring.Anchor]) -> list[str]:
        """Return the symbols among ``anchors`` given without a head-camera image."""
        if self.accuracy is None:
            return []
        return sorted(s for s in anchors if s in self.accuracy.skipped)

    def _recover(
        self, action: str, call: SkillCall, message: str, skills: Mapping[str, Skill]
    ) -> SkillCall:
        """Detect what a failed skill was given without an image; the call to retry.

        The skipped acquisition proved needed: it is recorded (``recovery`` in the
        trace, ``state.recoveries``), the objects are detected and the skill is
        run once more with their fresh anchors.
        """
        skipped = self._skipped(call.anchors)
        self.state.recover()
        self.trace.emit(
            "recovery", self.world.time, action=action, skipped=skipped, reason=message
        )
        anchors = dict(call.anchors)
        for symbol in skipped:
            self.accuracy.skipped.discard(symbol)  # type: ignore[union-attr]
            anchors[symbol] = self.anchor(symbol, detect=True, skills=skills)
        return replace(call, anchors=anchors)

    def anchor(
        self,
        symbol: str,
        detect: bool = False,
        skills: Mapping[str, Skill] | None = None,
    ) -> anchoring.Anchor:
        """Return the anchor of ``symbol``, through the grounding phases.

        A map symbol is anchored to its coordinates (a fixed, exact anchor that
        no percept ever updates). A symbol whose verification failed is not
        tried again until a replan, which finds it anew.

        Args:
            symbol: The symbol.
            detect: Acquire even if the relations could re-anchor it.
            skills: The skills of the walk it is anchored in (the phases sense
                and move with them).

        Raises:
            ResolutionError: If the symbol cannot be anchored.
        """
        map_symbols = self.config.map_symbols
        if symbol in map_symbols:
            return map_anchor(symbol, map_symbols[symbol], self.world.time)
        try:
            failed = self.state.verification.failed
            if symbol in failed:  # not tried again before a replan
                raise ResolutionError(failed[symbol])
            try:
                found: anchoring.Anchor | anchoring.Ambiguous = self.resolver.resolve(
                    symbol, detect
                )
            except IdentityLost as lost:
                self.freshness.forget(lost.symbol, self.world.time, str(lost))
                found = self.resolver.resolve(symbol, detect)
            except AnchorConflict as conflict:
                self._reground(conflict.claimant, str(conflict))
                raise
            port = self._port(self.config.skills if skills is None else skills)
            verified, began = (
                symbol in self.state.verification.verified,
                self.world.time,
            )
            for phase in self.phases.grounding:
                found = phase(port, symbol, found)
            if not verified and symbol in self.state.verification.verified:
                self.freshness.identified(symbol, began)
            if isinstance(found, anchoring.Ambiguous):
                raise ResolutionError(
                    f"{symbol} is ambiguous ({len(found.candidates)} candidates) and "
                    "no phase tells them apart"
                )
        except ResolutionError:
            self._notify(Occurrence(Event.ACQUISITION_FAILED, symbol))
            raise
        self._notify(Occurrence(Event.ACQUISITION_SUCCEEDED, symbol))
        return found

    def _reground(self, claimant: str, why: str) -> None:
        """Find ``claimant`` anew, once: its anchor may hold another symbol's object.

        What was sensed through that anchor may be of the other object (a
        label read on it): the atoms observed of ``claimant`` are unknown again
        in the knowledge base and the run's observations, and its anchor claims
        no place, so that the replan senses them again and the other symbol's
        Find may take the percept the anchor held.
        """
        if claimant in self.state.verification.regrounded:
            return
        self.state.verification.regrounded.add(claimant)
        for atom in [
            a for a in self.state.observations if split_atom(a)[1] == (claimant,)
        ]:
            if self.knowledge is not None:
                try:
                    self.knowledge.forget(atom)
                except KnowledgeError:
                    pass  # an atom of a verification, not of the problem
        self.freshness.forget(claimant, self.world.time, why)
        self.resolver.release(claimant)

    def _port(self, skills: Mapping[str, Skill]) -> RunPort:
        """Return the phases' port onto this run, walking with ``skills``."""
        return RunPort(
            self.world,
            self.trace,
            self.resolver,
            self.state,
            self.freshness.unseen,
            self.config,
            skills,
            partial(self.walk, planned=False),
            self.check,
            self._robot_moved,
            sensing_actions=() if self.knowledge is None else self.knowledge.sensing,
        )

    def _robot_moved(self, since: float | None = None) -> None:
        self.resolver.robot_moved()
        self._notify(Occurrence(Event.ROBOT_MOVED), since=since)

    def _notify(self, occurrence: Occurrence, since: float | None = None) -> None:
        anchored = list(self.resolver.manager.anchors)
        decisions = decide(occurrence, self.config.mode, anchored)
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
                self.resolver.finder.moved.add(decision.symbol)  # its place is stale
