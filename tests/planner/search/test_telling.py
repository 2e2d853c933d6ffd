"""Information-directed sensing positions (planner.search.telling) for a stuck walk."""

from __future__ import annotations

import pytest

from planner.belief.factored import initial_belief
from planner.grounding.ground import GroundTask, ground
from planner.reading.pddl import read_problem, read_problem_text
from planner.search.telling import Telling, information, outcome_reads
from planner.solve import Status, solve
from planner.validation.validate import validate

from ..cases import BENCH

# A corridor c0 .. c4 with a door into c4; a light switch can be sensed at c1 (one step
# away), the door only at c3. The nearest informative sensing tells nothing about the door.
DOMAIN = """(define (domain door) (:requirements :strips :typing :contingent)
  (:types cell) (:constants c0 c1 c2 c3 - cell)
  (:predicates (at ?c - cell) (next ?a ?b - cell) (light) (open) (inside))
  (:action move :parameters (?a ?b - cell) :precondition (and (at ?a) (next ?a ?b))
    :effect (and (not (at ?a)) (at ?b)))
  (:action check-light :parameters () :precondition (at c1) :observe (light))
  (:action peek :parameters () :precondition (at c3) :observe (open))
  (:action enter :parameters () :precondition (and (at c3) (open)) :effect (inside))
  (:action force :parameters () :precondition (and (at c3) (not (open)))
    :effect (inside)))"""
PROBLEM = """(define (problem p) (:domain door)
  (:init (at c0) (next c0 c1) (next c1 c2) (next c2 c3) (next c1 c0) (next c2 c1)
    (next c3 c2) (unknown (light)) (unknown (open)))
  (:goal (inside)))"""


def door() -> GroundTask:
    return ground(read_problem_text(DOMAIN, PROBLEM))


def _mask(task: GroundTask, *atoms: tuple) -> int:
    m = 0
    for a in atoms:
        m |= 1 << task.atoms.index(a)
    return m


def test_the_sensing_that_tells_about_the_target_is_chosen_not_the_nearest() -> None:
    task = door()
    b = initial_belief(task)
    where = Telling(task).where(b, _mask(task, ("open", ())))
    assert where is not None
    assert [a.label for a in where.way] == ["move c0 c1", "move c1 c2", "move c2 c3"]
    assert where.sensing.label == "peek"


def test_an_independent_outcome_carries_no_information() -> None:
    task = door()
    b = initial_belief(task)
    check_light = task.actions[task.by_label["check-light"]]
    peek = task.actions[task.by_label["peek"]]
    open_ = _mask(task, ("open", ()))
    assert information(b, check_light, open_) == 0.0
    assert information(b, peek, open_) == pytest.approx(1.0)


def test_nothing_is_returned_when_no_sensing_tells_about_the_target() -> None:
    task = door()
    b = initial_belief(task)
    inside = _mask(task, ("inside", ()))  # known false: nothing to learn
    assert Telling(task).where(b, inside) is None


def test_a_discount_outside_zero_to_one_is_refused() -> None:
    with pytest.raises(ValueError, match="discount"):
        Telling(door(), discount=0.0)


@pytest.mark.skipif(not (BENCH / "wumpus").is_dir(), reason="no shared benchmark set")
def test_wumpus_senses_where_the_stench_reads_the_blocking_diagonal() -> None:
    folder = BENCH / "wumpus" / "wumpus10"
    task = ground(read_problem(folder / "d.pddl", folder / "p.pddl"))
    b = initial_belief(task)
    target = _mask(task, ("safe", ("p9-10",)))
    where = Telling(task).where(b, target)
    assert where is not None
    # The stench or breeze it senses reads the last diagonal's cells, not another one's.
    factor = next(f.mask for f in b.factors if f.mask & target)
    assert outcome_reads(b, where.sensing) & factor
    result = solve(read_problem(folder / "d.pddl", folder / "p.pddl"))
    assert result.status is Status.SOLVED and result.classical_calls == 0
    assert validate(result.task, result.plan).valid
