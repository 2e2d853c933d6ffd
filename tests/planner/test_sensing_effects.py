"""Sensing actions with effects and preconditions: the keyhunt problem, in PDDL and built in Python.

``look-inside b`` (near b) observes ``has-key b`` and sets ``looked b``; ``pick-up b`` needs
``looked b`` and ``has-key b``; the key is in one of the boxes (``oneof``). A plan exists in
every world: approach a box, look inside, pick up on the branch that saw the key, else go on.
"""

from __future__ import annotations

import pytest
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

from planner import (
    FAIL,
    ActionNode,
    SenseNode,
    Status,
    ground,
    read_problem_text,
    solve,
    validate,
)
from planner.belief.factored import initial_belief
from planner.belief.progression import split
from planner.validation.dead_ends import has_plan

DOMAIN = """(define (domain keyhunt)
  (:requirements :strips :typing :contingent)
  (:types box)
  (:predicates (near ?b - box) (looked ?b - box) (has-key ?b - box) (holding))
  (:action approach
    :parameters (?b - box)
    :precondition (and)
    :effect (and (near ?b) (forall (?o - box) (when (not (= ?o ?b)) (not (near ?o))))))
  (:action look-inside
    :parameters (?b - box)
    :precondition (near ?b)
    :effect (looked ?b)
    :observe (has-key ?b))
  (:action pick-up
    :parameters (?b - box)
    :precondition (and (near ?b) (looked ?b) (has-key ?b))
    :effect (holding)))
"""

#: The CLG / K-replanner dialect: no ``:contingent``, ``:observe`` before ``:effect``,
#: no precondition on ``approach``, the initial state wrapped in ``(and ...)``.
CLG_DOMAIN = """(define (domain keyhunt)
  (:requirements :strips :typing)
  (:types box)
  (:predicates (near ?b - box) (looked ?b - box) (has-key ?b - box) (holding))
  (:action approach
    :parameters (?b - box)
    :effect (near ?b))
  (:action look-inside
    :parameters (?b - box)
    :precondition (near ?b)
    :observe (has-key ?b)
    :effect (looked ?b))
  (:action pick-up
    :parameters (?b - box)
    :precondition (and (near ?b) (looked ?b) (has-key ?b))
    :effect (holding)))
"""


def problem_text(boxes: int, clg: bool = False) -> str:
    """Return the keyhunt problem with ``boxes`` boxes."""
    names = [f"b{i}" for i in range(1, boxes + 1)]
    oneof = "(oneof " + " ".join(f"(has-key {b})" for b in names) + ")"
    init = f"(and {oneof})" if clg else oneof
    return f"""(define (problem keyhunt{boxes})
  (:domain keyhunt)
  (:objects {" ".join(names)} - box)
  (:init {init})
  (:goal (holding)))
"""


def keyhunt_built(boxes: int) -> ContingentProblem:
    """Return the keyhunt problem built the way a unified-planning user writes it."""
    box = UserType("box")
    near = Fluent("near", BoolType(), b=box)
    looked = Fluent("looked", BoolType(), b=box)
    has_key = Fluent("has_key", BoolType(), b=box)
    holding = Fluent("holding", BoolType())
    objects = [Object(f"b{i}", box) for i in range(1, boxes + 1)]
    problem = ContingentProblem("keyhunt")
    for fluent in (near, looked, has_key, holding):
        problem.add_fluent(fluent, default_initial_value=False)
    problem.add_objects(objects)
    approach = InstantaneousAction("approach", b=box)
    approach.add_effect(near(approach.b), True)
    look_inside = SensingAction("look_inside", b=box)
    look_inside.add_precondition(near(look_inside.b))
    look_inside.add_effect(looked(look_inside.b), True)
    look_inside.add_observed_fluent(has_key(look_inside.b))
    pick_up = InstantaneousAction("pick_up", b=box)
    pick_up.add_precondition(
        And(near(pick_up.b), looked(pick_up.b), has_key(pick_up.b))
    )
    pick_up.add_effect(holding, True)
    problem.add_actions([approach, look_inside, pick_up])
    problem.add_oneof_initial_constraint([has_key(o) for o in objects])
    problem.add_goal(holding)
    return problem


def picks_only_after_seeing_the_key(plan) -> bool:  # type: ignore[no-untyped-def]
    """Return whether every ``pick-up b`` follows a branch on which ``has-key b`` was seen."""
    stack = [(plan, frozenset())]
    while stack:
        node, seen = stack.pop()
        if node is None or node is FAIL:
            continue
        if isinstance(node, ActionNode):
            name, *args = node.action.replace("_", "-").split()
            if name == "pick-up" and f"has-key {args[0]}" not in seen:
                return False
            stack.append((node.next, seen))
            continue
        for outcome, child in node.branches:
            saw = {
                atom.replace("_", "-")
                for atom, value in zip(node.observes, outcome, strict=True)
                if value
            }
            stack.append((child, seen | saw))
    return True


@pytest.mark.parametrize(
    ("engine", "in_process"), [("pyperplan", True), ("fast-downward", False)]
)
@pytest.mark.parametrize("clg", [False, True], ids=["up-dialect", "clg-dialect"])
def test_keyhunt_in_pddl_is_solved_and_validated(engine, in_process, clg) -> None:
    problem = read_problem_text(CLG_DOMAIN if clg else DOMAIN, problem_text(3, clg))
    result = solve(problem, engine=engine, in_process=in_process, timeout=120)
    assert result.status is Status.SOLVED, result.message
    assert result.sensing >= 2
    assert picks_only_after_seeing_the_key(result.plan)
    report = validate(result.task, result.plan)
    assert report.valid and report.checked == report.total_worlds == 3


@pytest.mark.parametrize("boxes", [1, 2, 5])
def test_keyhunt_built_in_python_is_solved_and_validated(boxes) -> None:
    result = solve(keyhunt_built(boxes), engine="pyperplan")
    assert result.status is Status.SOLVED, result.message
    assert picks_only_after_seeing_the_key(result.plan)
    report = validate(result.task, result.plan)
    assert report.valid and report.reached == report.total_worlds == boxes


def test_a_sensing_action_with_a_known_outcome_is_taken_for_its_effects() -> None:
    # One box: the key is known to be there, yet pick-up needs (looked b1).
    result = solve(read_problem_text(DOMAIN, problem_text(1)), engine="pyperplan")
    assert result.status is Status.SOLVED
    plan = result.plan
    assert isinstance(plan, ActionNode) and plan.action == "approach b1"
    look = plan.next
    assert isinstance(look, SenseNode) and look.action == "look-inside b1"
    assert [o for o, _ in look.branches] == [(True,)]
    assert validate(result.task, plan).valid


def test_the_validator_wants_a_branch_for_each_outcome_and_no_branchless_sensing() -> None:
    task = ground(read_problem_text(DOMAIN, problem_text(2)))
    only_true = ActionNode(
        "approach b1",
        SenseNode(
            "look-inside b1",
            ("has-key b1",),
            (((True,), ActionNode("pick-up b1", None)),),
        ),
    )
    report = validate(task, only_true)
    assert not report.valid
    assert "no branch for observation (False,)" in report.belief_failure.reason
    branchless = ActionNode(
        "approach b1", ActionNode("look-inside b1", ActionNode("pick-up b1", None))
    )
    report = validate(task, branchless)
    assert not report.valid
    assert report.belief_failure.reason == "sensing action without branches"


DOMAIN_PEEK = """(define (domain peek)
  (:requirements :strips :negative-preconditions :contingent)
  (:predicates (lit) (dark) (seen))
  (:action light-and-look
    :parameters ()
    :precondition (not (seen))
    :effect (and (lit) (seen))
    :observe (lit)))
"""
PROBLEM_PEEK = """(define (problem peek1)
  (:domain peek)
  (:init (unknown (lit)))
  (:goal (and (lit) (seen))))
"""


def test_the_outcome_is_read_after_the_effects() -> None:
    task = ground(read_problem_text(DOMAIN_PEEK, PROBLEM_PEEK))
    (action,) = task.actions
    belief = initial_belief(task)
    assert belief.count == 2
    assert list(split(action, belief)) == [(True,)]  # it lights the lamp, then looks
    result = solve(read_problem_text(DOMAIN_PEEK, PROBLEM_PEEK), engine="pyperplan")
    assert result.status is Status.SOLVED
    assert validate(result.task, result.plan).valid


def test_a_world_needing_a_sensing_effect_has_a_classical_plan() -> None:
    task = ground(read_problem_text(DOMAIN, problem_text(2)))
    for world in initial_belief(task):
        assert has_plan(task, world) is True


def test_a_sensing_action_that_observes_only_a_constant_keeps_its_effects() -> None:
    lamp, checked = Fluent("lamp", BoolType()), Fluent("checked", BoolType())
    problem = ContingentProblem("lamp")
    problem.add_fluent(lamp, default_initial_value=False)
    problem.add_fluent(checked, default_initial_value=False)
    check = SensingAction("check")
    check.add_effect(checked, True)
    check.add_observed_fluent(lamp)  # never changes: its value is known
    problem.add_action(check)
    problem.set_initial_value(lamp, True)
    problem.add_goal(checked)
    task = ground(problem)
    (action,) = task.actions
    assert action.label == "check" and not action.is_sensing and action.has_effects
    result = solve(problem, engine="pyperplan")
    assert result.status is Status.SOLVED
    assert isinstance(result.plan, ActionNode) and result.plan.action == "check"
