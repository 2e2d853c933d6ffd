"""The domain's sensing actions, ready to sense an atom on any object.

A verification phase senses atoms on objects the problem may not name (a
candidate ``the-crate-h1`` standing in for ``the-crate``). It senses them the
way the plan would, through the problem's own sensing action: ``(look-at ?r
?x)`` observing ``(marked ?x)`` senses ``marked the-crate-h1`` by the step
``look-at me the-crate-h1``, and the action table says which skill carries
that step out, with which of its arguments. :func:`sensing_actions` reads the
domain's sensing actions whose observation is a one-argument atom and fills
their other parameters with the problem's objects.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from planner import sexpr

#: The type of an untyped name.
OBJECT = "object"


@dataclass(frozen=True, slots=True)
class SensingAction:
    """A sensing action of the domain, its observed object left open.

    Attributes:
        name: The action's name.
        predicate: The predicate of the one-argument atom it observes.
        args: Its arguments in order, None at the observed object's place.
        accepts: The types an object of the observed parameter may have (its
            type and the subtypes); None: any (untyped, or ``object``).

    Raises:
        ValueError: If the name or predicate is empty, or the arguments do not
            leave exactly one place open.

    >>> look = SensingAction("look-at", "marked", ("me", None), frozenset({"crate"}))
    >>> look.step("the-crate-h1"), look.takes("crate"), look.takes("robot")
    ('look-at me the-crate-h1', True, False)
    """

    name: str
    predicate: str
    args: tuple[str | None, ...]
    accepts: frozenset[str] | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.predicate:
            raise ValueError("a sensing action needs a name and a predicate")
        object.__setattr__(self, "args", tuple(self.args))
        if self.args.count(None) != 1:
            raise ValueError(
                f"{self.name}: exactly one argument is the observed object, got "
                f"{self.args}"
            )
        if self.accepts is not None:
            object.__setattr__(self, "accepts", frozenset(self.accepts))

    @property
    def position(self) -> int:
        """Return the place of the observed object among the arguments."""
        return self.args.index(None)

    def takes(self, object_type: str) -> bool:
        """Return True if an object of ``object_type`` may be the observed one."""
        return self.accepts is None or object_type in self.accepts

    def step(self, obj: str) -> str:
        """Return the step (action label) that senses the atom on ``obj``."""
        return " ".join((self.name, *(obj if a is None else a for a in self.args)))


def sensing_actions(
    domain: str, problem: str, ground: Iterable[tuple[str, Sequence[str]]] = ()
) -> tuple[SensingAction, ...]:
    """Return the domain's sensing actions of one-argument atoms, sorted by name.

    Each parameter but the observed one is filled with the first object of its
    type (the domain's constants, then the problem's objects, in their order);
    an untyped one with its value in the first ground action of that name
    (``ground``: ``(name, args)`` pairs, the problem's ground actions). An
    action with a parameter left unfilled, or observing something else than
    an atom of one parameter, is not listed.

    Args:
        domain: Domain text (read by the planner already: well formed).
        problem: Problem text.
        ground: The ground actions of the problem, ``(name, args)``.

    Returns:
        One entry for each observed atom of each such action.

    >>> domain = '''(define (domain d) (:types robot crate)
    ...   (:predicates (marked ?x - crate) (near ?r - robot ?x - crate))
    ...   (:action look-at :parameters (?r - robot ?x - crate)
    ...     :precondition (near ?r ?x) :observe (marked ?x)))'''
    >>> problem = "(define (problem p) (:domain d) (:objects me - robot a b - crate))"
    >>> [(a.step("b"), a.accepts) for a in sensing_actions(domain, problem)]
    [('look-at me b', frozenset({'crate'}))]
    """
    try:
        domain_items = _define(sexpr.parse_all(domain))
        problem_items = _define(sexpr.parse_all(problem))
    except sexpr.SExprError:
        return ()
    subtypes = _subtypes(_section(domain_items, ":types"))
    objects = [
        *_typed(_section(domain_items, ":constants")),
        *_typed(_section(problem_items, ":objects")),
    ]
    instances: dict[str, tuple[str, ...]] = {}
    for name, args in ground:
        instances.setdefault(name, tuple(args))
    out: list[SensingAction] = []
    for item in domain_items:
        if isinstance(item, list) and item[:1] == [":action"] and len(item) > 1:
            out += _of_action(item, subtypes, objects, instances)
    return tuple(sorted(out, key=lambda a: (a.name, a.predicate, a.position)))


def _of_action(
    action: list[sexpr.SExpr],
    subtypes: dict[str, set[str]],
    objects: Sequence[tuple[str, str]],
    instances: dict[str, tuple[str, ...]],
) -> list[SensingAction]:
    """Return the entries of one ``(:action ...)`` (see :func:`sensing_actions`)."""
    name = action[1]
    keys = dict(zip(action[2::2], action[3::2], strict=False))
    observed = keys.get(":observe")
    parameters = keys.get(":parameters", [])
    if not isinstance(name, str) or not isinstance(parameters, list):
        return []
    typed = _typed(parameters)
    variables = [v for v, _ in typed]
    atoms: list[sexpr.SExpr] = []
    if isinstance(observed, list):
        atoms = observed[1:] if observed[:1] == ["and"] else [observed]
    out = []
    for atom in atoms:
        if not (isinstance(atom, list) and len(atom) == 2):
            continue
        predicate, variable = atom
        if not isinstance(predicate, str) or variable not in variables:
            continue
        assert isinstance(variable, str)
        args: list[str | None] = []
        for i, (v, kind) in enumerate(typed):
            if v == variable:
                args.append(None)
                continue
            value = _fill(kind, i, subtypes, objects, instances.get(name))
            if value is None:
                break
            args.append(value)
        else:
            kind = dict(typed)[variable]
            accepts = None if kind == OBJECT else frozenset(subtypes.get(kind, {kind}))
            out.append(SensingAction(name, predicate, tuple(args), accepts))
    return out


def _fill(
    kind: str,
    position: int,
    subtypes: dict[str, set[str]],
    objects: Sequence[tuple[str, str]],
    instance: tuple[str, ...] | None,
) -> str | None:
    """Return the object a parameter other than the observed one is filled with."""
    if kind != OBJECT:
        kinds = subtypes.get(kind, {kind})
        return next((o for o, t in objects if t in kinds), None)
    if instance is not None and position < len(instance):
        return instance[position]
    return None


def _define(exprs: list[sexpr.SExpr]) -> list[sexpr.SExpr]:
    """Return the items of the text's ``(define ...)``, none if it has none."""
    for expr in exprs:
        if isinstance(expr, list) and expr[:1] == ["define"]:
            return expr[1:]
    return []


def _section(items: list[sexpr.SExpr], head: str) -> list[sexpr.SExpr]:
    """Return the items of the section ``(head ...)``, none if there is none."""
    for item in items:
        if isinstance(item, list) and item[:1] == [head]:
            return item[1:]
    return []


def _typed(items: Sequence[sexpr.SExpr]) -> list[tuple[str, str]]:
    """Return ``(name, type)`` for a typed list ``a b - t c`` (``object`` untyped).

    >>> _typed(["?r", "-", "robot", "?a", "?b", "-", "crate", "?c"])
    [('?r', 'robot'), ('?a', 'crate'), ('?b', 'crate'), ('?c', 'object')]
    """
    out: list[tuple[str, str]] = []
    names: list[str] = []
    i = 0
    while i < len(items):
        item = items[i]
        if item == "-" and i + 1 < len(items):
            kind = items[i + 1]
            out += [(n, kind if isinstance(kind, str) else OBJECT) for n in names]
            names = []
            i += 2
            continue
        if isinstance(item, str):
            names.append(item)
        i += 1
    return out + [(n, OBJECT) for n in names]


def _subtypes(types: Sequence[sexpr.SExpr]) -> dict[str, set[str]]:
    """Return each declared type -> itself and every type below it.

    >>> sorted(_subtypes(["box", "-", "thing", "crate"])["thing"])
    ['box', 'thing']
    """
    parent = dict(_typed(types))
    below: dict[str, set[str]] = {t: {t} for t in {*parent, *parent.values()}}
    for kind in parent:
        seen = set()
        up = parent.get(kind)
        while up is not None and up != OBJECT and up not in seen:
            seen.add(up)
            below.setdefault(up, {up}).add(kind)
            up = parent.get(up)
    return below
