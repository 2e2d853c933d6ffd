"""Ambiguity becomes information gathering: the contingent sub-problem of a Find.

When Find answers Ambiguous for a definite description ("the cup of coffee" and two
white cups in view), the candidates become objects of a small contingent problem:
the unobserved predicate is a hidden fluent with a ``oneof`` over the candidates
(a definite description denotes exactly one of them), each skill able to measure the
predicate's attribute is a sensing action, and the goal is to stand near the
candidate for which it holds (seed 001, Section 1).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


@dataclass(frozen=True, slots=True)
class SubProblem:
    """The PDDL text of one disambiguation problem.

    Attributes:
        domain: Domain text.
        problem: Problem text.
        predicate: The hidden predicate.
        candidates: The candidate symbols, in the order of Find's ranking.
    """

    domain: str
    problem: str
    predicate: str
    candidates: tuple[str, ...]


def _check_name(kind: str, name: str) -> None:
    if not _NAME.match(name):
        raise ValueError(f"{kind} {name!r} is not a PDDL name")


def identify_problem(
    predicate: str,
    candidates: Sequence[str],
    sensing: Sequence[str],
    move: str | None = "gonear",
) -> SubProblem:
    """Return the contingent problem "get near the candidate for which ``predicate`` holds".

    Args:
        predicate: The unobserved predicate that tells the candidates apart.
        candidates: Symbols of the candidates (two or more).
        sensing: Names of the sensing actions that can observe the predicate.
        move: Name of the action that brings the robot near an object (the sensing
            actions need it), or None if sensing works from anywhere.

    Returns:
        The sub-problem.

    Raises:
        ValueError: On fewer than two candidates, no sensing action, or a name that
            is not a PDDL name.

    >>> sub = identify_problem("coffee", ["k0", "k1"], ["smell"])
    >>> "(oneof (coffee k0) (coffee k1))" in sub.problem
    True
    """
    if len(candidates) < 2 or len(set(candidates)) != len(candidates):
        raise ValueError(f"need two or more distinct candidates, got {candidates}")
    if not sensing:
        raise ValueError(f"no sensing action can observe {predicate!r}")
    for kind, names in (
        ("predicate", [predicate]),
        ("candidate", candidates),
        ("action", [*sensing, *([move] if move else [])]),
    ):
        for name in names:
            _check_name(kind, name)
    actions = []
    near = "(near ?c)" if move else ""
    if move:
        actions.append(
            f"  (:action {move}\n    :parameters (?c - candidate)\n"
            "    :effect (and (near ?c) (forall (?d - candidate)"
            " (when (not (= ?d ?c)) (not (near ?d))))))"
        )
    for action in sensing:
        pre = f"\n    :precondition {near}" if near else ""
        actions.append(
            f"  (:action {action}\n    :parameters (?c - candidate){pre}\n"
            f"    :observe ({predicate} ?c))"
        )
    domain = (
        "(define (domain identify)\n"
        "  (:requirements :strips :typing :conditional-effects :contingent)\n"
        "  (:types candidate)\n"
        f"  (:predicates ({predicate} ?c - candidate) (near ?c - candidate))\n"
        + "\n".join(actions)
        + ")\n"
    )
    oneof = " ".join(f"({predicate} {c})" for c in candidates)
    goal = f"(and ({predicate} ?c) (near ?c))" if move else f"({predicate} ?c)"
    problem = (
        "(define (problem identify-1)\n  (:domain identify)\n"
        f"  (:objects {' '.join(candidates)} - candidate)\n"
        f"  (:init (oneof {oneof}))\n"
        f"  (:goal (exists (?c - candidate) {goal})))\n"
    )
    return SubProblem(domain, problem, predicate, tuple(candidates))


def witness(sub: SubProblem, observations: Mapping[str, bool]) -> str | None:
    """Return the candidate the observations single out, or None if they do not.

    One observed true atom names it; otherwise, by the ``oneof``, the only candidate
    not observed false.

    >>> sub = identify_problem("coffee", ["k0", "k1"], ["smell"])
    >>> witness(sub, {"coffee k0": False})
    'k1'
    >>> witness(sub, {}) is None
    True
    """
    true = [c for c in sub.candidates if observations.get(f"{sub.predicate} {c}")]
    if len(true) == 1:
        return true[0]
    if true:
        return None  # contradicts the oneof: more than one holds
    open_ = [
        c for c in sub.candidates if observations.get(f"{sub.predicate} {c}") is None
    ]
    return open_[0] if len(open_) == 1 else None
