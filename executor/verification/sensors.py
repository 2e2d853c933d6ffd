"""How a verification phase senses a predicate: the problem's action, its skill.

Every phase that senses an atom itself (a partial match's candidates, an
ambiguity's sub-plan, the goal check) finds the way here: the skills that sense
the attribute the predicate is grounded on (``Skill.senses``), each through the
problem's own sensing action that the action table binds to it (a wrapper
``look-at ?r ?x`` gets both its arguments: ``look-at me the-crate-h1``), else,
for a skill of one argument no action of the problem is bound to, the skill
by its own name on the object (``observe the-crate-h1``). A sub-problem's
plan, written with one-argument sensing steps, is walked with each step the
sensor's action (:func:`concrete_plan`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import anchoring
import planner
from executor.core.phases import PhasePort
from executor.sensing import SensingAction
from executor.skills.binding import split_atom


@dataclass(frozen=True, slots=True)
class Sensor:
    """A way to sense a predicate: a sensing action and the skill carrying it out.

    Attributes:
        action: The sensing action (the problem's, or the skill's own name).
        skill: The name of the skill the action table binds it to.

    >>> look = SensingAction("look-at", "marked", ("me", None))
    >>> Sensor(look, "observe").step("the-crate-h1")
    'look-at me the-crate-h1'
    """

    action: SensingAction
    skill: str

    def __post_init__(self) -> None:
        if not self.skill:
            raise ValueError("a sensor needs a skill name")

    @property
    def name(self) -> str:
        """Return the action's name (a plan step's first word)."""
        return self.action.name

    def step(self, obj: str) -> str:
        """Return the step that senses the predicate on ``obj``."""
        return self.action.step(obj)


def sensors(port: PhasePort, predicate: str, object_type: str) -> list[Sensor]:
    """Return the ways to sense ``predicate`` on an object of ``object_type``.

    In the order of the skills' names, each skill's by the name of the action;
    none if the predicate is not grounded for the type or no skill senses its
    attribute. An action bound to a skill that does not get the observed
    object (its binding leaves that argument out) is not one.
    """
    try:
        attribute = port.table.grounding.lookup(predicate, object_type).attribute
    except anchoring.UnknownPredicateError:
        return []
    out = []
    for skill in sorted(n for n, s in port.skills.items() if attribute in s.senses):
        bound = []
        for action in port.sensing_actions:
            binding = port.binding(action.name)
            if (
                action.predicate == predicate
                and action.takes(object_type)
                and binding.skill == skill
                and (binding.args is None or action.position in binding.args)
            ):
                bound.append(Sensor(action, skill))
        if not bound and port.skills[skill].arity in (1, None):
            bound.append(Sensor(SensingAction(skill, predicate, (None,)), skill))
        out += bound
    return out


def distinct_sensors(found: list[Sensor]) -> list[Sensor]:
    """Return ``found`` with one sensor a name (the first), the move's name left out.

    >>> one = Sensor(SensingAction("look", "p", (None,)), "observe")
    >>> two = Sensor(SensingAction("look", "p", (None,)), "smell")
    >>> [s.skill for s in distinct_sensors([one, two])]
    ['observe']
    """
    out: dict[str, Sensor] = {}
    for sensor in found:
        if sensor.name != "gonear":
            out.setdefault(sensor.name, sensor)
    return list(out.values())


def concrete_plan(
    plan: planner.Node | None, found: Sequence[Sensor]
) -> planner.Node | None:
    """Return the sub-plan with each sensing step the problem's own action.

    The sub-problem's ``look-at k0`` is walked as ``look-at me k0``: the
    sensor's action with the candidate in its observed place.

    >>> look = Sensor(SensingAction("look-at", "p", ("me", None)), "observe")
    >>> sub = planner.SenseNode("look-at k0", ("p k0",), (((True,), None),))
    >>> concrete_plan(planner.ActionNode("gonear k0", sub), [look]).next.action
    'look-at me k0'
    """
    by_name = {s.name: s for s in found}
    done: dict[int, planner.Plan] = {}  # node id -> the node rebuilt
    stack: list[tuple[planner.Plan, bool]] = [(plan, False)]
    while stack:  # children before their parents, each node once
        node, expanded = stack.pop()
        if id(node) in done or node is None or isinstance(node, planner.FailNode):
            continue
        kids = (
            [node.next]
            if isinstance(node, planner.ActionNode)
            else [c for _, c in node.branches]
        )
        if expanded:
            done[id(node)] = _rebuilt(node, by_name, done)
            continue
        stack.append((node, True))
        stack.extend((c, False) for c in kids if id(c) not in done)
    return done.get(id(plan), plan)  # type: ignore[return-value]


def _rebuilt(
    node: planner.Node, by_name: dict[str, Sensor], done: dict[int, planner.Plan]
) -> planner.Plan:
    """Return ``node`` with its sensing step concrete, its children from ``done``."""
    if isinstance(node, planner.SenseNode):
        name, args = split_atom(node.action)
        sensor = by_name.get(name)
        concrete = sensor is not None and len(args) == 1
        action = sensor.step(args[0]) if concrete else node.action  # type: ignore[union-attr]
        branches = tuple((o, done.get(id(c), c)) for o, c in node.branches)
        return planner.SenseNode(action, node.observes, branches)
    if isinstance(node, planner.ActionNode):
        return planner.ActionNode(node.action, done.get(id(node.next), node.next))
    return node
