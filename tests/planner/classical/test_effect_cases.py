"""Conditional effects handed to the engine as cases: localize's ``checking``."""

from planner.classical.effect_cases import base_name, split_cases
from planner.reading.pddl import read_problem
from planner.solve import Status, solve
from planner.validation.validate import validate

from ..cases import BENCH

LOCALIZE = BENCH / "localize/localize3"


def test_checking_becomes_one_plain_case_per_cell_plus_the_no_op_cases():
    problem = read_problem(LOCALIZE / "d.pddl", LOCALIZE / "p.pddl")
    checking = problem.action("checking")
    cells = len({e.condition for e in checking.effects if e.is_conditional()})
    cases = split_cases(checking)
    assert len(cases) == cells + 2  # (ok) already true; or at no listed cell
    assert {base_name(c.name) for c in cases} == {"checking"}
    assert all(not e.is_conditional() for c in cases for e in c.effects)
    sense = problem.action("sense-up")
    assert split_cases(sense) == [sense]  # no conditional effects: kept as it is


def test_localize_is_solved_through_the_cases_and_validates():
    result = solve(read_problem(LOCALIZE / "d.pddl", LOCALIZE / "p.pddl"), timeout=60)
    assert result.status is Status.SOLVED, result.message
    assert validate(result.task, result.plan).valid
