"""Property: every plan the planner returns validates on every world of random problems."""

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from unified_planning.model import ContingentProblem
from unified_planning.model.action import SensingAction
from unified_planning.shortcuts import (
    And,
    BoolType,
    Fluent,
    InstantaneousAction,
    Object,
    UserType,
)

from planner.solve import Status, solve
from planner.validation.validate import validate


def treasure_hunt(n: int, candidates: list[int], blind: list[int], noise: int):
    """A corridor of ``n`` cells; the treasure is in one of ``candidates``; ``look`` fails on
    ``blind`` cells; ``noise`` irrelevant unknown facts."""
    cell = UserType("cell")
    at = Fluent("at", BoolType(), c=cell)
    adj = Fluent("adj", BoolType(), a=cell, b=cell)
    treasure = Fluent("treasure", BoolType(), c=cell)
    camera = Fluent("camera", BoolType(), c=cell)
    rumour = Fluent("rumour", BoolType(), c=cell)
    dug = Fluent("dug", BoolType())
    cells = [Object(f"c{i}", cell) for i in range(n)]
    problem = ContingentProblem("hunt")
    for f in (at, adj, treasure, camera, rumour, dug):
        problem.add_fluent(f, default_initial_value=False)
    problem.add_objects(cells)
    move = InstantaneousAction("move", a=cell, b=cell)
    move.add_precondition(And(at(move.a), adj(move.a, move.b)))
    move.add_effect(at(move.a), False)
    move.add_effect(at(move.b), True)
    look = SensingAction("look", c=cell)
    look.add_precondition(And(at(look.c), camera(look.c)))
    look.add_observed_fluent(treasure(look.c))
    dig = InstantaneousAction("dig", c=cell)
    dig.add_precondition(And(at(dig.c), treasure(dig.c)))
    dig.add_effect(dug, True)
    problem.add_actions([move, look, dig])
    problem.set_initial_value(at(cells[0]), True)
    for i in range(n - 1):
        problem.set_initial_value(adj(cells[i], cells[i + 1]), True)
        problem.set_initial_value(adj(cells[i + 1], cells[i]), True)
    for i in range(n):
        if i not in blind:
            problem.set_initial_value(camera(cells[i]), True)
    problem.add_oneof_initial_constraint([treasure(cells[i]) for i in candidates])
    for i in range(noise):
        problem.add_unknown_initial_constraint(rumour(cells[i % n]))
    problem.add_goal(dug)
    return problem


@st.composite
def hunts(draw):
    n = draw(st.integers(2, 5))
    candidates = sorted(draw(st.sets(st.integers(0, n - 1), min_size=1, max_size=n)))
    blind = sorted(draw(st.sets(st.integers(0, n - 1), max_size=2)))
    noise = draw(st.integers(0, 2))
    return n, candidates, blind, noise


@settings(
    max_examples=12,
    deadline=None,
    derandomize=True,  # the same examples in every run: CI is not a lottery
    suppress_health_check=[HealthCheck.too_slow],
)
@given(hunts())
@example((5, [0, 1, 2, 3, 4], [0, 4], 0))  # unknowable: the search must give up in time
def test_returned_plans_validate_on_every_world(params):
    n, candidates, blind, noise = params
    problem = treasure_hunt(n, candidates, blind, noise)
    result = solve(problem, engine="pyperplan", timeout=60)
    unknowable = len([c for c in candidates if c in blind]) > 1
    if unknowable:
        # Two blind candidates can never be told apart: no conditional plan exists.
        assert result.status is Status.UNSOLVABLE
        return
    assert result.status is Status.SOLVED, result.message
    report = validate(result.task, result.plan)
    assert report.valid, report.failures[:3]
    assert report.reached == report.total_worlds == len(candidates) * 2 ** min(noise, n)
