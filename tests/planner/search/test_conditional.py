"""The conditional search's walk: sensing on the way, and the choice of guide."""

from __future__ import annotations

import time

import pytest

from planner.belief.factored import initial_belief, initial_worlds
from planner.classical.calls import CallResult, CallStatus, ClassicalPlanner, Query
from planner.grounding.ground import ground
from planner.reading.pddl import read_problem
from planner.search.conditional import ConditionalSearch, SearchLimits
from planner.search.sharing import SharedNodes
from planner.validation.validate import validate

from ..cases import BENCH

DOMAIN = """
(define (domain corridor)
  (:requirements :strips :typing :contingent)
  (:types cell)
  (:predicates (at ?c - cell) (ball-at ?c - cell) (next ?a ?b - cell) (holding) (lamp))
  (:action move
    :parameters (?a ?b - cell)
    :precondition (and (at ?a) (next ?a ?b))
    :effect (and (not (at ?a)) (at ?b)))
  (:action look
    :parameters (?c - cell)
    :precondition (at ?c)
    :observe (ball-at ?c))
  (:action check-lamp
    :parameters ()
    :observe (lamp))
  (:action pickup
    :parameters (?c - cell)
    :precondition (and (at ?c) (ball-at ?c))
    :effect (holding)))
"""

PROBLEM = """
(define (problem corridor-5)
  (:domain corridor)
  (:objects c1 c2 c3 c4 c5 - cell)
  (:init (at c1) (next c1 c2) (next c2 c3) (next c3 c4) (next c4 c5)
    (unknown (lamp))
    (oneof (ball-at c2) (ball-at c3) (ball-at c4) (ball-at c5)))
  (:goal (holding)))
"""


@pytest.fixture
def corridor(tmp_path):
    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM)
    problem = read_problem(tmp_path / "d.pddl", tmp_path / "p.pddl")
    task = ground(problem)
    return problem, task


def _search(problem, task, **limits):
    classical = ClassicalPlanner(problem, task, "pyperplan")
    return ConditionalSearch(
        task, classical, SearchLimits(deadline=time.monotonic() + 60, **limits)
    )


def _far_world_and_guide(task):
    """The world with the ball in c5, and its classical plan (walk to c5, pick it up)."""
    ball_c5 = task.atoms.index(("ball-at", ("c5",)))
    world = next(w for w in initial_worlds(task) if w >> ball_c5 & 1)
    labels = ["move c1 c2", "move c2 c3", "move c3 c4", "move c4 c5", "pickup c5"]
    return world, tuple(task.by_label[label] for label in labels)


def test_the_walk_senses_the_cells_it_passes(corridor):
    problem, task = corridor
    search = _search(problem, task)
    belief = initial_belief(task)
    world, guide = _far_world_and_guide(task)
    steps, end = search.trace(belief, world, guide, 0)
    sensed = [action.label for _, action, others, _ in steps if others]
    # The ball is looked for in every cell on the way; the lamp, which no step needs and
    # which tells nothing about the ball, is never checked. Once c2-c4 are empty the ball
    # is known to be in c5, so c5 is not looked at either.
    assert sensed == ["look c2", "look c3", "look c4"]
    assert end == ("node", end[1]) and end[1] is not None


def test_without_passing_sensing_the_walk_senses_only_what_it_needs(corridor):
    problem, task = corridor
    search = _search(problem, task, passing=False)
    belief = initial_belief(task)
    world, guide = _far_world_and_guide(task)
    steps, _ = search.trace(belief, world, guide, 0)
    assert [a.label for _, a, others, _ in steps if others] == ["look c5"]


def test_the_corridor_plan_sweeps_once_and_validates(corridor):
    problem, task = corridor
    search = _search(problem, task)
    plan = search.run(initial_worlds(task))
    assert validate(task, plan).valid
    # A sweep: no cell is looked at twice on any branch, and c5 never needs a look.
    labels = []
    node = plan
    while node is not None:
        labels.append(node.action)
        if hasattr(node, "branches"):
            ok, node = node.branch((False,))
            assert ok
        else:
            node = node.next
    looks = [x for x in labels if x.startswith("look")]
    assert looks == sorted(set(looks)) and "look c5" not in looks
    assert "check-lamp" not in labels


def _result(seconds: float) -> CallResult:
    return CallResult(CallStatus.SOLVED, (), "", seconds)


def test_products_that_do_not_pay_shrink(corridor):
    problem, task = corridor
    classical = ClassicalPlanner(
        problem, task, "pyperplan", product=16, adaptive_by_time=True
    )
    start = classical.product
    # Products are judged against single calls; before one has been timed, nothing moves.
    assert not classical._learn(8, 2.4, [_result(0.3)] * 8)
    assert not classical._learn(1, 0.3, [_result(0.3)])
    assert not classical._learn(8, 0.8, [_result(0.1)] * 8)
    assert classical.product == start  # a third of a single call per world: keep
    assert not classical._learn(8, 8.0, [CallResult(CallStatus.GAVE_UP)] * 8)
    assert classical.product == start  # a failed product was halved inside: no lesson
    assert classical._learn(8, 2.4, [_result(0.3)] * 8)
    assert classical.product == 4  # as dear as single calls: halve below that size
    assert not classical._learn(8, 2.4, [_result(0.3)] * 8)
    assert classical.product == 4  # a product started before the lesson changes nothing
    classical._learn(2, 0.2, [_result(0.1)] * 2)
    assert classical.product == 4  # never grown back


def test_without_the_flag_the_clock_changes_no_product(corridor):
    problem, task = corridor
    classical = ClassicalPlanner(problem, task, "pyperplan", product=16)
    start = classical.product
    assert not classical._learn(1, 0.3, [_result(0.3)])
    assert not classical._learn(8, 24.0, [_result(3.0)] * 8)
    assert classical.product == start


def test_a_batch_is_regrouped_when_its_first_products_do_not_pay(corridor):
    problem, task = corridor
    classical = ClassicalPlanner(
        problem, task, "pyperplan", product=4, adaptive_by_time=True
    )
    classical._singles = [
        0.001,
        1,
    ]  # single calls are (pretend) a thousand times cheaper
    worlds = initial_worlds(task)
    results = classical.solve([Query(w) for w in worlds * 4], timeout=60)
    assert all(r.status is CallStatus.SOLVED for r in results)
    # 16 queries: the first two products of 4 (one per core) did not pay, so the rest of the
    # batch ran in products of 2 or alone.
    assert classical.product < 4
    assert classical.calls > 4


@pytest.mark.skipif(not (BENCH / "wumpus").is_dir(), reason="no shared benchmark set")
def test_the_quick_rejection_of_reuse_candidates_changes_no_plan(monkeypatch) -> None:
    import json

    from planner import node_to_json
    from planner import solve as solve_problem

    folder = BENCH / "wumpus" / "wumpus07"
    problem = read_problem(folder / "d.pddl", folder / "p.pddl")
    quick = json.dumps(node_to_json(solve_problem(problem).plan))
    monkeypatch.setattr(SharedNodes, "fails_early", lambda self, node, b: False)
    checked = json.dumps(node_to_json(solve_problem(problem).plan))
    assert quick == checked
