"""Verify what the plan assumed: the goal atoms, sensed, inferred or assumed.

When a plan reaches its goal leaf, the goal holds in the knowledge base; that is
not yet the world. Each atom of the goal's witness (the disjunct that holds) came
to be known one of three ways:

* **sensed**: a skill observed it (a sensing step of the plan, a disambiguation
  or the verification of a partial match), or the check below did;
* **inferred**: a ``oneof`` implied it from other observations (the box not
  looked into holds the key because the other was empty);
* **assumed**: the problem stated it, or it is the effect of an action whose
  skill succeeded.

:func:`check_goal` senses every goal atom that is not sensed yet and that some
registered skill can check (:func:`check_before_holding` does it earlier for the
atoms about an object the plan's last steps take into the hand: held, it may
not be sensed the way it was in view) (its predicate is grounded on an attribute a skill
senses), going near the object first. A check that cannot measure (the label
unreadable from there) does not leave it at that: the object is detected again
in a fresh image (its anchor may have been a spurious percept) and sensed
again, then from other viewpoints around it (:data:`VIEWPOINTS_DEG`: a label on
a face turned away is read from another side). A *sensed* atom whose object was
out of sight with a look-alike since the reading (:func:`stale`) is sensed
again too: the reading may be another object's. An *inferred* atom, or a stale
one, that still cannot be measured fails the run: nothing sensed confirms what
the plan believed, so the run does not claim it. An atom it finds false is a
contradiction:
the knowledge base is corrected (:meth:`KnowledgeBase.correct`) and the caller
replans, or, when the correction leaves a ``oneof`` that cannot hold, the run
fails with that cause. A run succeeds only when nothing checked contradicts it.
The final phase after it measures and corrects the pose before the last approach
target (:mod:`executor.verification.settle`): "near" is an action's effect, assumed
until the range measured from the final images supports it.
:func:`report_goal` is how the outcome reports each atom.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import planner
from executor.core.outcome import GoalAtom, GoalContradicted, StepFailure
from executor.core.phases import PhasePort, Step
from executor.errors import SetupError
from executor.knowledge import KnowledgeBase, KnowledgeError
from executor.resolution import ResolutionError
from executor.resolution.viewpoints import VIEWPOINTS_DEG, around, bearing
from executor.skills.binding import split_atom
from executor.verification.sensors import sensors


def witness_atoms(knowledge: KnowledgeBase) -> list[str]:
    """Return the atoms of the goal disjunct that holds in ``knowledge`` (positive ones).

    For a goal that does not hold, every positive atom of the goal.
    """
    task = knowledge.task
    state = knowledge.true & ~knowledge.unknown
    found = _witness(task.goal, state)
    indices = found if found is not None else planner.formula.atoms_of(task.goal)
    return [task.atom_label(i) for i in sorted(indices)]


def _witness(formula: Any, state: int) -> set[int] | None:
    kind = formula[0]
    if kind == "atom":
        return {formula[1]} if state >> formula[1] & 1 else None
    if kind == "and":
        out: set[int] = set()
        for part in formula[1]:
            sub = _witness(part, state)
            if sub is None:
                return None
            out |= sub
        return out
    if kind == "or":
        for part in formula[1]:
            sub = _witness(part, state)
            if sub is not None:
                return sub
        return None
    if kind == "not":
        return set() if planner.formula.evaluate(formula, state) else None
    return set() if planner.formula.evaluate(formula, state) else None


def goal_report(port: PhasePort, knowledge: KnowledgeBase) -> tuple[GoalAtom, ...]:
    """Return how each atom of the goal's witness is known."""
    return tuple(known_as(port, knowledge, atom) for atom in witness_atoms(knowledge))


def known_as(port: PhasePort, knowledge: KnowledgeBase, atom: str) -> GoalAtom:
    """Return how one goal atom is known: sensed, inferred or assumed.

    An atom the goal check sensed before a step that took its object into the
    hand says so (``checked before pick-up me box``): nothing sensed after
    contradicted it, or the run would have replanned or failed. A reading of an
    object that was out of sight with a look-alike since (:func:`stale`: it
    may have been another object's) is no longer sensed: it is reported
    assumed, ``observed before a possible swap``.
    """
    source = knowledge.how_known(atom) or "unknown"
    holds = knowledge.holds(atom)
    verification = port.state.verification
    if atom in verification.measured:
        return GoalAtom(atom, "sensed", MEASURED, holds)
    sensed = (
        atom in verification.checked
        or source == "observed"
        or _sensed_for_symbol(port, atom)
    )
    if sensed and stale(port, atom):
        return GoalAtom(atom, "assumed", STALE, holds)
    if atom in verification.checked:
        before = verification.checked_before.get(atom)
        how = "checked at the end" if before is None else f"checked before {before}"
        return GoalAtom(atom, "sensed", how, holds)
    if source == "observed" or _sensed_for_symbol(port, atom):
        return GoalAtom(atom, "sensed", "observed", holds)
    if source == "inferred" or atom in verification.inferred:
        return GoalAtom(atom, "inferred", "inferred", holds)
    return GoalAtom(atom, "assumed", source, holds)


#: How a goal atom of the last approach is known when its final images' range
#: supports it (:mod:`executor.verification.settle`).
MEASURED = "range measured at the end"

#: How a goal atom last sensed before a possible swap of its object is known.
STALE = "observed before a possible swap"


def referents(port: PhasePort, goal: Sequence[GoalAtom]) -> tuple[GoalAtom, ...]:
    """Return the description atoms of the goal's symbols, not in ``goal``.

    "The cup of coffee" grasped: the goal is ``holding the-coffee-cup``, but the
    run knows *which* cup only as well as it knows ``coffee the-coffee-cup``: each
    such atom a verification or a disambiguation established is reported with
    how: *sensed* (the candidate's readings, every other one ruled out),
    *inferred* (by elimination; ``inferred by comparison`` when the candidates'
    readings were compared) or *assumed* (no sensor for it, or sensed before
    a possible swap of its object: :data:`STALE`).
    """
    symbols = {arg for g in goal for arg in split_atom(g.atom)[1]}
    listed = {g.atom for g in goal}
    verification = port.state.verification
    sensed = {
        a
        for a, v in port.state.observations.items()
        if v and a not in verification.inferred
    }
    out = []
    for atom in sorted(
        (verification.inferred | verification.assumed | sensed) - listed
    ):
        if split_atom(atom)[1] != () and not set(split_atom(atom)[1]) <= symbols:
            continue
        if atom in sensed and stale(port, atom):
            out.append(GoalAtom(atom, "assumed", STALE, True))
        elif atom in verification.inferred:
            how = (
                "inferred by comparison"
                if atom in verification.compared
                else "inferred"
            )
            out.append(GoalAtom(atom, "inferred", how, True))
        elif atom in verification.assumed:
            out.append(GoalAtom(atom, "assumed", "assumed", True))
        else:
            out.append(GoalAtom(atom, "sensed", "observed", True))
    return tuple(out)


def report_goal(
    port: PhasePort, knowledge: KnowledgeBase | None
) -> tuple[GoalAtom, ...]:
    """Return how each goal atom is known, and the referents inferred (the report).

    Without a knowledge base (a plan run on its own) only the referents.
    """
    goal = () if knowledge is None else goal_report(port, knowledge)
    return goal + referents(port, goal)


def _sensed_for_symbol(port: PhasePort, atom: str) -> bool:
    """Return True if a disambiguation or verification sensed ``atom`` itself."""
    return bool(
        port.state.observations.get(atom)
        and atom not in port.state.verification.inferred
    )


def checkable(
    port: PhasePort, atom: str, knowledge: KnowledgeBase | None = None
) -> str | None:
    """Return the step that senses ``atom``, or None if no skill can.

    The first of the atom's sensors (:func:`~executor.verification.sensors.sensors`:
    the skills that sense the attribute ``atom``'s predicate is grounded on,
    each through the problem's own sensing action the action table binds to it,
    ``look-in me box``, else by its own name on one argument, ``observe box``);
    the problem's ground action observing ``atom`` when there is one.
    """
    predicate, args = split_atom(atom)
    if len(args) != 1 or not port.needs_description(args[0]):
        return None
    object_type = port.table.types.get(args[0])
    if object_type is None:
        return None
    ground = () if knowledge is None else knowledge.sensing_actions(atom)
    for sensor in sensors(port, predicate, object_type):
        for action in ground:
            if split_atom(action)[0] == sensor.name:
                return action
        return sensor.step(args[0])
    return None


def check_goal(port: PhasePort, knowledge: KnowledgeBase) -> None:
    """Sense every goal atom that is not sensed yet and that a skill can check.

    Raises:
        GoalContradicted: If one is sensed false (``final`` when the knowledge
            base cannot be corrected consistently), or if an inferred one cannot
            be measured at all (``final``).
    """
    _check(port, knowledge, goal_report(port, knowledge))


def check_before_holding(port: PhasePort, knowledge: KnowledgeBase, step: Step) -> None:
    """Check the goal atoms about what a step takes into the hand, before it runs.

    Held, an object may not be sensed the way it was in view (a box's front is
    not in the head camera's view in the gripper), so the end-of-run check could
    not confirm what the plan believes of it. When the plan goes on from this step
    to its goal without sensing anything, every positive goal atom that holds
    now, names an object the step's skill holds (:attr:`Skill.holds`), is not
    sensed yet and a skill can check is checked here, as :func:`check_goal`
    would at the end; it then counts as sensed (``checked before ...``).

    Raises:
        GoalContradicted: As :func:`check_goal`.
    """
    held = set(step.skill.held(step.args)) - set(port.state.held)
    if not held or not _straight_to_goal(step.node):
        return
    task = knowledge.task
    atoms = [task.atom_label(i) for i in sorted(planner.formula.atoms_of(task.goal))]
    about = [
        known_as(port, knowledge, atom)
        for atom in atoms
        if set(split_atom(atom)[1]) & held and knowledge.holds(atom)
    ]
    checked = _check(port, knowledge, about)
    for atom in checked:
        port.state.verification.checked_before[atom] = step.node.action


def _straight_to_goal(node: planner.Node) -> bool:
    """Return True if the plan goes from ``node`` to its goal without sensing.

    >>> _straight_to_goal(planner.ActionNode("pick-up me b", None))
    True
    """
    if not isinstance(node, planner.ActionNode):
        return False
    rest: planner.Plan = node.next
    while isinstance(rest, planner.ActionNode):
        rest = rest.next
    return rest is None


def _check(
    port: PhasePort, knowledge: KnowledgeBase, goal: Sequence[GoalAtom]
) -> list[str]:
    """Sense the atoms of ``goal`` not sensed yet that a skill can check.

    Returns:
        The atoms sensed (true).

    Raises:
        GoalContradicted: As :func:`check_goal`.
    """
    sensed = []
    for goal_atom in goal:
        if goal_atom.status == "sensed" and not stale(port, goal_atom.atom):
            continue
        step = checkable(port, goal_atom.atom, knowledge)
        if step is None:
            continue
        before, steps = port.resolver.images, port.state.steps
        try:
            value, why = _measure(port, goal_atom.atom, step)
        finally:
            port.state.verification.spent(
                acquisitions=port.resolver.images - before,
                steps=port.state.steps - steps,
            )
        port.trace.emit(
            "verify",
            port.time,
            atom=goal_atom.atom,
            was=goal_atom.status,
            observed=value,
        )
        if value is None:
            if goal_atom.status == "inferred" or goal_atom.source == STALE:
                raise GoalContradicted(
                    f"the goal atom {goal_atom.atom} ({goal_atom.source}) could "
                    f"not be confirmed: {why}",
                    final=True,
                )
            continue  # an assumed atom no sensor could reach stays assumed
        port.state.verification.checked.add(goal_atom.atom)
        if value:
            sensed.append(goal_atom.atom)
            continue
        reason = (
            f"the goal atom {goal_atom.atom} ({goal_atom.status}) was observed false"
        )
        try:
            correct(port, knowledge, goal_atom.atom, False)
        except KnowledgeError as error:
            raise GoalContradicted(f"{reason}: {error}", final=True) from None
        raise GoalContradicted(reason, final=False)
    return sensed


def stale(port: PhasePort, atom: str) -> bool:
    """Return True if ``atom``'s object may have been swapped since it was sensed.

    The atom was observed at some time (a plan's sensing step, the goal check)
    or established with its symbol's identity; a look-alike out of sight with
    it since then (:mod:`executor.resolution.unseen`) makes it evidence of
    another object, perhaps.
    """
    _, args = split_atom(atom)
    if len(args) != 1:
        return False
    since = port.state.observed_at.get(atom, port.state.evidence.get(args[0]))
    return since is not None and port.unseen.identity_unsure_since(args[0], since)


def correct(port: PhasePort, knowledge: KnowledgeBase, atom: str, value: bool) -> None:
    """Correct ``atom`` by an observation; on a contradiction, drop stale evidence first.

    Observations contradicting the problem (a ``oneof`` with no literal left) are
    not all to be believed: an observation of an object that may have been
    swapped since (:func:`stale`) is forgotten (counted as a re-check), and the
    correction is tried again.

    Raises:
        KnowledgeError: If the observations still contradict the problem.
    """
    try:
        knowledge.correct(atom, value)
        return
    except KnowledgeError:
        old = [
            a
            for a in port.state.observed_at
            if a != atom and knowledge.how_known(a) == "observed" and stale(port, a)
        ]
        if not old:
            raise
    for other in old:
        knowledge.forget(other)
        port.state.observations.pop(other, None)
        port.state.verification.recheck()
        port.trace.emit("recheck", port.time, atom=other, why="observed before a swap")
    knowledge.correct(atom, value)


def _measure(port: PhasePort, atom: str, step: str) -> tuple[bool | None, str]:
    """Sense ``atom`` by ``step``; when it cannot be measured, detect again, then move.

    Returns:
        The value sensed (None if no attempt measured it) and, for None, why.
    """
    _, (symbol,) = split_atom(atom)
    value, why = _sense_atom(port, atom, step)
    if value is not None or symbol in port.state.held:
        return value, why
    try:
        port.resolver.redetect(symbol)
    except ResolutionError as error:
        return None, f"{why}; detecting {symbol} again: {error}"
    port.trace.emit("verify", port.time, atom=atom, redetected=symbol)
    value, why = _sense_atom(port, atom, step)
    if value is not None or "gonear" not in port.skills:
        return value, why
    tried = 0
    origin = _bearing(port, symbol)
    for offset in VIEWPOINTS_DEG:
        if origin is None:
            break
        tried += 1
        _move_around(port, symbol, origin + math.radians(offset))
        value, why = _sense_atom(port, atom, step, approach=False)
        if value is not None:
            return value, why
    return None, f"{why} (detected again, and from {tried} other viewpoint(s))"


def _bearing(port: PhasePort, symbol: str) -> float | None:
    """Return the bearing (rad) from ``symbol``'s anchor to the robot, or None."""
    anchor = port.resolver.manager.anchors.get(symbol)
    if anchor is None or anchor.position is None:
        return None
    return bearing((float(anchor.position[0]), float(anchor.position[1])), port.pose())


def _move_around(port: PhasePort, symbol: str, on: float) -> None:
    """Stand at the stand-off distance from ``symbol`` on bearing ``on``, facing it."""
    anchor = port.resolver.manager[symbol]
    assert anchor.position is not None  # _bearing found one
    standoff = port.skill_config.standoff_for(port.table.types[symbol])
    goal = around((float(anchor.position[0]), float(anchor.position[1])), standoff, on)
    port.move(goal, viewpoint=symbol, bearing=round(on, 4))


def _sense_atom(
    port: PhasePort, atom: str, step: str, approach: bool = True
) -> tuple[bool | None, str]:
    """Go near the atom's object (unless held) and sense it by ``step``.

    Returns:
        The value sensed, or None and why it could not be.
    """
    _, (symbol,) = split_atom(atom)
    sense = planner.SenseNode(step, (atom,), (((True,), None), ((False,), None)))
    plan: planner.Node = sense
    if approach and "gonear" in port.skills and symbol not in port.state.held:
        plan = planner.ActionNode(f"gonear {symbol}", sense)
    port.state.observations.pop(atom, None)
    try:
        port.check(plan)
        port.walk(plan)
    except (StepFailure, ResolutionError, SetupError) as error:
        port.trace.emit("verify", port.time, atom=atom, failed=str(error))
        return None, str(error)
    return port.state.observations.get(atom), ""
