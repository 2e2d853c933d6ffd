"""A Boolean (contingent) planning problem as the grounder reads it, without unified-planning.

The grounder (:mod:`planner.grounding.ground`) needs of a problem its objects by type, its
fluents, its actions' parameters, preconditions, effects and observed fluents, the atoms
true at the start, the hidden ones with their ``oneof`` and ``or`` constraints, and the goal.
:class:`LiftedProblem` holds exactly that: built from a unified-planning problem
(:mod:`planner.grounding.from_up`) or straight from PDDL text
(:mod:`planner.reading.lifted_builder`, which does not import unified-planning at all).

Expressions are tuples:

* ``("atom", fluent, args)``, each argument ``("o", object)``, ``("p", parameter)`` or
  ``("v", variable)``;
* ``("and", parts)``, ``("or", parts)``, ``("not", part)``, ``("imply", a, b)``,
  ``("iff", a, b)``, ``("=", argument, argument)``, ``("const", bool)``;
* ``("exists", variables, part)`` and ``("forall", variables, part)``, ``variables`` as
  ``(name, type)`` pairs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

#: An expression (see the module docstring).
Expr = tuple[Any, ...]
#: A ground atom: (fluent name, object names).
AtomKey = tuple[str, tuple[str, ...]]
#: A ground literal of a constraint: the atom and whether it is positive.
Literal = tuple[AtomKey, bool]

TRUE: Expr = ("const", True)
FALSE: Expr = ("const", False)


class GroundingError(ValueError):
    """The problem uses a feature the contingent planner does not support."""


@dataclass(frozen=True, slots=True)
class LiftedEffect:
    """``atom := value``, when ``condition`` holds, for each binding of ``forall``.

    Attributes:
        atom: an ``("atom", ...)`` expression.
        value: the value set.
        condition: the condition, or ``None`` for an unconditional effect.
        forall: the ``(variable, type)`` pairs the effect is quantified over.
    """

    atom: Expr
    value: bool
    condition: Expr | None = None
    forall: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True, slots=True)
class LiftedAction:
    """An action schema; a sensing action has ``observed`` (possibly with effects too).

    Attributes:
        name: its name as written.
        parameters: ``(name, type)`` pairs.
        preconditions: its preconditions (all must hold).
        effects: its effects, in order.
        observed: the expressions a sensing action observes; ``None`` for another action.
    """

    name: str
    parameters: tuple[tuple[str, str], ...]
    preconditions: tuple[Expr, ...]
    effects: tuple[LiftedEffect, ...]
    observed: tuple[Expr, ...] | None = None


@dataclass(frozen=True, slots=True)
class LiftedProblem:
    """A Boolean problem: classical, or contingent with hidden atoms and constraints.

    Attributes:
        name: the problem's name.
        objects: every object, in the order declared.
        objects_of: type name -> its objects (those of its subtypes too), in that order.
        fluents: every fluent's name, in the order declared.
        actions: the action schemas, in the order declared.
        init: the atoms set true at the start (hidden ones among them too).
        hidden: the hidden literals (of the constraints, and ``unknown`` ones).
        oneof: ``oneof`` constraints (exactly one literal holds).
        disjunctions: ``or`` constraints (one at least; ``unknown p`` is ``or(¬p, p)``).
        goals: the goal's parts (all must hold).

    Raises:
        ValueError: for an object of no listed type or a type listing an unknown object.
    """

    name: str
    objects: tuple[str, ...]
    objects_of: Mapping[str, tuple[str, ...]]
    fluents: tuple[str, ...]
    actions: tuple[LiftedAction, ...]
    init: frozenset[AtomKey]
    hidden: frozenset[Literal]
    oneof: tuple[tuple[Literal, ...], ...]
    disjunctions: tuple[tuple[Literal, ...], ...]
    goals: tuple[Expr, ...]

    def __post_init__(self) -> None:
        known = set(self.objects)
        for kind, members in self.objects_of.items():
            if not known.issuperset(members):
                raise ValueError(f"type {kind} lists objects the problem does not have")

    def objects_for(self, type_name: str) -> tuple[str, ...]:
        """Return the objects of ``type_name`` (every object for a type not listed)."""
        return self.objects_of.get(type_name, self.objects)


def show(expr: Expr) -> str:
    """Return an expression as unified-planning prints it.

    >>> show(("and", (("atom", "at", (("p", "r"),)), ("not", ("atom", "lit", ())))))
    '(at(r) and (not lit))'
    >>> show(("=", ("v", "x"), ("o", "r1")))
    '(x == r1)'
    """
    kind = expr[0]
    if kind in ("o", "p", "v"):
        return str(expr[1])
    if kind == "atom":
        args = ", ".join(show(a) for a in expr[2])
        return f"{expr[1]}({args})" if args else str(expr[1])
    if kind == "const":
        return "true" if expr[1] else "false"
    if kind == "not":
        return f"(not {show(expr[1])})"
    if kind in ("and", "or"):
        return "(" + f" {kind} ".join(show(e) for e in expr[1]) + ")"
    if kind in ("exists", "forall"):
        variables = ", ".join(f"{kind_} {name}" for name, kind_ in expr[1])
        return f"{kind.capitalize()} ({variables}) {show(expr[2])}"
    operator = {"=": "==", "imply": "->", "iff": "iff"}[kind]
    return f"({show(expr[1])} {operator} {show(expr[2])})"
