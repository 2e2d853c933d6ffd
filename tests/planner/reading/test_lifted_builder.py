"""PDDL read without unified-planning grounds to the task its unified-planning problem does."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from planner.grounding.ground import ground, ground_lifted
from planner.reading.builder import build_problem
from planner.reading.lifted_builder import _simplified
from planner.reading.pddl import check_pair, make_environment

from ..cases import BENCH, WORLDS
from ..test_deep_plans import DOMAIN as CORRIDOR
from ..test_deep_plans import corridor
from ..test_sensing_effects import CLG_DOMAIN, DOMAIN, problem_text
from .test_builder import ALL, SAMPLE, SHIPPED

#: What the grounder reads of a task (its compiled tests aside).
FIELDS = (
    "atoms",
    "actions",
    "goal",
    "init",
    "hidden",
    "oneof",
    "disjunctions",
    "static_true",
)


def _same_task(domain_text: str, problem_text_: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pair = check_pair(domain_text, problem_text_)
        built = build_problem(pair.domain_text, pair.problem_text, make_environment())
    lifted = pair.lifted()
    assert (lifted is None) == (built is None), "the builders cover other texts"
    if lifted is None:
        return
    a, b = ground_lifted(lifted), ground(built)
    for field in FIELDS:
        assert getattr(a, field) == getattr(b, field), field


@pytest.mark.parametrize(
    ("domain", "problem"), SHIPPED + SAMPLE, ids=lambda p: f"{p.parent.name}/{p.name}"
)
def test_the_lifted_problem_grounds_as_the_built_one(
    domain: Path, problem: Path
) -> None:
    _same_task(domain.read_text(), problem.read_text())


@pytest.mark.slow
@pytest.mark.parametrize(
    ("domain", "problem"), ALL, ids=lambda p: f"{p.parent.name}/{p.name}"
)
def test_every_shared_pair_grounds_as_its_built_problem(
    domain: Path, problem: Path
) -> None:
    _same_task(domain.read_text(), problem.read_text())


@pytest.mark.parametrize("domain", [DOMAIN, CLG_DOMAIN], ids=["up-dialect", "clg"])
def test_sensing_with_effects_grounds_alike(domain: str) -> None:
    _same_task(domain, problem_text(3))


def test_a_deep_corridor_grounds_alike() -> None:
    _same_task(CORRIDOR, corridor(300, 100))


DOMAIN_TEMPLATE = """(define (domain d)
  (:requirements :strips :typing :conditional-effects :negative-preconditions
   :equality :existential-preconditions :universal-preconditions)
  (:types room item - object big - item)
  (:constants hall - room)
  (:predicates (at ?r - room) (has ?i - item) (lit ?r - room) (p))
  (:action act
    :parameters (?r - room ?i - item)
    :precondition PRE
    :effect EFFECT))
"""

PROBLEM = """(define (problem q)
  (:domain d)
  (:objects r1 r2 - room box - item crate - big)
  (:init (at hall) INIT)
  (:goal GOAL))
"""


@pytest.mark.parametrize(
    "pre, effect, init, goal",
    [
        (
            "(and (at ?r) (not (lit ?r)))",
            "(and (lit ?r) (not (at ?r)))",
            "",
            "(lit r1)",
        ),
        (
            "(or (at ?r) (exists (?x - room) (lit ?x)))",
            "(has ?i)",
            "(lit r2)",
            "(has crate)",
        ),
        ("(forall (?x - room) (imply (lit ?x) (at ?x)))", "(p)", "", "(and (p) (p))"),
        (
            "(and)",
            "(when (and (at ?r) (and (at ?r) (p))) (lit ?r))",
            "(p)",
            "(lit hall)",
        ),
        ("(= ?r hall)", "(when (or (p) (not (p))) (has ?i))", "", "(has box)"),
        ("(not (= ?r hall))", "(when (and (p) (not (p))) (has ?i))", "", "(not (p))"),
        ("(at ?r)", "(forall (?x - item) (when (at ?r) (has ?x)))", "", "(has box)"),
        ("(at ?r)", "(when (imply (p) (at ?r)) (lit ?r))", "", "(lit hall)"),
    ],
)
def test_formulas_and_effects_ground_alike(pre, effect, init, goal) -> None:  # type: ignore[no-untyped-def]
    domain = DOMAIN_TEMPLATE.replace("PRE", pre).replace("EFFECT", effect)
    problem = PROBLEM.replace("INIT", init).replace("GOAL", goal)
    _same_task(domain, problem)
    assert check_pair(domain, problem).lifted() is not None


@pytest.mark.parametrize(
    "pre, why",
    [
        ("(at ?i)", "an argument its parameter's type does not take"),
        ("(at ?r ?r)", "a wrong arity"),
        ("(= ?r ?i)", "an equality of types with no common ancestor"),
        ("(at ?nobody)", "an unknown parameter"),
        ("(exists () (p))", "a quantifier of no variable"),
    ],
)
def test_what_unified_planning_would_refuse_is_left_to_it(pre: str, why: str) -> None:
    domain = DOMAIN_TEMPLATE.replace("PRE", pre).replace("EFFECT", "(p)")
    problem = PROBLEM.replace("INIT", "").replace("GOAL", "(p)")
    assert check_pair(domain, problem).lifted() is None, why


def test_a_when_condition_is_simplified_as_unified_planning_simplifies() -> None:
    p, q = ("atom", "p", ()), ("atom", "q", ())
    assert _simplified(("and", (p, ("not", ("not", p))))) == p
    assert _simplified(("or", (("const", False), q, q))) == ("or", (q, q))[1][0]
    assert _simplified(("imply", ("const", True), q)) == q
    assert _simplified(("=", ("o", "a"), ("o", "b"))) == ("const", False)


def test_the_shipped_worlds_are_read_without_unified_planning() -> None:
    for domain, problem in SHIPPED:
        pair = check_pair(domain.read_text(), problem.read_text())
        assert pair.lifted() is not None, problem


def test_the_bench_folder_is_there() -> None:
    assert (BENCH / "INDEX.md").is_file() and (WORLDS / "suitcase").is_dir()
