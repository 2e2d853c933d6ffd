"""What a skill is and sees: the contract between the executor and a skill.

A skill receives the resolved anchors of its arguments (:class:`SkillCall`) and a
narrow context (:class:`SkillContext`: the port, the trace, the symbols, a few
services; never the executor), and returns a :class:`SkillResult`; a sensing
skill also returns the truth value of every atom the plan's sensing node
observes. :class:`Skill` registers it with what it senses, its arity and the
objects it needs anchored (:class:`Needs`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import anchoring
import worlds
from executor.port import WorldPort
from executor.resolution.camera import Acquisition
from executor.symbols import SymbolTable
from executor.trace import Trace


class SkillError(ValueError):
    """A skill called with arguments it cannot use (a setup error, not a failure)."""


@dataclass(frozen=True, slots=True)
class SkillConfig:
    """Parameters of the default skills.

    Attributes:
        standoff: Object type -> distance (m) at which ``gonear`` stops in front of
            the object; ``default_standoff`` for other types.
        default_standoff: Stand-off for types not listed.
        label_side: Object type -> the map point (x, y) the face an object of
            that type carries its label on turns toward. A reading that shows
            no label on a face is the label's absence only on that face
            (:func:`executor.skills.label_face.face_unread`).
        grasp_tolerance: How far (m) from an object's axis the gripper may
            close and still hold it: the arm's (``worlds.ArmConfig.tolerance``).
            ``grasp`` looks again with the hand camera until its estimate lies
            within it (:func:`executor.skills.hand_camera.centred`); None: it
            closes on its first look.
    """

    standoff: Mapping[str, float] = field(default_factory=dict)
    default_standoff: float = 1.0
    label_side: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    grasp_tolerance: float | None = None

    def __post_init__(self) -> None:
        tolerance = self.grasp_tolerance
        if tolerance is not None and not (math.isfinite(tolerance) and tolerance > 0):
            raise ValueError(f"grasp tolerance must be > 0, got {tolerance}")
        for name, value in {
            **self.standoff,
            "<default>": self.default_standoff,
        }.items():
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"stand-off for {name} must be > 0, got {value}")
        object.__setattr__(self, "standoff", MappingProxyType(dict(self.standoff)))
        sides = {}
        for name, point in self.label_side.items():
            x, y = (float(v) for v in point)
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ValueError(f"label side of {name} must be finite, got {point}")
            sides[name] = (x, y)
        object.__setattr__(self, "label_side", MappingProxyType(sides))

    def standoff_for(self, object_type: str) -> float:
        """Return the stand-off distance for ``object_type``."""
        return self.standoff.get(object_type, self.default_standoff)

    def label_side_of(self, object_type: str) -> tuple[float, float] | None:
        """Return the point the label face of ``object_type`` turns toward, or None."""
        return self.label_side.get(object_type)


@dataclass(frozen=True, slots=True)
class SkillCall:
    """One plan action to carry out.

    Attributes:
        name: The action's name (``"gonear"``).
        args: Its symbol arguments.
        anchors: The anchor resolved for each argument; its position is in the
            robot's believed world frame (``Grasp``, ``Place`` and
            ``HandCameraRequest`` take robot-frame points:
            :func:`executor.percepts.to_robot_frame` converts).
        observes: For a sensing action, the atoms whose values it must return.
        planned: A step of the run's plan; False for a step of a sub-plan a
            verification phase walks (the goal check's reading, a
            disambiguation's smell), which looks again its own way.
    """

    name: str
    args: tuple[str, ...]
    anchors: Mapping[str, anchoring.Anchor]
    observes: tuple[str, ...] = ()
    planned: bool = True


@dataclass(frozen=True, slots=True)
class SkillResult:
    """What a skill did.

    Attributes:
        success: Whether it did what it was asked.
        message: Why not, or a note.
        observations: Atom -> truth value, for sensing skills.
        degrees: Atom -> the degree the reading gave it, for sensing skills
            whose grounding can say: a learned grounding's undecided readings
            (no truth value) too; NaN where the reading is no evidence (novel,
            or nothing to sense there).
        nothing: The reading says there is nothing to sense there (a learned
            smell's clean air), so no object with the attribute is there.
        moved: The robot's base moved.
        pushed: Someone else moved it (the user's push): the anchors are obsolete
            from the move's start, so Reacquire predicts over the whole move. A move
            of the robot's own (``gonear``) makes them obsolete at its end: the
            objects stood still, only the robot's odometry moved.
        manipulated: Symbols of objects the skill moved.
        replaced: Symbols whose object was swapped for another one (unseen).
        at: Where the sensor stood when it took the reading (believed world
            frame, x and y), for sensing skills whose sensor reads what is
            around it (the nose): what was sensed is the object there, not
            where the symbol's anchor may place it. None: not said.
    """

    success: bool
    message: str = ""
    observations: Mapping[str, bool] = field(default_factory=dict)
    degrees: Mapping[str, float] = field(default_factory=dict)
    nothing: bool = False
    moved: bool = False
    pushed: bool = False
    manipulated: tuple[str, ...] = ()
    replaced: tuple[str, ...] = ()
    at: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if not self.success and not self.message:
            raise ValueError("a failed skill must say why")
        if self.at is not None and not all(math.isfinite(v) for v in self.at):
            raise ValueError(f"the place of a reading must be finite, got {self.at}")
        object.__setattr__(
            self, "observations", MappingProxyType(dict(self.observations))
        )
        object.__setattr__(self, "degrees", MappingProxyType(dict(self.degrees)))


@dataclass(frozen=True, slots=True)
class SkillContext:
    """What a skill sees: the port, the trace, the symbols and narrow services.

    Never the executor or its resolver: a skill gets the anchors it declared in
    its :class:`SkillCall` and, through this context, only what is listed here.

    Attributes:
        world: The world port.
        trace: The run's trace.
        table: Groundings, descriptions and types of the symbols.
        skill_config: Parameters of the default skills.
        held: Symbol -> robot-frame point (:data:`worlds.RobotPoint`) where each
            object in the hand was taken (kept over the run; a grasp adds to
            it, a release removes from it).
        current_percept: Symbol -> its percept in the current head-camera image
            (a new image is taken, and the anchor tracked, if the last is
            stale), or None.
        relations: The relation net (``relative`` mode), or None.
        image: Category -> one new head-camera image (see ``Resolver.image``),
            only for a skill declared ``Skill(tracks=True)``: one that updates
            its anchor itself, frame by frame; None for the others.
        manager: The anchoring manager, only for such a skill; None otherwise.
    """

    world: WorldPort
    trace: Trace
    table: SymbolTable
    skill_config: SkillConfig
    held: dict[str, worlds.RobotPoint]
    current_percept: Callable[[str], anchoring.Percept | None]
    relations: anchoring.RelationNet | None = None
    image: Callable[[str], Acquisition] | None = None
    manager: anchoring.Anchoring | None = None


SkillFn = Callable[[SkillContext, SkillCall], SkillResult]


#: The role of an object a skill needs anchored.
TARGET = "target"
OBSTACLE = "obstacle"


@dataclass(frozen=True, slots=True)
class Needs:
    """The objects a skill needs anchored before it runs, by role (plain data).

    An entry is a symbol (a constant of the domain, ``"cart"``) or the position
    of one of the action's arguments (``0`` for the first). Targets are what the
    skill acts on; obstacles are what it must avoid. The executor resolves the
    targets first: after a robot move, ``relative`` mode then acquires a target
    directly and re-anchors an obstacle related to it without a new image.

    Attributes:
        targets: Objects acted on.
        obstacles: Objects to keep clear of.
        tolerances: ``(entry, ε)``: the accuracy (m, per planar axis) the skill
            needs of that object, from its own tolerance (``--mode accuracy``
            acquires by vision only when the anchor's predicted accuracy falls
            short of it); empty when the skill states none.

    Raises:
        ValueError: If an entry is empty or negative, or named twice, or a
            tolerance is not positive or names no entry.

    >>> Needs(targets=("cart",), obstacles=("holder",)).resolve(("book1",))
    (('cart', 'target'), ('holder', 'obstacle'))
    >>> Needs(targets=(0,)).resolve(("book1",))
    (('book1', 'target'),)
    """

    targets: tuple[str | int, ...] = ()
    obstacles: tuple[str | int, ...] = ()
    tolerances: tuple[tuple[str | int, float], ...] = ()

    def __post_init__(self) -> None:
        entries = (*self.targets, *self.obstacles)
        for entry in entries:
            bad_int = isinstance(entry, int) and (isinstance(entry, bool) or entry < 0)
            if bad_int or (isinstance(entry, str) and not entry):
                raise ValueError(f"bad needs entry {entry!r}")
        if len(set(entries)) != len(entries):
            raise ValueError(f"an object is named twice in {entries}")
        for entry, eps in self.tolerances:
            if entry not in entries or not (float(eps) > 0.0):
                raise ValueError(f"bad tolerance {eps!r} of {entry!r} in {entries}")

    @property
    def stated(self) -> bool:
        """Return whether every object needed has a tolerance (none needed: True)."""
        named = {entry for entry, _ in self.tolerances}
        return all(e in named for e in (*self.targets, *self.obstacles))

    def tolerance_of(self, args: tuple[str, ...]) -> dict[str, float]:
        """Return symbol -> the accuracy ε (m) the skill needs of it on ``args``.

        >>> Needs(targets=(0,), tolerances=((0, 0.1),)).tolerance_of(("b1",))
        {'b1': 0.1}
        """
        return {
            args[e] if isinstance(e, int) else e: float(eps)
            for e, eps in self.tolerances
        }

    def resolve(self, args: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
        """Return ``(symbol, role)`` pairs for an action's arguments, targets first.

        Raises:
            SkillError: If a position is beyond the arguments.
        """
        out: list[tuple[str, str]] = []
        for role, entries in ((TARGET, self.targets), (OBSTACLE, self.obstacles)):
            for entry in entries:
                if isinstance(entry, int):
                    if entry >= len(args):
                        raise SkillError(
                            f"needs argument {entry} but the action has {len(args)}"
                        )
                    entry = args[entry]
                if all(entry != s for s, _ in out):
                    out.append((entry, role))
        return tuple(out)


@dataclass(frozen=True, slots=True)
class Skill:
    """A registered skill.

    Attributes:
        run: The function that carries the action out.
        senses: Percept attributes the skill measures (so the executor knows which
            sensing skill can observe a predicate grounded on that attribute).
        arity: Number of arguments it takes; None takes any number.
        needs: Which arguments (and constants) are anchored symbols, as target
            or obstacle; ``None`` means every argument is a target (the default
            skills).
        tracks: The skill updates its anchors itself, image by image (traffic's
            ``follow``): its context also holds the anchoring manager and a way
            to take images.
        tolerances: The accuracy the skill needs now, when it depends on the
            skill's state (arguments -> symbol -> ε, m): e.g. only the first book
            put on a shelf is placed from the shelf's anchor. None: the fixed
            ``needs.tolerances``.
        holds: Positions of the arguments whose objects the skill takes into
            the hand (``grasp``: ``(0,)``). Held, an object may not be sensed as
            before (the head camera does not see a box's front in the gripper),
            so the goal atoms about it are checked before such a step when the
            plan goes on to its goal without sensing.
        commits: The skill acts on its targets' identity (a grasp takes *this*
            cup): before it runs, an identity that may have changed unseen since
            it was sensed is established again, and after it failed its targets
            are looked for anew (never the same call repeated blindly).
    """

    run: SkillFn
    senses: frozenset[str] = frozenset()
    arity: int | None = 1
    needs: Needs | None = None
    tracks: bool = False
    tolerances: Callable[[tuple[str, ...]], Mapping[str, float]] | None = None
    holds: tuple[int, ...] = ()
    commits: bool = False

    def __post_init__(self) -> None:
        if not callable(self.run):
            raise TypeError("a skill needs a callable run")
        if self.arity is not None and self.arity < 0:
            raise ValueError(f"arity must be >= 0, got {self.arity}")
        object.__setattr__(self, "senses", frozenset(self.senses))
        holds = tuple(self.holds)
        for position in holds:
            if isinstance(position, bool) or not isinstance(position, int):
                raise ValueError(f"holds names argument positions, got {position!r}")
            if position < 0 or (self.arity is not None and position >= self.arity):
                raise ValueError(
                    f"holds position {position} is not an argument of a skill of "
                    f"arity {self.arity}"
                )
        object.__setattr__(self, "holds", holds)

    def held(self, args: tuple[str, ...]) -> tuple[str, ...]:
        """Return the symbols among ``args`` whose objects the skill takes in hand.

        >>> Skill(lambda ctx, call: None, arity=2, holds=(1,)).held(("me", "box"))
        ('box',)
        """
        return tuple(args[i] for i in self.holds if i < len(args))

    def tolerance_of(self, args: tuple[str, ...]) -> dict[str, float]:
        """Return symbol -> the accuracy ε (m) the skill needs of it now on ``args``.

        Raises:
            SkillError: If a state-dependent tolerance names an object the skill
                does not need, or is not positive.
        """
        fixed = {} if self.needs is None else self.needs.tolerance_of(args)
        if self.tolerances is None:
            return fixed
        now = {symbol: float(eps) for symbol, eps in self.tolerances(args).items()}
        for symbol, eps in now.items():
            if symbol not in fixed or not eps > 0.0:
                raise SkillError(f"bad tolerance {eps!r} of {symbol!r} on {args}")
        return {**fixed, **now}

    def anchored(self, args: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
        """Return the ``(symbol, role)`` pairs to resolve before running on ``args``."""
        if self.needs is None:
            return tuple((symbol, TARGET) for symbol in dict.fromkeys(args))
        return self.needs.resolve(args)


@dataclass(frozen=True, slots=True)
class SkillSet:
    """The skills of one run, and what they add to its report.

    Attributes:
        skills: Action name -> skill.
        report: Returns extra keys for the run's JSON report (after the run).
    """

    skills: Mapping[str, Skill]
    report: Callable[[], dict[str, Any]] = dict
