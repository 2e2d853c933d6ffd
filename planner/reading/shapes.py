"""The shapes of PDDL the builders read: sections, typed lists, types, action keys, the init.

:mod:`planner.reading.builder` (a unified-planning problem) and
:mod:`planner.reading.lifted_builder` (the grounder's :class:`LiftedProblem`, without
unified-planning) read the same S-expressions the same way; what either does not read
raises :class:`Outside`, and then unified-planning's reader reads the text.
"""

from __future__ import annotations

import re
from typing import Any

from planner.sexpr import SExpr

NAME = re.compile(r"[a-z][a-z0-9_-]*\Z")
OBJECT = "object"
DOMAIN_SECTIONS = (":requirements", ":types", ":constants", ":predicates")
PROBLEM_SECTIONS = (":requirements", ":objects", ":init", ":goal")
ACTION_KEYS = (":parameters", ":precondition", ":effect", ":observe")
#: The reader's requirement keywords (its grammar refuses any other).
REQUIREMENTS = frozenset(
    ":strips :typing :negative-preconditions :disjunctive-preconditions :equality"
    " :existential-preconditions :universal-preconditions :quantified-preconditions"
    " :conditional-effects :fluents :numeric-fluents :adl :durative-actions"
    " :duration-inequalities :timed-initial-literals :timed-initial-effects"
    " :action-costs :hierarchy :method-preconditions :constraints :contingent"
    " :preferences :time :continuous-effects".split()
)
#: Heads the reader reads as numeric or trajectory expressions (before any predicate).
OTHER_HEADS = frozenset(
    "- + * / >= <= > < always sometime sometime-before sometime-after at-most-once".split()
)


class Outside(Exception):
    """Text outside what the builders read: the reader reads it."""


def names(items: list[SExpr], variables: bool) -> list[tuple[list[str], str | None]]:
    """Split a typed list (``?a ?b - t ?c``) into groups of names and their type, if any.

    >>> names(["?a", "?b", "-", "t", "?c"], True)
    [(['a', 'b'], 't'), (['c'], None)]
    """
    groups: list[tuple[list[str], str | None]] = []
    found: list[str] = []
    i = 0
    while i < len(items):
        item = items[i]
        if item == "-":
            if not found or i + 1 >= len(items):
                raise Outside("a type without names")
            kind = items[i + 1]
            if not isinstance(kind, str) or not NAME.match(kind):
                raise Outside(f"bad type {kind!r}")
            groups.append((found, kind))
            found = []
            i += 2
            continue
        if not isinstance(item, str):
            raise Outside(f"not a name: {item!r}")
        if variables:
            if not item.startswith("?"):
                raise Outside(f"not a variable: {item}")
            item = item[1:]
        if not NAME.match(item):
            raise Outside(f"bad name {item!r}")
        found.append(item)
        i += 1
    if found:
        groups.append((found, None))
    return groups


def needs_object(domain: list[SExpr]) -> bool:
    """Return whether a name is untyped or typed ``object`` (the reader's own test)."""
    for section in domain[2:]:
        assert isinstance(section, list)
        head = section[0]
        if head == ":predicates":
            groups = [
                g
                for p in section[1:]
                if isinstance(p, list)
                for g in names(p[1:], True)
            ]
        elif head == ":constants":
            groups = names(section[1:], False)
        elif head == ":action":
            groups = names(key(section, ":parameters") or [], True)
        else:
            continue
        if any(kind is None or kind == OBJECT for _, kind in groups):
            return True
    return False


def key(action: list[SExpr], name: str) -> Any:
    """Return the value after ``name`` in an action's key-value list, or None."""
    for i in range(2, len(action) - 1, 2):
        if action[i] == name:
            return action[i + 1]
    return None


def define(expr: SExpr, kind: str, allowed: tuple[str, ...]) -> dict[str, Any]:
    """Return the sections of a ``(define (kind name) ...)``, in the reader's order."""
    if not isinstance(expr, list) or len(expr) < 2 or expr[0] != "define":
        raise Outside("not a define")
    head = expr[1]
    if not isinstance(head, list) or len(head) != 2 or head[0] != kind:
        raise Outside(f"no ({kind} name)")
    if not isinstance(head[1], str) or not NAME.match(head[1]):
        raise Outside("bad name")
    sections: dict[str, Any] = {"name": head[1]}
    rest = expr[2:]
    if kind == "problem":
        if (
            not rest
            or not isinstance(rest[0], list)
            or len(rest[0]) != 2
            or rest[0][0] != ":domain"
            or not isinstance(rest[0][1], str)
            or not NAME.match(rest[0][1])
        ):
            raise Outside("no (:domain name)")
        rest = rest[1:]
    order = [*allowed, ":action"] if kind == "domain" else list(allowed)
    last = -1
    for section in rest:
        if not isinstance(section, list) or not section:
            raise Outside("bad section")
        head_word = section[0]
        if head_word not in order:
            raise Outside(f"section {head_word!r}")
        rank = order.index(head_word)
        if rank < last or (rank == last and head_word != ":action"):
            raise Outside("sections out of order")
        last = rank
        if len(section) == 1 and head_word in (":types", ":predicates", ":goal"):
            raise Outside(f"empty {head_word}")  # the reader wants one at least
        sections.setdefault(head_word, []).append(section)
    return sections


def features(domain: dict[str, Any]) -> bool:
    """Return whether the domain is contingent, after checking its requirements."""
    found = set(domain.get(":requirements", [[None]])[0][1:])
    if not found <= REQUIREMENTS or ":requirements" in domain and not found:
        raise Outside("requirements")
    if ":hierarchy" in found:
        raise Outside("hierarchical")
    return ":contingent" in found


def declared_types(sections: list[list[SExpr]], needed: bool) -> dict[str, str | None]:
    """Return each declared type with the name of its father, as the reader reads them.

    An untyped name has ``object`` for its father when ``needed``; ``object`` itself none.
    """
    declared: dict[str, str | None] = {}
    for section in sections:
        for group, father in names(section[1:], False):
            if father is None and needed:
                father = OBJECT
            for name in group:
                if name in declared:
                    raise Outside(f"type {name} declared twice")
                if name == OBJECT:
                    father = None
                declared[name] = father
    return declared


def action_parts(section: list[SExpr]) -> tuple[str, list[SExpr], Any, Any, Any]:
    """Return an action's name, parameter list, precondition, effect and observation."""
    if len(section) < 4 or len(section) % 2:
        raise Outside("bad action")
    name = section[1]
    if not isinstance(name, str) or not NAME.match(name):
        raise Outside("bad action name")
    keys = section[2::2]
    if keys[0] != ":parameters" or any(k not in ACTION_KEYS for k in keys):
        raise Outside("action keys")
    if [k for k in ACTION_KEYS if k in keys] != keys or len(set(keys)) != len(keys):
        raise Outside("action keys out of order")
    params = key(section, ":parameters")
    if not isinstance(params, list):
        raise Outside("parameters")
    observed = key(section, ":observe")
    if observed is not None and (not isinstance(observed, list) or not observed):
        raise Outside("observe")
    pre = key(section, ":precondition")
    if pre is not None and not isinstance(pre, list):
        raise Outside("precondition")
    effect = key(section, ":effect")
    if effect is not None and not isinstance(effect, list):
        raise Outside("effect")
    return name, params, pre, effect, observed


def observed_items(observed: list[SExpr]) -> list[SExpr]:
    """Return the expressions an ``:observe`` lists (one, or the parts of an ``and``)."""
    return observed[1:] if observed[:1] == ["and"] else [observed]


def init_items(items: list[SExpr]) -> list[list[SExpr]]:
    """Return the items of an ``:init`` (one ``and`` unwrapped), refusing numbers and times."""
    if len(items) == 1 and isinstance(items[0], list) and items[0][:1] == ["and"]:
        items = items[0][1:]
    out: list[list[SExpr]] = []
    for item in items:
        if not isinstance(item, list) or not item or not isinstance(item[0], str):
            raise Outside("init item")
        op = item[0]
        when = item[1] if op == "at" and len(item) == 3 else None
        if op == "=" or isinstance(when, str) and when.replace(".", "", 1).isdigit():
            raise Outside("numeric or timed init")
        out.append(item)
    return out


def goal_of(problem: dict[str, Any]) -> SExpr:
    """Return the goal expression of a problem's sections (exactly one ``:goal``)."""
    goals = problem.get(":goal")
    if goals is None or len(goals[0]) != 2:
        raise Outside("no goal, or not one")
    return goals[0][1]
