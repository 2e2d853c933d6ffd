"""The anchorplan engine reached through unified-planning's factory, not around it."""

from __future__ import annotations

import pytest
from unified_planning.engines import PlanGenerationResultStatus
from unified_planning.exceptions import UPNoSuitableEngineAvailableException
from unified_planning.plans import ContingentPlan
from unified_planning.shortcuts import GE, Fluent, OneshotPlanner, RealType

import planner
from planner.up.engine import ENGINE_NAME, AnchorplanEngine

from ..cases import WORLDS
from ..grounding.test_vocabulary import ball_problem


@pytest.fixture(scope="module", autouse=True)
def registered():
    planner.register_engine()
    planner.register_engine()  # idempotent


def _suitcase():
    return planner.read_problem(
        WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl"
    )


def _actions(node, out):  # type: ignore[no-untyped-def]
    out.append(str(node.action_instance))
    for _, child in node.children:
        _actions(child, out)
    return out


def test_oneshot_planner_by_name_returns_a_contingent_plan():
    problem = _suitcase()
    with OneshotPlanner(name=ENGINE_NAME, params={"classical": "pyperplan"}) as engine:
        result = engine.solve(problem)
    assert result.status is PlanGenerationResultStatus.SOLVED_SATISFICING
    assert result.engine_name == "anchorplan"
    assert isinstance(result.plan, ContingentPlan)
    root = result.plan.root_node
    assert str(root.action_instance).startswith("gonear(")
    (observe,) = [child for _, child in root.children]
    assert str(observe.action_instance).startswith("observe(")
    # The label found ends the plan (no child); only the other outcome goes on.
    ((observation, _),) = observe.children
    assert [str(v) for v in observation.values()] == ["false"]


def test_the_factory_picks_anchorplan_by_problem_kind():
    problem = _suitcase()
    with OneshotPlanner(problem_kind=problem.kind) as engine:
        assert engine.name == "anchorplan"
        result = engine.solve(problem, timeout=60)
    assert result.status is PlanGenerationResultStatus.SOLVED_SATISFICING
    assert result.metrics["worlds"] == "4"


def test_object_fluent_observations_come_back_as_values():
    problem = ball_problem(observe_value=True)
    assert AnchorplanEngine.supports(problem.kind)
    with OneshotPlanner(name=ENGINE_NAME, params={"classical": "pyperplan"}) as engine:
        result = engine.solve(problem)
    assert result.status is PlanGenerationResultStatus.SOLVED_SATISFICING
    root = result.plan.root_node
    assert str(root.action_instance) == "look(room1)"
    seen = {str(k): str(v) for obs, _ in root.children for k, v in obs.items()}
    assert set(seen) == {"ball_at"}
    assert set(
        dict.fromkeys(str(v) for obs, _ in root.children for v in obs.values())
    ) == {
        "room1",
        "room2",
        "room3",
    }


def test_a_numeric_problem_is_not_claimed():
    problem = ball_problem()
    battery = Fluent("battery", RealType())
    problem.add_fluent(battery, default_initial_value=1.0)
    problem.add_goal(GE(battery, 0.5))
    assert not AnchorplanEngine.supports(problem.kind)
    with pytest.raises(UPNoSuitableEngineAvailableException):
        OneshotPlanner(problem_kind=problem.kind)


def test_the_readmes_three_lines_run():
    import re

    readme = (WORLDS.parent / "planner" / "README.md").read_text()
    part = readme.split("The planner is also a unified-planning engine", 1)[1]
    example = re.findall(r"```python\n(.*?)```", part, re.S)[0]
    assert len(example.strip().splitlines()) == 3
    scope = {
        "planner": planner,
        "OneshotPlanner": OneshotPlanner,
        "contingent_problem": ball_problem(),
    }
    exec(compile(example, "planner/README.md", "exec"), scope)
    assert isinstance(scope["plan"], ContingentPlan)
    assert str(scope["plan"].root_node.action_instance) == "look(room1)"


def test_allow_fail_through_the_factory_counts_the_failing_worlds():
    problem = planner.read_problem(
        WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem-seed.pddl"
    )
    params = {"classical": "pyperplan", "allow_fail": True}
    with OneshotPlanner(name=ENGINE_NAME, params=params) as engine:
        result = engine.solve(problem)
    assert result.status is PlanGenerationResultStatus.SOLVED_SATISFICING
    assert result.metrics["failed_worlds"] == "2"
    with OneshotPlanner(name=ENGINE_NAME, params={"classical": "pyperplan"}) as engine:
        result = engine.solve(problem)
    assert result.status is PlanGenerationResultStatus.UNSOLVABLE_PROVEN
