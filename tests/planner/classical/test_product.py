import pytest

from planner import formula as fm
from planner.belief.factored import initial_worlds
from planner.classical.calls import CallStatus, ClassicalPlanner, Query
from planner.classical.product import ProductError, WorldProduct, world_of
from planner.grounding.ground import ground
from planner.reading.pddl import read_problem

from ..cases import BENCH, WORLDS


def planner_for(domain, problem, engine="fast-downward", **kw):
    up_problem = read_problem(domain, problem)
    task = ground(up_problem)
    return ClassicalPlanner(up_problem, task, engine, **kw), task


def reaches(task, state, plan, goal=None):
    test = task.goal_test if goal is None else fm.compile_test(goal)
    for index in plan:
        action = task.actions[index]
        if not action.test(state):
            return False
        state = action.apply(state)
    return test(state)


def test_one_call_plans_many_worlds_each_with_its_own_plan():
    planner, task = planner_for(
        BENCH / "colorballs/colorballs-02-2/d.pddl",
        BENCH / "colorballs/colorballs-02-2/p.pddl",
    )
    worlds = initial_worlds(task)[:12]
    results = planner.solve([Query(w) for w in worlds], timeout=60)
    assert planner.calls == 2  # one product per core, not one call per world
    assert all(r.status is CallStatus.SOLVED for r in results)
    # Results come back in query order: each plan works from its own world.
    assert all(reaches(task, w, r.plan) for w, r in zip(worlds, results, strict=True))
    assert len({r.plan for r in results}) > 1


def test_product_calls_agree_with_single_calls_on_solvability():
    planner, task = planner_for(
        WORLDS / "coffee/domain.pddl", WORLDS / "coffee/problem.pddl"
    )
    single, _ = planner_for(
        WORLDS / "coffee/domain.pddl", WORLDS / "coffee/problem.pddl", product=1
    )
    worlds = initial_worlds(task)
    queries = [Query(w) for w in worlds] * 3
    together = planner.solve(queries, timeout=60)
    alone = single.solve(queries, timeout=60)
    assert [r.status for r in together] == [r.status for r in alone]
    assert single.calls == len(queries) > planner.calls


def test_an_unsolvable_world_is_found_by_halving_and_the_others_keep_their_plans():
    planner, task = planner_for(
        WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl"
    )
    world = initial_worlds(task)[0]
    near = [i for i, (name, _) in enumerate(task.atoms) if name == "near"]
    never = fm.conjoin(fm.atom(i) for i in near)  # near two suitcases at once
    queries = [Query(world)] * 5 + [Query(world, never)] + [Query(world)] * 2
    results = planner.solve(queries, timeout=60)
    statuses = [r.status for r in results]
    assert statuses[5] in (CallStatus.UNSOLVABLE, CallStatus.GAVE_UP)
    assert all(s is CallStatus.SOLVED for i, s in enumerate(statuses) if i != 5)
    assert all(reaches(task, world, r.plan) for i, r in enumerate(results) if i != 5)


def test_custom_goals_are_planned_per_world():
    planner, task = planner_for(
        WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl"
    )
    world = initial_worlds(task)[0]
    near = [i for i, (name, _) in enumerate(task.atoms) if name == "near"]
    goals = [fm.atom(i) for i in near]
    results = planner.solve([Query(world, g) for g in goals], timeout=60)
    assert all(r.status is CallStatus.SOLVED for r in results)
    for goal, result in zip(goals, results, strict=True):
        assert reaches(task, world, result.plan, goal)


def test_product_size_is_bounded_by_the_grounding():
    planner, task = planner_for(
        BENCH / "localize/localize5/d.pddl", BENCH / "localize/localize5/p.pddl"
    )
    assert 1 <= planner.product <= 4000 // len(task.atoms)
    with pytest.raises(ValueError, match="product size"):
        planner_for(
            WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl", product=0
        )


def test_the_product_names_each_step_by_its_world():
    assert world_of(["b", "world__12"]) == (12, ("b",))
    with pytest.raises(ProductError):
        world_of(["b", "c"])


def test_numeric_problems_have_no_product():
    from unified_planning.shortcuts import Fluent, IntType, Problem

    problem = Problem("numeric")
    problem.add_fluent(Fluent("count", IntType()), default_initial_value=0)
    with pytest.raises(ProductError, match="not Boolean"):
        WorldProduct(problem)
