"""Convert anchorplan's conditional plans to unified-planning's ``ContingentPlan``."""

from __future__ import annotations

from unified_planning.model import Problem
from unified_planning.plans import ActionInstance, ContingentPlan, ContingentPlanNode

from planner.plan import ActionNode, Node, Plan, is_leaf


def to_contingent_plan(plan: Plan, problem: Problem) -> ContingentPlan:
    """Return ``plan`` as a unified-planning ``ContingentPlan`` over ``problem``'s actions.

    A branch that ends in the goal has no child node in unified-planning's tree, and shared
    sub-plans are expanded (unified-planning's plan is a tree). unified-planning's plan has no
    failure leaf: a branch that ends in ``FAIL`` has no child either (the engine's result
    counts the worlds that fail in ``metrics["failed_worlds"]``).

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

    def build(node: Node) -> ContingentPlanNode:
        out = ContingentPlanNode(instance(node.action))
        if isinstance(node, ActionNode):
            if not is_leaf(node.next):
                out.add_child({}, build(node.next))  # type: ignore[arg-type]
            return out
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
            out.add_child(observation, build(child))  # type: ignore[arg-type]
        return out

    return ContingentPlan(build(plan), problem.environment)  # type: ignore[arg-type]
