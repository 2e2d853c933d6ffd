"""The port a verification phase sees, and the phases a run is composed of.

A phase (verifying a partial match, telling candidates apart, ruling out
spurious percepts, checking the goal, measuring the last approach) gets a
:class:`PhasePort`, as a skill gets a :class:`~executor.skills.SkillContext`:
what the run knows and a few services (walk a sub-plan, with other skills if it
asks; anchor through the resolver; move the robot; trace), never the executor
that runs it. The executor is handed its :class:`Phases` when it is built and
calls them at their points of a run:

* ``grounding``: in order, on what the resolver found for a symbol (an anchor or
  an ambiguity) before any action uses it; each returns what it leaves (an
  anchor, an ambiguity, or the same thing untouched);
* ``before``: in order, before a step of the plan (not of a sub-plan), with
  the knowledge base and the :class:`Step` about to run (its arguments not yet
  anchored): the goal atoms an object taken into the hand would hide are
  checked there;
* ``final``: in order, once a plan reached its goal leaf, with the knowledge
  base (a contradiction raises :class:`~executor.core.outcome.GoalContradicted`);
* ``report``: how each goal atom is known, for the outcome.

:class:`RunPort` is the port the executor builds for each call: the run's parts
a phase may use and the executor's walk, check and move, with the skills of the
walk the phase is called in.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import anchoring
import planner
import worlds
from executor.core.config import ExecutorConfig, Solver
from executor.core.outcome import GoalAtom
from executor.core.state import RunState
from executor.knowledge import KnowledgeBase
from executor.port import WorldPort
from executor.resolution.resolver import Resolver
from executor.resolution.unseen import Unseen
from executor.sensing import SensingAction
from executor.skills.binding import Binding
from executor.skills.contract import Skill, SkillConfig
from executor.symbols import SymbolTable
from executor.trace import Trace


class PhasePort(Protocol):
    """What a verification phase sees of the run it is in."""

    @property
    def trace(self) -> Trace:
        """Return the run's trace."""

    @property
    def time(self) -> float:
        """Return the world time (s)."""

    def pose(self) -> worlds.Pose2D:
        """Return where the robot believes it is."""

    @property
    def table(self) -> SymbolTable:
        """Return the symbols of the run, the candidates described so far included."""

    @property
    def skills(self) -> Mapping[str, Skill]:
        """Return the skills the current walk runs with."""

    @property
    def skill_config(self) -> SkillConfig:
        """Return the parameters of the default skills."""

    @property
    def solver(self) -> Solver | None:
        """Return the planner of sub-problems (None: sub-planning is off)."""

    @property
    def resolver(self) -> Resolver:
        """Return the run's resolver: its anchors, images and place claims."""

    @property
    def state(self) -> RunState:
        """Return the run's state (observations, held objects, verification)."""

    @property
    def unseen(self) -> Unseen:
        """Return when each anchored object may have changed, unseen."""

    def binding(self, action: str) -> Binding:
        """Return how the action named ``action`` is carried out."""

    @property
    def sensing_actions(self) -> tuple[SensingAction, ...]:
        """Return the problem's sensing actions (none for a plan run on its own)."""

    def needs_description(self, symbol: str) -> bool:
        """Return whether ``symbol`` is anchored by perception (not a map symbol)."""

    def describe_candidate(
        self, name: str, symbol: str, predicates: frozenset[str]
    ) -> None:
        """Add ``name``, a candidate of ``symbol`` described by ``predicates``."""

    def check(self, plan: planner.Node | None) -> None:
        """Check that the current skills can carry ``plan`` out.

        Raises:
            SetupError: As :meth:`executor.core.executor.Executor.check`.
        """

    def walk(
        self, plan: planner.Plan, skills: Mapping[str, Skill] | None = None
    ) -> None:
        """Carry out a checked sub-plan, with ``skills`` in place of those named.

        Steps taken count among the run's; a symbol anchored on the way goes
        through the grounding phases with the same skills.

        Raises:
            StepFailure: If a skill fails or an observation has no branch.
            ResolutionError: If a symbol cannot be anchored.
        """

    def move(self, goal: worlds.Pose2D, **why: Any) -> None:
        """Drive the robot to ``goal``, trace why, and drop the old view.

        The ``verify`` record (``why``) is written once the robot stands there;
        then the images and anchors of the old view go.
        """


@dataclass(frozen=True, slots=True)
class Step:
    """A plan step about to run: its node, its skill and the skill's arguments.

    Attributes:
        node: The plan node (``node.next`` or its branches: what follows).
        skill: The skill bound to its action.
        args: The skill's arguments (the action table applied).
    """

    node: planner.ActionNode | planner.SenseNode
    skill: Skill
    args: tuple[str, ...]


#: What the resolver found for a symbol, and what a grounding phase leaves.
Found = anchoring.Anchor | anchoring.Ambiguous

#: A grounding phase: (port, symbol, what was found so far) -> what it leaves.
GroundingPhase = Callable[[PhasePort, str, Found], Found]

#: A phase before a plan step: (port, knowledge base, the step about to run).
BeforePhase = Callable[[PhasePort, KnowledgeBase, Step], None]

#: A final phase: (port, knowledge base) at the plan's goal leaf.
FinalPhase = Callable[[PhasePort, KnowledgeBase], None]

#: The goal report: (port, knowledge base or None) -> how each goal atom is known.
GoalReport = Callable[[PhasePort, "KnowledgeBase | None"], tuple[GoalAtom, ...]]


@dataclass(frozen=True, slots=True)
class Phases:
    """The verification phases of a run, called by the executor (see the module).

    Attributes:
        grounding: Applied in order to what the resolver found for a symbol.
        before: Run in order before each step of the plan.
        final: Run in order when a plan reaches its goal leaf.
        report: How each goal atom is known (None: the outcome reports none).
    """

    grounding: tuple[GroundingPhase, ...] = ()
    before: tuple[BeforePhase, ...] = ()
    final: tuple[FinalPhase, ...] = ()
    report: GoalReport | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "grounding", tuple(self.grounding))
        object.__setattr__(self, "before", tuple(self.before))
        object.__setattr__(self, "final", tuple(self.final))
        for phase in (*self.grounding, *self.before, *self.final):
            if not callable(phase):
                raise TypeError(f"a phase must be callable, got {phase!r}")


@dataclass(frozen=True, slots=True)
class RunPort:
    """The :class:`~executor.core.phases.PhasePort` of one run, for one walk's skills.

    Built by the executor for each phase call; it holds the run's parts a phase
    may use (the problem's sensing actions among them) and the executor's walk,
    check and move services, nothing else.
    """

    _world: WorldPort
    trace: Trace
    resolver: Resolver
    state: RunState
    unseen: Unseen
    _config: ExecutorConfig
    skills: Mapping[str, Skill]
    _walk: Callable[
        [planner.Plan, KnowledgeBase | None, Mapping[str, Skill] | None], None
    ]
    _check: Callable[[planner.Node | None, Mapping[str, Skill] | None], None]
    _moved: Callable[[], None]
    sensing_actions: tuple[SensingAction, ...] = ()

    @property
    def time(self) -> float:
        """Return the world time (s)."""
        return self._world.time

    def pose(self) -> worlds.Pose2D:
        """Return where the robot believes it is."""
        return self._world.pose_belief()

    @property
    def table(self) -> SymbolTable:
        """Return the symbols of the run, the candidates described so far included."""
        return self.resolver.table

    @property
    def skill_config(self) -> SkillConfig:
        """Return the parameters of the default skills."""
        return self._config.skill_config

    @property
    def solver(self) -> Solver | None:
        """Return the planner of sub-problems (None: sub-planning is off)."""
        return self._config.solver

    def binding(self, action: str) -> Binding:
        """Return how the action named ``action`` is carried out."""
        return self._config.binding(action)

    def needs_description(self, symbol: str) -> bool:
        """Return whether ``symbol`` is anchored by perception (not a map symbol)."""
        return self._config.needs_description(symbol)

    def describe_candidate(
        self, name: str, symbol: str, predicates: frozenset[str]
    ) -> None:
        """Add ``name``, a candidate of ``symbol`` described by ``predicates``."""
        object_type = self.resolver.table.types[symbol]
        self.resolver.describe(
            name, anchoring.describe(predicates, object_type=object_type)
        )

    def check(self, plan: planner.Node | None) -> None:
        """Check that the current skills can carry ``plan`` out."""
        self._check(plan, self.skills)

    def walk(
        self, plan: planner.Plan, skills: Mapping[str, Skill] | None = None
    ) -> None:
        """Carry out a checked sub-plan, with ``skills`` in place of those named."""
        self._walk(plan, None, {**self.skills, **(skills or {})})

    def move(self, goal: worlds.Pose2D, **why: Any) -> None:
        """Drive the robot to ``goal``, trace why, and drop the old view.

        The ``verify`` record (``why``) is written once the robot stands there;
        then the images and anchors of the old view go.
        """
        self._world.apply(worlds.MoveTo(goal))
        self.trace.emit("verify", self._world.time, **why)
        self._moved()
