"""Convert anchorplan's conditional plans to unified-planning's ``ContingentPlan``."""

from __future__ import annotations

from unified_planning.model import Problem
from unified_planning.plans import ActionInstance, ContingentPlan, ContingentPlanNode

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
