"""Skills: what each plan action does in the world, registered explicitly by name.

A skill receives the resolved anchors of its arguments and returns a
:class:`SkillResult`; a sensing skill also returns the truth value of every atom the
plan's sensing node observes, computed by the predicate grounding on what the
sensor measured. :data:`SKILLS` is the default registry; a custom domain passes its
own mapping.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

import anchoring
import worlds
from executor.evidence import evidence_of
from executor.percepts import convert, to_robot_frame
from executor.port import WorldPort
from executor.resolve import Acquisition
from executor.symbols import SymbolTable
from executor.trace import Trace

#: Degree at or above which an observed fuzzy predicate counts as true.
TRUTH_THRESHOLD = 0.5

#: A stand-off pose this close to the robot's (m, rad) is already reached.
ALREADY_THERE_M = 0.03
ALREADY_THERE_RAD = math.radians(3.0)


class SkillError(ValueError):
    """A skill called with arguments it cannot use (a setup error, not a failure)."""


@dataclass(frozen=True, slots=True)
class SkillConfig:
    """Parameters of the default skills.

    Attributes:
        standoff: Object type -> distance (m) at which ``gonear`` stops in front of
            the object; ``default_standoff`` for other types.
        default_standoff: Stand-off for types not listed.
    """

    standoff: Mapping[str, float] = field(default_factory=dict)
    default_standoff: float = 1.0

    def __post_init__(self) -> None:
        for name, value in {
            **self.standoff,
            "<default>": self.default_standoff,
        }.items():
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"stand-off for {name} must be > 0, got {value}")
        object.__setattr__(self, "standoff", MappingProxyType(dict(self.standoff)))

    def standoff_for(self, object_type: str) -> float:
        """Return the stand-off distance for ``object_type``."""
        return self.standoff.get(object_type, self.default_standoff)


@dataclass(frozen=True, slots=True)
class SkillCall:
    """One plan action to carry out.

    Attributes:
        name: The action's name (``"gonear"``).
        args: Its symbol arguments.
        anchors: The anchor resolved for each argument.
        observes: For a sensing action, the atoms whose values it must return.
    """

    name: str
    args: tuple[str, ...]
    anchors: Mapping[str, anchoring.Anchor]
    observes: tuple[str, ...] = ()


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

    def __post_init__(self) -> None:
        if not self.success and not self.message:
            raise ValueError("a failed skill must say why")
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
        held: Symbol -> robot-frame point of each object in the hand (kept over
            the run; a grasp adds to it, a release removes from it).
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
    held: dict[str, tuple[float, float, float]]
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
    """

    run: SkillFn
    senses: frozenset[str] = frozenset()
    arity: int | None = 1
    needs: Needs | None = None
    tracks: bool = False
    tolerances: Callable[[tuple[str, ...]], Mapping[str, float]] | None = None

    def __post_init__(self) -> None:
        if not callable(self.run):
            raise TypeError("a skill needs a callable run")
        if self.arity is not None and self.arity < 0:
            raise ValueError(f"arity must be >= 0, got {self.arity}")
        object.__setattr__(self, "senses", frozenset(self.senses))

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
class Binding:
    """How a plan action is carried out: by which skill, with which arguments.

    A domain need not name its actions after the skills: ``(look-in ?r ?x)`` is
    ``Binding("observe", (1,))``, the ``observe`` skill on the action's second
    argument.

    Attributes:
        skill: Name of the skill in the skill table.
        args: Positions of the action's arguments passed to the skill, in order;
            None passes them all.

    Raises:
        ValueError: If the skill name is empty or a position is negative.

    >>> Binding("observe", (1,)).skill_args(("robot", "box2"))
    ('box2',)
    >>> Binding("gonear").skill_args(("box2",))
    ('box2',)
    """

    skill: str
    args: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if not self.skill:
            raise ValueError("a binding needs a skill name")
        if self.args is not None:
            object.__setattr__(self, "args", tuple(self.args))
            if any(isinstance(a, bool) or a < 0 for a in self.args):
                raise ValueError(f"argument positions must be >= 0, got {self.args}")

    def skill_args(self, args: tuple[str, ...]) -> tuple[str, ...]:
        """Return the skill's arguments from the action's.

        Raises:
            SkillError: If a position is beyond the action's arguments.
        """
        if self.args is None:
            return args
        if any(a >= len(args) for a in self.args):
            raise SkillError(
                f"the binding to {self.skill!r} uses argument positions {self.args} "
                f"but the action has {len(args)} argument(s)"
            )
        return tuple(args[a] for a in self.args)


def bindings(
    actions: Mapping[str, str | Binding | tuple[str, tuple[int, ...]]] | None,
) -> dict[str, Binding]:
    """Return action name -> :class:`Binding` from a table of a user's.

    An entry is a skill name (all the action's arguments), a ``(skill,
    positions)`` pair or a :class:`Binding`.

    Raises:
        ValueError: For an entry of another kind.

    >>> bindings({"look-in": ("observe", (1,)), "go": "gonear"})["look-in"]
    Binding(skill='observe', args=(1,))
    """
    out: dict[str, Binding] = {}
    for action, entry in (actions or {}).items():
        if isinstance(entry, Binding):
            out[action] = entry
        elif isinstance(entry, str):
            out[action] = Binding(entry)
        elif isinstance(entry, tuple) and len(entry) == 2:
            out[action] = Binding(entry[0], tuple(entry[1]))
        else:
            raise ValueError(
                f"action {action!r}: expected a skill name, (skill, positions) or "
                f"a Binding, got {entry!r}"
            )
    return out


def split_atom(atom: str) -> tuple[str, tuple[str, ...]]:
    """Return the predicate and arguments of an atom label.

    >>> split_atom("white-label b")
    ('white-label', ('b',))
    """
    name, *args = atom.split()
    return name, tuple(args)


def truth_of(atom: str, percept: anchoring.Percept, table: SymbolTable) -> bool | None:
    """Return the truth of a unary ``atom`` on a percept, or None if not known.

    None when the percept does not carry the attribute, or when the grounding
    declares the value unknown (a NaN degree: a learned model's novel reading).

    Raises:
        SkillError: If the atom is not unary.
    """
    predicate, args = split_atom(atom)
    if len(args) != 1:
        raise SkillError(f"cannot observe the non-unary atom {atom!r}")
    grounding = table.grounding.lookup(predicate, table.types.get(args[0]))
    value = percept.attributes.get(grounding.attribute)
    if value is None:
        return None
    degree = grounding.degree(value)
    if math.isnan(degree):
        return None  # a learned grounding that does not know this reading
    return degree >= TRUTH_THRESHOLD


def position_of(call: SkillCall, symbol: str) -> np.ndarray:
    """Return the position of ``symbol``'s anchor in the call, as floats.

    Raises:
        SkillError: If the anchor has no position (the step fails, the run
            replans; it is no crash).
    """
    anchor = call.anchors[symbol]
    if anchor.position is None:
        raise SkillError(f"the anchor of {symbol} has no position")
    return np.asarray(anchor.position, dtype=float)


def standoff_pose(
    robot: tuple[float, float], target: tuple[float, float], distance: float
) -> worlds.Pose2D:
    """Return the pose ``distance`` short of ``target`` on the line of sight, facing it.

    >>> p = standoff_pose((0.0, 0.0), (3.0, 0.0), 1.0)
    >>> round(p.x, 6), round(p.y, 6), round(p.yaw, 6)
    (2.0, 0.0, 0.0)
    """
    dx, dy = target[0] - robot[0], target[1] - robot[1]
    norm = math.hypot(dx, dy)
    u = (dx / norm, dy / norm) if norm > 1e-9 else (1.0, 0.0)
    # p = t - d û, heading û
    return worlds.Pose2D(
        target[0] - distance * u[0], target[1] - distance * u[1], math.atan2(u[1], u[0])
    )


def gonear(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Drive to a stand-off pose in front of the object (line of sight), facing it."""
    (symbol,) = call.args
    target = position_of(call, symbol)
    pose = ctx.world.pose_belief()
    standoff = ctx.skill_config.standoff_for(ctx.table.types[symbol])
    goal = standoff_pose(
        (pose.x, pose.y), (float(target[0]), float(target[1])), standoff
    )
    if (
        math.hypot(goal.x - pose.x, goal.y - pose.y) < ALREADY_THERE_M
        and abs(math.remainder(goal.yaw - pose.yaw, math.tau)) < ALREADY_THERE_RAD
    ):
        # Not moving keeps the anchors current (no new image is needed).
        return SkillResult(True, "already there")
    result = ctx.world.apply(worlds.MoveTo(goal))
    if not result.success:
        return SkillResult(False, result.message or "the base did not move")
    return SkillResult(True, f"stand-off {standoff:.2f} m", moved=True)


def observe(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Read the close-range feature (the label) of the object in the current image."""
    (symbol,) = call.args
    percept = ctx.current_percept(symbol)
    if percept is None:
        return SkillResult(False, f"{symbol} is not in the current image")
    return _observations(ctx, call, percept, "camera")


def smell(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Take one electronic-nose reading near the object."""
    readings = ctx.world.sense(worlds.NoseRequest())
    ctx.trace.emit(
        "acquisition",
        ctx.world.time,
        sensor="nose",
        percepts=1,
        reading=dict(readings[0].attributes),
    )
    pose = ctx.world.pose_belief()
    percept = convert(readings[0], pose, ctx.table.vectors)
    return _observations(ctx, call, percept, "nose")


def _observations(
    ctx: SkillContext, call: SkillCall, percept: anchoring.Percept, sensor: str
) -> SkillResult:
    values: dict[str, bool] = {}
    degrees: dict[str, float] = {}
    nothing = False
    for atom in call.observes:
        degrees[atom], empty = evidence_of(atom, percept, ctx.table)
        nothing = nothing or empty
    for atom in call.observes:
        truth = truth_of(atom, percept, ctx.table)
        if truth is None:
            why = "senses nothing there to measure" if nothing else "could not measure"
            return SkillResult(
                False, f"the {sensor} {why} {atom}", degrees=degrees, nothing=nothing
            )
        values[atom] = truth
    return SkillResult(True, observations=values, degrees=degrees)


def grasp(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Send the gripper to the object: hand-camera fine approach, then close."""
    (symbol,) = call.args
    pose = ctx.world.pose_belief()
    estimate = to_robot_frame(position_of(call, symbol), pose)
    category = ctx.table.types[symbol]
    try:
        seen = ctx.world.sense(
            worlds.HandCameraRequest(
                category, (float(estimate[0]), float(estimate[1]), float(estimate[2]))
            )
        )
    except ValueError as error:
        return SkillResult(False, f"fine approach impossible: {error}")
    ctx.trace.emit(
        "acquisition", ctx.world.time, sensor="hand_camera", percepts=len(seen)
    )
    description = ctx.table.description(symbol)
    best, best_d = None, math.inf
    for raw in seen:
        percept = convert(raw, pose, ctx.table.vectors)
        degree = anchoring.match(description, percept.attributes, ctx.table.grounding)
        if degree.possibility < TRUTH_THRESHOLD:
            continue
        # the neighbour of the right colour closest to the head-camera estimate
        d = math.hypot(raw.position[0] - estimate[0], raw.position[1] - estimate[1])
        if d < best_d:
            best, best_d = raw, d
    if best is None:
        return SkillResult(False, f"the hand camera does not see {symbol}")
    point = tuple(float(v) for v in best.position)
    result = ctx.world.apply(worlds.Grasp(point))  # type: ignore[arg-type]
    if not result.success:
        return SkillResult(False, result.message or "the grasp failed")
    ctx.held[symbol] = point  # type: ignore[assignment]
    return SkillResult(True, manipulated=(symbol,))


def release(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Put the held object down where it was picked up (robot frame)."""
    (symbol,) = call.args
    point = ctx.held.get(symbol)
    if point is None:
        return SkillResult(False, f"the robot is not holding {symbol}")
    result = ctx.world.apply(worlds.Place(point))
    if not result.success:
        return SkillResult(False, result.message or "the release failed")
    del ctx.held[symbol]
    return SkillResult(True, manipulated=(symbol,))


@dataclass(frozen=True, slots=True)
class SkillSet:
    """The skills of one run, and what they add to its report.

    Attributes:
        skills: Action name -> skill.
        report: Returns extra keys for the run's JSON report (after the run).
    """

    skills: Mapping[str, Skill]
    report: Callable[[], dict[str, Any]] = dict


#: The default skills: action name -> skill.
SKILLS: dict[str, Skill] = {
    "gonear": Skill(gonear),
    "observe": Skill(observe, senses=frozenset({"label"})),
    "smell": Skill(smell, senses=frozenset({"odour"})),
    "grasp": Skill(grasp),
    "release": Skill(release),
}


def default_skill_set() -> SkillSet:
    """Return the default skills (:data:`SKILLS`) as one run's skill set."""
    return SkillSet(SKILLS)
