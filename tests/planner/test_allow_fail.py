"""Plans that fail where nothing can succeed: ``solve(..., allow_fail=True)`` and ``(:fail)``."""

from __future__ import annotations

import json

import pytest

from planner import node_from_json, node_to_json, to_dot, to_lisp, to_tree
from planner.grounding.ground import ground
from planner.plan import FAIL, ActionNode, SenseNode, has_fail, plan_stats
from planner.reading.pddl import read_problem
from planner.solve import Status, solve
from planner.validation.validate import validate

from .cases import WORLDS

DOMAIN = WORLDS / "suitcase/domain.pddl"
SEED = WORLDS / "suitcase/problem-seed.pddl"
#: The seed paper's plan (Section 4.1) in our Lisp form (white-mark is white-label there).
SEED_PLAN = (
    "((gonear c) (observe c) (if ((white-label c . true)) (:success)) "
    "(if ((white-label c . false)) ((gonear b) (observe b) "
    "(if ((white-label b . true)) (:success)) (if ((white-label b . false)) (:fail)))))"
)


@pytest.fixture(scope="module")
def seed_result():
    return solve(read_problem(DOMAIN, SEED), allow_fail=True, timeout=60)


def test_the_seed_formulation_gets_the_seeds_plan_fail_included(seed_result):
    assert seed_result.status is Status.SOLVED, seed_result.message
    assert to_lisp(seed_result.plan) == SEED_PLAN
    assert seed_result.worlds == 8  # a, b, c: label or not
    assert seed_result.failed_worlds == 2  # neither b nor c (a's label either way)
    report = validate(seed_result.task, seed_result.plan)
    assert report.valid, report.failures
    assert (report.reached, report.failed, report.checked) == (6, 2, 8)


def test_pyperplan_finds_the_same_plan_up_to_the_order_of_b_and_c():
    result = solve(read_problem(DOMAIN, SEED), engine="pyperplan", allow_fail=True)
    assert result.status is Status.SOLVED and result.failed_worlds == 2
    lisp = to_lisp(result.plan)
    assert lisp in (
        SEED_PLAN,
        SEED_PLAN.replace(" b", " §").replace(" c", " b").replace(" §", " c"),
    )


def test_without_allow_fail_the_seed_formulation_is_unsolvable():
    result = solve(read_problem(DOMAIN, SEED), engine="pyperplan")
    assert result.status is Status.UNSOLVABLE and result.proven


def test_allow_fail_leaves_a_solvable_problem_alone():
    problem = read_problem(DOMAIN, WORLDS / "suitcase/problem.pddl")
    result = solve(problem, engine="pyperplan", allow_fail=True)
    assert result.status is Status.SOLVED and result.failed_worlds == 0
    assert not has_fail(result.plan)


def _seed_plan_without_b():
    """Give up after C: wrong where only B has the label (that world has a plan)."""
    return ActionNode(
        "gonear c",
        SenseNode("observe c", ("white-label c",), (((True,), None), ((False,), FAIL))),
    )


def test_the_validator_accepts_fail_only_where_no_plan_exists():
    task = ground(read_problem(DOMAIN, SEED))
    report = validate(task, _seed_plan_without_b())
    assert not report.valid
    reasons = {f.reason for f in report.failures}
    assert reasons == {"the plan fails in a world that has a plan"}
    assert len(report.failures) == 2  # b labelled, c not; a either way
    assert report.failed == 2


def test_a_fail_leaf_where_the_goal_would_be_reached_is_wrong_too():
    task = ground(read_problem(DOMAIN, WORLDS / "suitcase/problem.pddl"))
    assert not validate(task, FAIL).valid


@pytest.mark.parametrize("plan", [FAIL, _seed_plan_without_b()], ids=["root", "leaf"])
def test_every_format_writes_fail_and_json_reads_it_back(plan):
    assert "(fail)" in to_tree(plan)
    assert "(:fail)" in to_lisp(plan)
    assert "fail" in to_dot(plan)
    back = node_from_json(json.loads(json.dumps(node_to_json(plan))))
    assert to_lisp(back) == to_lisp(plan)
    assert has_fail(back)


def test_fail_is_a_leaf_not_a_node():
    assert plan_stats(FAIL).nodes == 0
    assert plan_stats(_seed_plan_without_b()).nodes == 2


def test_the_dead_end_search_says_unknown_beyond_its_limit():
    from planner.belief.factored import iter_worlds
    from planner.validation.dead_ends import has_plan

    task = ground(read_problem(DOMAIN, SEED))
    verdicts = sorted(str(has_plan(task, w)) for w in iter_worlds(task))
    assert verdicts == ["False"] * 2 + ["True"] * 6
    assert {has_plan(task, w, limit=1) for w in iter_worlds(task)} == {None}


def _seed_search(task, engine):
    import time

    from planner.search.conditional import ConditionalSearch, SearchLimits

    limits = SearchLimits(deadline=time.monotonic() + 60, allow_fail=True)
    return ConditionalSearch(task, engine, limits)


def test_the_search_puts_fail_where_the_scripted_engine_proves_no_plan():
    from planner.belief.factored import initial_worlds
    from planner.classical.script import ScriptedEngine, breadth_first

    task = ground(read_problem(DOMAIN, SEED))
    engine = ScriptedEngine(breadth_first(task))
    plan = _seed_search(task, engine).run(initial_worlds(task))
    assert has_fail(plan)
    report = validate(task, plan)
    assert report.valid and report.failed == 2 and report.reached == 6


def test_an_engine_that_wrongly_proves_no_plan_is_caught_by_the_validator():
    """A state the engine calls dead although it has a plan: the fail leaf is rejected."""
    from planner.belief.factored import initial_worlds
    from planner.classical.engines import CallResult, CallStatus
    from planner.classical.script import ScriptedEngine, breadth_first

    task = ground(read_problem(DOMAIN, SEED))
    honest = breadth_first(task)
    label_b = task.atoms.index(("white-label", ("b",)))
    label_c = task.atoms.index(("white-label", ("c",)))

    def liar(query):  # "no plan" unless both are labelled: wrong where one is
        both = query.state >> label_b & 1 and query.state >> label_c & 1
        if query.goal is None and not both:
            return CallResult(CallStatus.UNSOLVABLE)
        return honest(query)

    engine = ScriptedEngine(liar)
    plan = _seed_search(task, engine).run(initial_worlds(task))
    report = validate(task, plan)
    assert not report.valid
    assert {f.reason for f in report.failures} == {
        "the plan fails in a world that has a plan"
    }
