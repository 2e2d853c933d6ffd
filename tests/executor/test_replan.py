"""Monitoring and recovery on the scripted double: replanning from the knowledge base."""

import pytest

from executor.core.executor import Executor
from executor.knowledge import KnowledgeBase
from executor.runner import PlanCache
from executor.skills import SkillConfig
from planner import ActionNode, SenseNode
from tests.executor import cases
from tests.executor.test_execute import PRIOR, TAGGED


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


def executor(world, plans, **kwargs) -> Executor:
    return cases.build(
        world,
        cases.table(),
        skill_config=SkillConfig(default_standoff=0.45),
        expected=PRIOR,
        solver=plans,
        knowledge=KnowledgeBase(cases.DOMAIN, cases.PROBLEM),
        **kwargs,
    )


def test_a_failed_skill_is_recovered_by_replanning(plans) -> None:
    world = cases.boxes(tagged="p", fail_commands={0: "wheels stuck"})
    run = executor(world, plans)
    outcome = run.execute(TAGGED)
    assert outcome.success, outcome.reason
    assert outcome.replans == 1
    replan = run.trace.of_kind("replan")[0]
    assert "wheels stuck" in replan["reason"]


def test_an_unexpected_observation_replans_from_what_was_seen(plans) -> None:
    only_true = ActionNode(
        "gonear p", SenseNode("observe p", ("tagged p",), (((True,), None),))
    )
    world = cases.boxes(tagged="q")
    run = executor(world, plans)
    outcome = run.execute(only_true)
    assert outcome.success, outcome.reason
    assert outcome.replans == 1
    new_plan = run.trace.of_kind("plan")[-1]["plan"]
    assert new_plan.startswith("((gonear q)")  # tagged q follows from the oneof


def test_an_unmet_precondition_is_caught_before_the_action(plans) -> None:
    world = cases.boxes(tagged="p")
    run = executor(world, plans)
    premature = SenseNode(
        "observe p", ("tagged p",), (((True,), None), ((False,), None))
    )
    outcome = run.execute(premature)
    assert outcome.success and outcome.replans == 1
    assert "precondition of observe p" in run.trace.of_kind("replan")[0]["reason"]


def test_a_persistent_failure_gives_up_after_the_limit(plans) -> None:
    world = cases.boxes(fail_commands={i: "wheels stuck" for i in range(20)})
    outcome = executor(world, plans, max_replans=2).execute(TAGGED)
    assert not outcome.success
    assert outcome.replans == 2
    assert "gave up after 2 replans" in outcome.reason


def test_without_a_knowledge_base_a_failure_ends_the_run(plans) -> None:
    world = cases.boxes(fail_commands={0: "wheels stuck"})
    run = cases.build(world, cases.table(), expected=PRIOR, solver=plans)
    outcome = run.execute(TAGGED)
    assert not outcome.success and outcome.replans == 0
