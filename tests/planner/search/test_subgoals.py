"""Independent goal atoms planned one at a time (planner.search.subgoals, and the search's use)."""

from __future__ import annotations

import json
import time

import pytest

from planner import node_to_json
from planner.belief.factored import initial_belief, initial_worlds, known_true_mask
from planner.classical.engines import Query
from planner.classical.script import ScriptedEngine, breadth_first
from planner.formula import atom
from planner.grounding.ground import ground
from planner.plan import plan_stats
from planner.reading.pddl import read_problem
from planner.search.conditional import ConditionalSearch, SearchLimits
from planner.search.subgoals import serial_goals
from planner.validation.validate import validate

# Two balls in a corridor, each in one of three cells with one of two colours; a ball is
# delivered by carrying it to the bin of its colour (colorballs, small).
DOMAIN = """
(define (domain balls)
  (:requirements :strips :typing :contingent :conditional-effects)
  (:types cell ball col)
  (:predicates (at ?c - cell) (ball-at ?b - ball ?c - cell) (next ?a ?c - cell)
    (holding ?b - ball) (colour ?b - ball ?k - col) (bin ?c - cell ?k - col)
    (delivered ?b - ball))
  (:action move
    :parameters (?a ?c - cell)
    :precondition (and (at ?a) (next ?a ?c))
    :effect (and (not (at ?a)) (at ?c)))
  (:action look
    :parameters (?b - ball ?c - cell)
    :precondition (at ?c)
    :observe (ball-at ?b ?c))
  (:action look-colour
    :parameters (?b - ball ?k - col)
    :precondition (holding ?b)
    :observe (colour ?b ?k))
  (:action pickup
    :parameters (?b - ball ?c - cell)
    :precondition (and (at ?c) (ball-at ?b ?c))
    :effect (and (holding ?b) (not (ball-at ?b ?c))))
  (:action drop
    :parameters (?b - ball ?k - col ?c - cell)
    :precondition (and (holding ?b) (colour ?b ?k) (at ?c) (bin ?c ?k))
    :effect (delivered ?b)))
"""

PROBLEM = """
(define (problem balls-2)
  (:domain balls)
  (:objects c1 c2 c3 c4 - cell b1 b2 - ball red blue - col)
  (:init (at c1) (next c1 c2) (next c2 c1) (next c2 c3) (next c3 c2) (next c3 c4)
    (next c4 c3) (bin c1 red) (bin c4 blue)
    (oneof (ball-at b1 c2) (ball-at b1 c3) (ball-at b1 c4))
    (oneof (ball-at b2 c2) (ball-at b2 c3) (ball-at b2 c4))
    (oneof (colour b1 red) (colour b1 blue))
    (oneof (colour b2 red) (colour b2 blue)))
  (:goal (and (delivered b1) (delivered b2))))
"""


def _task(tmp_path, domain=DOMAIN, problem=PROBLEM):
    (tmp_path / "d.pddl").write_text(domain)
    (tmp_path / "p.pddl").write_text(problem)
    return ground(read_problem(tmp_path / "d.pddl", tmp_path / "p.pddl"))


def _search(task, **limits):
    engine = ScriptedEngine(breadth_first(task), product=4)
    return ConditionalSearch(
        task, engine, SearchLimits(deadline=time.monotonic() + 60, **limits)
    )


def _atom(task, name, *args):
    return task.atoms.index((name, args))


def test_independent_goal_atoms_are_serial(tmp_path):
    task = _task(tmp_path)
    assert serial_goals(task) == (
        _atom(task, "delivered", "b1"),
        _atom(task, "delivered", "b2"),
    )


@pytest.mark.parametrize(
    ("old", "new", "why"),
    [
        (
            "(oneof (colour b2 red) (colour b2 blue)))",
            "(oneof (colour b2 red) (colour b2 blue))"
            " (or (colour b1 red) (colour b2 red)))",
            "a constraint links the two balls' colours",
        ),
    ],
)
def test_goal_atoms_that_interact_are_planned_together(tmp_path, old, new, why):
    domain, problem = DOMAIN, PROBLEM
    if old in domain:
        domain = domain.replace(old, new)
    else:
        assert old in problem
        problem = problem.replace(old, new)
    assert serial_goals(_task(tmp_path, domain, problem)) is None, why


SPILL = (
    ":effect (delivered ?b))\n  (:action spill :parameters (?b - ball)"
    " :precondition (delivered ?b) :effect (not (delivered ?b))))"
)


def test_a_goal_atom_that_can_be_undone_stays_in_the_later_walks_goal(tmp_path):
    task = _task(tmp_path, DOMAIN.replace(":effect (delivered ?b)))", SPILL))
    b1, b2 = _atom(task, "delivered", "b1"), _atom(task, "delivered", "b2")
    assert serial_goals(task) == (b1, b2)
    search = _search(task)
    # Where b2 is the target, b1 (known delivered there) is planned for as well.
    assert search.targets.goal(b2) == ("and", (atom(b1), atom(b2)))
    assert search.targets.goal(b1) == atom(b1)
    plan = search.run(initial_worlds(task))
    report = validate(task, plan)
    assert report.valid and report.checked == report.total_worlds == 36


def test_goal_atoms_no_hidden_atom_bears_on_are_planned_together(tmp_path):
    known = PROBLEM.replace(
        "(oneof (ball-at b1 c2) (ball-at b1 c3) (ball-at b1 c4))", "(ball-at b1 c2)"
    ).replace("(oneof (colour b1 red) (colour b1 blue))", "(colour b1 red)")
    assert serial_goals(_task(tmp_path, problem=known)) is None


def test_the_walk_for_the_first_ball_senses_nothing_of_the_second(tmp_path):
    task = _task(tmp_path)
    search = _search(task)
    belief = initial_belief(task)
    world = belief.last()
    target = search.targets.of(belief)
    assert target == _atom(task, "delivered", "b1")
    guide = breadth_first(task)(Query(world, atom(target))).plan
    steps, end = search.trace(belief, world, guide, 0)
    sensed = [a.label for _, a, others, _ in steps if others]
    assert sensed and all(" b1" in label for label in sensed)
    assert end[0] == "open"  # b1 is delivered there; the rest is planned anew
    assert known_true_mask(end[1]) >> target & 1


def test_serial_goals_share_the_second_balls_plan(tmp_path):
    task = _task(tmp_path)
    serial = _search(task).run(initial_worlds(task))
    together = _search(task, serial=False).run(initial_worlds(task))
    for plan in (serial, together):
        report = validate(task, plan)
        assert report.valid and report.checked == report.total_worlds == 36
    assert plan_stats(serial).nodes < plan_stats(together).nodes


def test_serial_plans_are_the_same_byte_for_byte(tmp_path):
    task = _task(tmp_path)
    texts = {
        json.dumps(node_to_json(_search(task).run(initial_worlds(task))))
        for _ in range(2)
    }
    assert len(texts) == 1


# The first goal atom can be reached without sensing by spending the one token that the
# second needs (and it is the breadth-first engine's first choice); reaching both takes
# sensing h1 instead.
TOKEN_DOMAIN = """
(define (domain token)
  (:requirements :strips :contingent)
  (:predicates (token) (h1) (h2) (done1) (done2))
  (:action one-spending
    :parameters ()
    :precondition (and (token))
    :effect (and (done1) (not (token))))
  (:action sense1
    :parameters ()
    :observe (h1))
  (:action sense2
    :parameters ()
    :observe (h2))
  (:action one-a
    :parameters ()
    :precondition (and (h1))
    :effect (and (done1)))
  (:action one-b
    :parameters ()
    :precondition (and (not (h1)))
    :effect (and (done1)))
  (:action two-a
    :parameters ()
    :precondition (and (token) (h2))
    :effect (and (done2)))
  (:action two-b
    :parameters ()
    :precondition (and (token) (not (h2)))
    :effect (and (done2))))
"""

TOKEN_PROBLEM = """
(define (problem token-1)
  (:domain token)
  (:init (token) (unknown (h1)) (unknown (h2)))
  (:goal (and (done1) (done2))))
"""


def test_when_one_goal_atom_at_a_time_fails_the_whole_goal_is_planned(tmp_path):
    task = _task(tmp_path, TOKEN_DOMAIN, TOKEN_PROBLEM)
    assert serial_goals(task) is not None
    search = _search(task)
    plan = search.run(initial_worlds(task))
    assert validate(task, plan).valid
    assert search.targets.whole  # the serial walks failed, the whole goal's plan did not
