"""A sensing action with effects, run on the scripted double: its effects are known after it."""

import planner
from executor.knowledge import KnowledgeBase
from executor.skills import SkillConfig
from tests.executor import cases
from tests.executor.test_execute import PRIOR

#: ``observe`` also marks the box looked at; the goal needs a tagged box looked at.
DOMAIN = cases.DOMAIN.replace(
    "(near ?x - box))", "(near ?x - box) (looked ?x - box))"
).replace(
    """    :precondition (near ?x)
    :observe (tagged ?x)))""",
    """    :precondition (near ?x)
    :effect (looked ?x)
    :observe (tagged ?x)))""",
)
PROBLEM = cases.PROBLEM.replace(
    "(and (small ?x) (tagged ?x) (near ?x))",
    "(and (small ?x) (tagged ?x) (near ?x) (looked ?x))",
)


def test_the_domain_is_the_cases_domain_with_an_effect_on_observe() -> None:
    assert "(looked ?x)" in DOMAIN and DOMAIN != cases.DOMAIN
    assert "(looked ?x)" in PROBLEM


def test_the_knowledge_base_applies_a_sensing_actions_effects() -> None:
    kb = KnowledgeBase(DOMAIN, PROBLEM)
    kb.apply("gonear q")
    assert kb.holds("looked q") is False
    kb.apply("observe q")
    kb.observe("tagged q", True)
    assert kb.holds("looked q") is True
    assert kb.how_known("looked q") == "effect"


def test_a_run_reaches_a_goal_that_needs_the_sensing_effect() -> None:
    problem = planner.read_problem_text(DOMAIN, PROBLEM)
    result = planner.solve(problem, engine="pyperplan")
    assert result.status is planner.Status.SOLVED, result.message
    world = cases.boxes(tagged="q")
    run = cases.build(
        world,
        cases.table(),
        skill_config=SkillConfig(default_standoff=0.45),
        expected=PRIOR,
        knowledge=KnowledgeBase(DOMAIN, PROBLEM),
    )
    outcome = run.execute(result.plan)
    assert outcome.success, outcome.reason
    assert outcome.replans == 0
    assert outcome.observations["tagged q"] is True
    looked = {g.atom: g for g in outcome.goal}["looked q"]
    assert looked.holds and looked.source == "effect"
