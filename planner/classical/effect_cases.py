"""Split an action's conditional effects into cases the classical engine grounds fast.

fast-downward's translator keeps PDDL's "delete, then add" semantics by conjoining each delete
effect's condition with the negation of every add condition on the same atom; with many
conditional effects that negation is a DNF that grows exponentially. localize's ``checking``
sets four wall atoms under one condition per cell (about 50): the translator ran for minutes.

The engine only plans for one known state, so an action may be handed to it as several
*cases*, each a plain action that applies where exactly one group of conditions fires and
carries those effects unconditionally. A case for condition ``c_i`` has the precondition
``c_i`` plus, for every other condition ``c_j``, the negation of what is left of ``c_j`` once
``c_i``'s literals hold — a single literal in the usual case (``(not (ok)) (at p)``: once
``(not (ok))`` holds, ``c_j`` is just ``(at p_j)``). The cases where no condition fires are
added when they too are conjunctions of literals. When some left-over is not a single literal
the action is kept as it is. Each case maps back to the original action by name
(:func:`base_name`); every plan step is still checked on the belief by the search.
"""

from __future__ import annotations

from unified_planning.model import FNode, InstantaneousAction

#: Separates an action's name from its case number (not a PDDL name of its own).
CASE = "__case"
#: Actions with fewer conditional effects are handed over unchanged.
MIN_CONDITIONS = 8


def base_name(name: str) -> str:
    """Return the name of the action a case was made from.

    >>> base_name("checking__case3"), base_name("move")
    ('checking', 'move')
    """
    head, sep, tail = name.rpartition(CASE)
    return head if sep and tail.isdigit() else name


def _literals(node: FNode) -> list[FNode] | None:
    parts = list(node.args) if node.is_and() else [node]
    for p in parts:
        inner = p.arg(0) if p.is_not() else p
        if not inner.is_fluent_exp():
            return None
    return parts


def _negation(node: FNode) -> FNode:
    return (
        node.arg(0) if node.is_not() else node.environment.expression_manager.Not(node)
    )


def split_cases(action: InstantaneousAction) -> list[InstantaneousAction]:
    """Return ``action``'s cases, or ``[action]`` when it is kept as it is."""
    conditional = [e for e in action.effects if e.is_conditional()]
    if len(conditional) < MIN_CONDITIONS or any(e.is_forall() for e in action.effects):
        return [action]
    plain = [e for e in action.effects if not e.is_conditional()]
    groups: dict[FNode, list] = {}
    for e in conditional:
        groups.setdefault(e.condition, []).append(e)
    conditions = list(groups)
    literal_sets = [_literals(c) for c in conditions]
    if any(ls is None for ls in literal_sets):
        return [action]
    cases: list[tuple[list[FNode], list]] = []
    for i, lits in enumerate(literal_sets):
        assert lits is not None
        holding = set(lits)
        negated = {_negation(x) for x in lits}
        pre = list(lits)
        effects = list(groups[conditions[i]])
        for j, other in enumerate(literal_sets):
            if j == i:
                continue
            assert other is not None
            if any(x in negated for x in other):
                continue  # cannot fire together with c_i
            rest = [x for x in other if x not in holding]
            if not rest:
                effects.extend(groups[conditions[j]])  # fires whenever c_i does
            elif len(rest) == 1:
                pre.append(_negation(rest[0]))
            else:
                return [action]
        cases.append((pre, effects))
    common = set.intersection(*(set(ls) for ls in literal_sets if ls is not None))
    for literal in sorted(
        common, key=str
    ):  # no condition fires: a shared literal is false
        cases.append(([_negation(literal)], []))
    if (
        len(common) == 1
    ):  # or it holds and every other literal of each condition is false
        (literal,) = common
        rests = [
            [x for x in ls if x != literal] for ls in literal_sets if ls is not None
        ]
        if all(len(r) == 1 for r in rests):
            cases.append(([literal, *(_negation(r[0]) for r in rests)], []))
    out = []
    for k, (pre, effects) in enumerate(cases):
        case = InstantaneousAction(
            f"{action.name}{CASE}{k}",
            {p.name: p.type for p in action.parameters},
            action.environment,
        )
        for p in action.preconditions:
            case.add_precondition(p)
        for p in pre:
            case.add_precondition(p)
        final: dict[FNode, FNode] = {}
        for e in plain + effects:  # PDDL deletes first, then adds: an add wins
            if e.fluent not in final or e.value.is_true():
                final[e.fluent] = e.value
        for fluent, value in final.items():
            case.add_effect(fluent, value)
        out.append(case)
    return out
