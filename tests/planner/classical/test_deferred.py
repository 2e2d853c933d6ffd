"""The classical planner is built on its first call; the environment builds its factory late."""

from __future__ import annotations

import time

import pytest

from planner import json_text, node_to_json
from planner.belief.factored import initial_worlds
from planner.classical.bounds import product_size
from planner.classical.deferred import DeferredPlanner
from planner.classical.engines import CallStatus, Query
from planner.classical.script import ScriptedEngine, breadth_first
from planner.grounding.ground import ground
from planner.reading.pddl import read_problem, read_problem_text
from planner.search.conditional import ConditionalSearch, SearchLimits

from ..search.test_conditional import DOMAIN, PROBLEM


@pytest.fixture
def corridor(tmp_path):
    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM)
    problem = read_problem(tmp_path / "d.pddl", tmp_path / "p.pddl")
    return problem, ground(problem)


def test_nothing_is_built_until_the_first_call(corridor):
    _, task = corridor
    built = []

    def build():
        built.append(ScriptedEngine(breadth_first(task), product=3))
        return built[-1]

    deferred = DeferredPlanner(build, task)
    assert not deferred.built and deferred.calls == 0
    assert deferred.product == product_size(task)
    world = initial_worlds(task)[0]
    (result,) = deferred.solve([Query(world)], 10.0)
    assert result.status is CallStatus.SOLVED
    assert len(built) == 1 and deferred.built
    assert deferred.calls == built[0].calls == 1
    assert deferred.product == 3  # the real engine's, once built
    deferred.solve([Query(world)], 10.0)
    assert len(built) == 1  # built once


def test_a_negated_precondition_builds_at_once(corridor):
    _, task = corridor
    negated = DOMAIN.replace(
        "(and (at ?c) (ball-at ?c))", "(and (at ?c) (ball-at ?c) (not (holding)))"
    )
    assert negated != DOMAIN
    task = ground(read_problem_text(negated, PROBLEM))
    built = []

    def build():
        built.append(1)
        return ScriptedEngine(breadth_first(task))

    deferred = DeferredPlanner(build, task)
    assert deferred.built and built == [1]


def test_the_deferred_classical_planner_plans_as_the_real_one(corridor):
    from planner.classical.calls import ClassicalPlanner

    problem, task = corridor

    def plan(engine):
        found = ConditionalSearch(
            task, engine, SearchLimits(deadline=time.monotonic() + 60)
        ).run(initial_worlds(task))
        return json_text(node_to_json(found))

    deferred = DeferredPlanner(lambda: ClassicalPlanner(problem, task, "pyperplan"), task)
    assert plan(deferred) == plan(ClassicalPlanner(problem, task, "pyperplan"))
    assert deferred.built and deferred.calls > 0
