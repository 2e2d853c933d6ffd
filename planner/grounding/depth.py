"""How deep a problem's formulas nest, refused past a bound before anything recurses.

Grounding, the vocabulary's rewriting and the search recurse once per level of a
formula. PDDL text is bounded as it is read (:data:`planner.sexpr.MAX_NESTING`);
a problem built in Python (``And(And(...))`` nested thousands deep) is measured
here, without recursion, and refused with the same bound and a message saying
where, instead of ending in ``RecursionError``.
"""

from __future__ import annotations

from collections.abc import Iterator

from unified_planning.model import FNode, Problem

from planner.sexpr import MAX_NESTING

#: The deepest a formula may nest (operators, atoms and their arguments).
MAX_DEPTH = MAX_NESTING


def depth(node: FNode, limit: int = MAX_DEPTH) -> int:
    """Return how deep ``node`` nests (an atom's argument is one level), at most ``limit + 1``.

    Iterative, each shared sub-formula measured once: a formula of any depth is
    measured, and the walk stops as soon as it passes ``limit``.

    >>> from unified_planning.shortcuts import And, BoolType, Fluent, Not, Or
    >>> x = Fluent("x", BoolType())
    >>> depth(Not(And(x, Not(x))))
    4
    >>> deep = x()
    >>> for i in range(5000):
    ...     deep = And(deep, x) if i % 2 else Or(deep, x)
    >>> depth(deep, limit=48)
    49
    """
    known: dict[int, int] = {}
    stack: list[tuple[FNode, bool]] = [(node, False)]
    while stack:
        current, expanded = stack.pop()
        if id(current) in known:
            continue
        if expanded:
            level = 1 + max((known[id(a)] for a in current.args), default=0)
            if level > limit:
                return limit + 1
            known[id(current)] = level
            continue
        stack.append((current, True))
        stack.extend((a, False) for a in current.args if id(a) not in known)
    return known[id(node)]


def _formulas(problem: Problem) -> Iterator[tuple[str, FNode]]:
    """Yield each formula of ``problem`` with where it is (for the message)."""
    for goal in problem.goals:
        yield "the goal", goal
    for action in problem.actions:
        for condition in getattr(action, "preconditions", ()):
            yield f"the precondition of action {action.name}", condition
        for effect in getattr(action, "effects", ()):
            yield f"an effect's condition in action {action.name}", effect.condition
            yield f"an effect's value in action {action.name}", effect.value
    for name in ("oneof_constraints", "or_constraints"):
        for group in getattr(problem, name, ()):
            for member in group:
                yield "an initial-state constraint", member


def deepest(problem: Problem, limit: int = MAX_DEPTH) -> str | None:
    """Return why a formula of ``problem`` nests deeper than ``limit``, or None.

    >>> from unified_planning.shortcuts import And, BoolType, Fluent, Or, Problem
    >>> x = Fluent("x", BoolType())
    >>> problem = Problem("p")
    >>> _ = problem.add_fluent(x, default_initial_value=False)
    >>> deep = x()
    >>> for i in range(100):
    ...     deep = And(deep, x) if i % 2 else Or(deep, x)
    >>> problem.add_goal(deep)
    >>> deepest(problem)
    'the goal nests deeper than 48 levels'
    """
    for where, node in _formulas(problem):
        if depth(node, limit) > limit:
            return f"{where} nests deeper than {limit} levels"
    return None
