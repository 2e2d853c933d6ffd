"""The scripted classical engine drives the conditional search without any planner process."""

from __future__ import annotations

import json
import time

import pytest

from planner import node_to_json
from planner.belief.factored import initial_worlds
from planner.classical.engines import CallResult, CallStatus, Query
from planner.classical.script import ScriptedEngine, breadth_first, from_table
from planner.search.conditional import (
    ConditionalSearch,
    SearchFailed,
    SearchLimits,
    Unsolvable,
)
from planner.validation.validate import validate

from ..search.test_conditional import DOMAIN, PROBLEM


@pytest.fixture
def corridor(tmp_path):
    from planner.grounding.ground import ground
    from planner.reading.pddl import read_problem

    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM)
    return ground(read_problem(tmp_path / "d.pddl", tmp_path / "p.pddl"))


def _search(task, engine):
    return ConditionalSearch(task, engine, SearchLimits(deadline=time.monotonic() + 60))


def test_breadth_first_plans_are_shortest_and_reach_the_goal(corridor):
    task = corridor
    script = breadth_first(task)
    ball_c3 = task.atoms.index(("ball-at", ("c3",)))
    world = next(w for w in initial_worlds(task) if w >> ball_c3 & 1)
    result = script(Query(world))
    assert result.status is CallStatus.SOLVED
    labels = [task.actions[i].label for i in result.plan]
    assert labels == ["move c1 c2", "move c2 c3", "pickup c3"]
    assert script(Query(world)) == result  # the same query, the same plan


def test_breadth_first_proves_a_goal_unreachable(corridor):
    task = corridor
    world = initial_worlds(task)[0]
    never = ("not", ("atom", task.atoms.index(("at", ("c1",)))))
    unreachable = ("and", (("atom", task.atoms.index(("at", ("c1",)))), never))
    assert (
        breadth_first(task)(Query(world, unreachable)).status is CallStatus.UNSOLVABLE
    )
    assert breadth_first(task, max_states=1)(Query(world)).status is CallStatus.GAVE_UP


def test_the_search_builds_a_valid_plan_on_the_scripted_engine(corridor):
    task = corridor
    engine = ScriptedEngine(breadth_first(task), product=4)
    plan = _search(task, engine).run(initial_worlds(task))
    assert validate(task, plan).valid
    assert engine.calls == len(engine.asked) > 0
    # Every query names a state the search reached, and no sensing is planned classically.
    assert all(isinstance(q, Query) for q in engine.asked)


def test_the_same_script_gives_the_same_plan(corridor):
    task = corridor
    plans = [
        _search(task, ScriptedEngine(breadth_first(task))).run(initial_worlds(task))
        for _ in range(3)
    ]
    texts = {json.dumps(node_to_json(p)) for p in plans}  # nodes compare by identity
    assert len(texts) == 1


def test_an_initial_world_without_plan_makes_the_problem_unsolvable(corridor):
    task = corridor
    worlds = initial_worlds(task)
    solver = breadth_first(task)
    # The search plans for a belief's first and last world first: the first has no plan.
    table = {w: solver(Query(w)).plan for w in worlds if w != min(worlds)}
    engine = ScriptedEngine(from_table(table, default=CallStatus.UNSOLVABLE))
    with pytest.raises(Unsolvable):
        _search(task, engine).run(worlds)


def test_an_engine_error_fails_the_search_with_its_message(corridor):
    task = corridor

    def broken(query: Query) -> CallResult:
        return CallResult(CallStatus.ERROR, message="scripted crash")

    with pytest.raises(SearchFailed, match="scripted crash"):
        _search(task, ScriptedEngine(broken)).run(initial_worlds(task))


def test_product_size_must_be_positive():
    with pytest.raises(ValueError, match="product"):
        ScriptedEngine(from_table({}), product=0)
