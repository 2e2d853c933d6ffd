"""anchorplan's conditional plans as unified-planning's ``ContingentPlan``, and back."""

from __future__ import annotations

import itertools
import math
from typing import Any

from unified_planning.model import Problem
from unified_planning.plans import ActionInstance, ContingentPlan, ContingentPlanNode

from planner.formats.common import Link, Proto, assemble
from planner.grounding.ground import AtomKey, GroundTask
from planner.plan import ActionNode, Node, Plan, is_leaf, iter_nodes


def to_contingent_plan(plan: Plan, problem: Problem) -> ContingentPlan:
    """Return ``plan`` as a unified-planning ``ContingentPlan`` over ``problem``'s actions.

    A branch that ends in the goal has no child node in unified-planning's tree. A sub-plan
    shared by several branches is one ``ContingentPlanNode``, the child of each (as many
    nodes as the plan has: a plan whose every path is written out can be exponentially
    larger; unified-planning's ``visit_tree`` meets each node once). unified-planning's plan
    has no failure leaf: a branch that ends in ``FAIL`` has no child either (the engine's
    result counts the worlds that fail in ``metrics["failed_worlds"]``). Built without
    recursion: a plan of any depth (unified-planning's own ``hash``, ``==`` and ``str`` of
    a ``ContingentPlanNode`` recurse through its children).

    Raises:
        ValueError: if ``plan`` is empty (the goal holds initially) or names an unknown action
            or object.
    """
    if is_leaf(plan):
        raise ValueError("the empty plan has no unified-planning ContingentPlan form")
    actions = {a.name.lower(): a for a in problem.actions}
    objects = {o.name.lower(): o for o in problem.all_objects}
    fluents = {f.name.lower(): f for f in problem.fluents}
    em = problem.environment.expression_manager

    def instance(label: str) -> ActionInstance:
        name, *args = label.split()
        if name not in actions:
            raise ValueError(f"unknown action {name!r}")
        try:
            return ActionInstance(actions[name], [objects[a] for a in args])
        except KeyError as error:
            raise ValueError(f"unknown object {error.args[0]!r} in {label!r}") from None

    def fact(label: str, value: bool):  # type: ignore[no-untyped-def]
        """Return the observed fact as a (fluent expression, value) pair."""
        name, *args = label.split()
        fluent = fluents[name]
        if fluent.type.is_bool_type():
            return em.FluentExp(fluent, [objects[a] for a in args]), em.Bool(value)
        # An object-valued fluent observed as its Boolean atom f(x̄, v)
        # (planner.grounding.vocabulary): f(x̄) = v when true, Equals(f(x̄), v) false otherwise.
        term = em.FluentExp(fluent, [objects[a] for a in args[:-1]])
        obj = em.ObjectExp(objects[args[-1]])
        return (term, obj) if value else (em.Equals(term, obj), em.FALSE())

    nodes = list(iter_nodes(plan))  # parents before children
    built = {id(node): ContingentPlanNode(instance(node.action)) for node in nodes}
    for node in nodes:
        out = built[id(node)]
        if isinstance(node, ActionNode):
            if not is_leaf(node.next):
                out.add_child({}, built[id(node.next)])
            continue
        for outcome, child in node.branches:
            if is_leaf(child):
                continue
            observation = dict(
                fact(label, value)
                for label, value in zip(node.observes, outcome, strict=True)
            )
            valued = {k for k in observation if k.is_fluent_exp()}
            observation = {  # a value observed makes the others' falsity redundant
                k: v
                for k, v in observation.items()
                if not (k.is_equals() and k.arg(0) in valued)
            }
            out.add_child(observation, built[id(child)])
    root: Node = plan  # type: ignore[assignment]
    return ContingentPlan(built[id(root)], problem.environment)


#: The most outcome combinations a sensing step's branches are completed with.
MAX_OUTCOMES = 1 << 16


def from_contingent_plan(
    plan: ContingentPlan, problem: Problem, task: GroundTask
) -> Plan:
    """Return a unified-planning ``ContingentPlan`` as a plan over ``task`` (``ground(problem)``).

    So a plan from any engine, anchorplan's own among them, can be checked with
    :func:`planner.validation.validate.validate`. A child's observation gives the value of
    each atom the sensing action observes: ``{p(a): true}``, ``{f(a): o}`` for an object
    fluent (``f(a, o)`` true, every other value false) or ``{(f(a) == o): false}``.
    unified-planning's tree has no child where a branch ends, so every outcome that no
    child names becomes a branch that ends in the goal (where the plan failed instead, the
    validator says so). Shared ``ContingentPlanNode`` objects stay one plan node.

    Raises:
        ValueError: for an action instance the task does not have, an observation that
            does not settle an observed atom, or more than :data:`MAX_OUTCOMES` outcomes.
    """
    root = plan.root_node
    if root is None:
        return None  # the goal holds initially
    valued = {f.name for f in problem.fluents if f.type.is_user_type()}
    order, seen, stack = [], set(), [root]
    while stack:  # parents before children, each node once (by identity)
        up_node = stack.pop()
        if id(up_node) in seen:
            continue
        seen.add(id(up_node))
        order.append(up_node)
        stack.extend(child for _, child in reversed(up_node.children))
    protos: dict[int, Proto] = {}
    for up_node in order:
        instance = up_node.action_instance
        label = " ".join(
            (
                instance.action.name.lower(),
                *(str(p) for p in instance.actual_parameters),
            )
        )
        index = task.by_label.get(label)
        if index is None:
            raise ValueError(f"the plan's step {label!r} is no action of the task")
        action = task.actions[index]
        children = up_node.children
        if not action.observes:
            if len(children) > 1 or (children and children[0][0]):
                raise ValueError(f"action {label!r} has branches but senses nothing")
            link = id(children[0][1]) if children else None
            protos[id(up_node)] = Proto(label, (), (((), link),))
            continue
        atoms = [task.atoms[a] for a in action.observes]
        links: dict[tuple[bool, ...], Link] = {}
        for observation, child in children:
            outcome = tuple(_observed(atom, observation, valued) for atom in atoms)
            if outcome in links:
                raise ValueError(f"two branches of {label!r} observe {outcome}")
            links[outcome] = id(child)
        for outcome in _outcomes(atoms, task, valued):
            links.setdefault(outcome, None)
        protos[id(up_node)] = Proto(
            label,
            tuple(task.atom_label(a) for a in action.observes),
            tuple(sorted(links.items(), reverse=True)),
        )
    return assemble(protos, id(root))


def _observed(atom: AtomKey, observation: dict, valued: set[str]) -> bool:  # type: ignore[type-arg]
    """Return the value an observation gives ``atom`` (a Boolean atom of the task)."""
    name, args = atom
    for key, value in observation.items():
        if key.is_equals() and key.arg(0).is_fluent_exp():
            term, obj = key.args
            if _key(term) == (name, args[:-1]) and str(obj) == args[-1]:
                return bool(value.bool_constant_value())
        elif key.is_fluent_exp() and key.fluent().name in valued:
            if _key(key) == (name, args[:-1]):
                return str(value) == args[-1]
        elif key.is_fluent_exp() and _key(key) == atom:
            return bool(value.bool_constant_value())
    raise ValueError(
        f"an observation {observation} that does not say {' '.join((name, *args))}"
    )


def _key(term: Any) -> AtomKey:
    return term.fluent().name, tuple(str(a) for a in term.args)


def _outcomes(
    atoms: list[AtomKey], task: GroundTask, valued: set[str]
) -> list[tuple[bool, ...]]:
    """Return the outcomes a sensing step over ``atoms`` may have in some state.

    The atoms of every value of one object-fluent term form a group of which exactly one
    is true; every other atom is true or false.
    """
    groups: dict[tuple[str, tuple[str, ...]] | int, list[int]] = {}
    for i, (name, args) in enumerate(atoms):
        key = (name, args[:-1]) if name in valued else i
        groups.setdefault(key, []).append(i)
    counts: dict[tuple[str, tuple[str, ...]], int] = {}
    for name, args in task.atoms:
        if name in valued:
            counts[(name, args[:-1])] = counts.get((name, args[:-1]), 0) + 1
    choices: list[list[dict[int, bool]]] = []
    for key, members in groups.items():
        if isinstance(key, tuple) and counts.get(key) == len(members):
            choices.append([{m: m == one for m in members} for one in members])
        else:
            choices.append(
                [
                    dict(zip(members, v, strict=True))
                    for v in itertools.product((True, False), repeat=len(members))
                ]
            )
    if math.prod(len(c) for c in choices) > MAX_OUTCOMES:
        raise ValueError(f"a sensing step of more than {MAX_OUTCOMES} outcomes")
    outcomes = []
    for combo in itertools.product(*choices):
        values: dict[int, bool] = {}
        for part in combo:
            values.update(part)
        outcomes.append(tuple(values[i] for i in range(len(atoms))))
    return outcomes
