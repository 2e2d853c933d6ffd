"""Problems built with unified-planning's object fluents, as a user writes them.

Each is solved by ``planner.solve`` and validated at the belief level; the registered engine
solves it too, and its ``ContingentPlan``, read back over the ground task
(:func:`planner.up.plans.from_contingent_plan`), passes the same validator. What the
planner cannot plan for soundly is refused in one line naming the construct.
"""

from __future__ import annotations

import pytest
from unified_planning.engines import PlanGenerationResultStatus
from unified_planning.model import ContingentProblem
from unified_planning.model.action import SensingAction
from unified_planning.plans import ActionInstance, ContingentPlan, ContingentPlanNode
from unified_planning.shortcuts import (
    And,
    BoolType,
    Equals,
    Fluent,
    Forall,
    InstantaneousAction,
    Not,
    Object,
    OneshotPlanner,
    UserType,
    Variable,
)

from planner import GroundingError, Status, ground, solve, validate
from planner.up.plans import from_contingent_plan

Room = UserType("Room")
Item = UserType("Item")
Robot = UserType("Robot")


def rooms(n: int) -> list[Object]:
    return [Object(f"r{i}", Room) for i in range(n)]


def moving(robot_at: Fluent) -> InstantaneousAction:
    """Return ``move(a, b)``: from ``robot_at = a`` to ``b``."""
    move = InstantaneousAction("move", a=Room, b=Room)
    a, b = move.parameters
    move.add_precondition(Equals(robot_at, a))
    move.add_effect(robot_at, b)
    return move


def a_robot_per_parameter() -> ContingentProblem:
    """``pos(r): Room`` of a parameter; the goal room hidden, observed as a value."""
    pos = Fluent("pos", Room, r=Robot)
    goal_at = Fluent("goal_at", Room)
    done = Fluent("done", BoolType())
    move = InstantaneousAction("move", r=Robot, a=Room, b=Room)
    r, a, b = move.parameters
    move.add_precondition(Equals(pos(r), a))
    move.add_effect(pos(r), b)
    look = SensingAction("look")
    look.add_observed_fluent(goal_at)
    finish = InstantaneousAction("finish", r=Robot)
    finish.add_precondition(Equals(pos(finish.parameter("r")), goal_at))
    finish.add_effect(done, True)
    problem = ContingentProblem("robots")
    places, rob = rooms(3), Object("rob", Robot)
    problem.add_objects([*places, rob])
    problem.add_fluent(pos)
    problem.add_fluent(goal_at)
    problem.add_fluent(done, default_initial_value=False)
    problem.add_actions([move, look, finish])
    problem.set_initial_value(pos(rob), places[0])
    problem.add_oneof_initial_constraint([Equals(goal_at, p) for p in places[1:]])
    problem.add_goal(done)
    return problem


def an_object_fluent_of_an_object_fluent() -> ContingentProblem:
    """``location(holding)`` in a precondition, against a constant and a fluent."""
    holding = Fluent("holding", Item)
    location = Fluent("location", Room, i=Item)
    robot_at = Fluent("robot_at", Room)
    done = Fluent("done", BoolType())
    places, items = rooms(3), [Object("i1", Item), Object("i2", Item)]
    swap = InstantaneousAction("swap", i=Item)
    swap.add_effect(holding, swap.parameter("i"))
    go = InstantaneousAction("go")  # to where the held item is
    go.add_effect(robot_at, location(holding))
    deliver = InstantaneousAction("deliver")
    deliver.add_precondition(Equals(location(holding), places[1]))
    deliver.add_precondition(Equals(location(holding), robot_at))
    deliver.add_effect(done, True)
    problem = ContingentProblem("nested")
    problem.add_objects([*places, *items])
    for fluent in (holding, location, robot_at):
        problem.add_fluent(fluent)
    problem.add_fluent(done, default_initial_value=False)
    problem.add_actions([swap, go, deliver])
    problem.set_initial_value(holding, items[0])
    problem.set_initial_value(robot_at, places[0])
    problem.set_initial_value(location(items[0]), places[2])
    problem.set_initial_value(location(items[1]), places[1])
    problem.add_goal(done)
    return problem


def an_expression_assigned_to_a_boolean() -> ContingentProblem:
    """``here := (robot_at == r2)`` and ``lit := not lit``, with the lamp hidden."""
    robot_at = Fluent("robot_at", Room)
    here = Fluent("here", BoolType())
    lit = Fluent("lit", BoolType())
    places = rooms(3)
    check = InstantaneousAction("check")
    check.add_effect(here, Equals(robot_at, places[2]))
    flip = InstantaneousAction("flip")
    flip.add_effect(lit, Not(lit))
    sense = SensingAction("sense")
    sense.add_observed_fluent(lit)
    problem = ContingentProblem("assign")
    problem.add_objects(places)
    problem.add_fluent(robot_at)
    problem.add_fluent(here, default_initial_value=False)
    problem.add_fluent(lit, default_initial_value=False)
    problem.add_actions([moving(robot_at), check, flip, sense])
    problem.set_initial_value(robot_at, places[0])
    problem.add_unknown_initial_constraint(lit)
    problem.add_goal(And(here, lit))
    return problem


def a_goal_between_two_fluents() -> ContingentProblem:
    """``robot_at == ball_at`` as the goal; the ball in one of three rooms."""
    robot_at = Fluent("robot_at", Room)
    ball_at = Fluent("ball_at", Room)
    look = SensingAction("look", here=Room)
    here = look.parameter("here")
    look.add_precondition(Equals(robot_at, here))
    look.add_observed_fluent(Equals(ball_at, here))
    problem = ContingentProblem("meet")
    places = rooms(3)
    problem.add_objects(places)
    problem.add_fluent(robot_at)
    problem.add_fluent(ball_at)
    problem.add_actions([moving(robot_at), look])
    problem.set_initial_value(robot_at, places[0])
    problem.add_oneof_initial_constraint([Equals(ball_at, p) for p in places])
    problem.add_goal(Equals(robot_at, ball_at))
    return problem


def forall_and_subtypes() -> ContingentProblem:
    """``owner(b) := r`` for every box, an object default, values of a subtype."""
    Box = UserType("Box")
    Agent = UserType("Agent")
    Helper = UserType("Helper", Agent)
    owner = Fluent("owner", Agent, b=Box)
    done = Fluent("done", BoolType())
    claim = InstantaneousAction("claim", r=Helper)
    box = Variable("box", Box)
    claim.add_effect(owner(box), claim.parameter("r"), forall=[box])
    finish = InstantaneousAction("finish", r=Helper)
    finish.add_precondition(Forall(Equals(owner(box), finish.parameter("r")), box))
    finish.add_effect(done, True)
    problem = ContingentProblem("claim")
    boxes = [Object(f"b{i}", Box) for i in range(2)]
    nobody, helper = Object("nobody", Agent), Object("helper", Helper)
    problem.add_objects([*boxes, nobody, helper])
    problem.add_fluent(owner, default_initial_value=nobody)
    problem.add_fluent(done, default_initial_value=False)
    problem.add_actions([claim, finish])
    problem.add_goal(done)
    return problem


def hidden_values_by_or_and_a_sensing_effect() -> ContingentProblem:
    """The ball in r1 or r2 (``or``); ``look`` sets ``seen := here``, ``pick`` needs it."""
    robot_at = Fluent("robot_at", Room)
    ball_at = Fluent("ball_at", Room)
    seen = Fluent("seen", Room)
    holding = Fluent("holding", BoolType())
    places = rooms(3)
    look = SensingAction("look", here=Room)
    here = look.parameter("here")
    look.add_precondition(Equals(robot_at, here))
    look.add_observed_fluent(Equals(ball_at, here))
    look.add_effect(seen, here)
    pick = InstantaneousAction("pick", here=Room)
    spot = pick.parameter("here")
    for condition in (
        Equals(seen, spot),
        Equals(ball_at, spot),
        Equals(robot_at, spot),
    ):
        pick.add_precondition(condition)
    pick.add_effect(holding, True)
    problem = ContingentProblem("seen")
    problem.add_objects(places)
    problem.add_fluent(robot_at)
    problem.add_fluent(ball_at)
    problem.add_fluent(seen, default_initial_value=places[0])
    problem.add_fluent(holding, default_initial_value=False)
    problem.add_actions([moving(robot_at), look, pick])
    problem.set_initial_value(robot_at, places[0])
    problem.add_or_initial_constraint([Equals(ball_at, p) for p in places[1:]])
    problem.add_goal(holding)
    return problem


PROBLEMS = {
    f.__name__: f
    for f in (
        a_robot_per_parameter,
        an_object_fluent_of_an_object_fluent,
        an_expression_assigned_to_a_boolean,
        a_goal_between_two_fluents,
        forall_and_subtypes,
        hidden_values_by_or_and_a_sensing_effect,
    )
}


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_solved_and_valid(name):
    problem = PROBLEMS[name]()
    result = solve(problem, timeout=60)
    assert result.status is Status.SOLVED, result.message
    report = validate(result.task, result.plan)
    assert report.valid and report.cross_check == "all", report.first_failure()


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_the_engine_solves_it_and_its_plan_is_valid(name):
    problem = PROBLEMS[name]()
    with OneshotPlanner(problem_kind=problem.kind) as engine:
        assert engine.name == "anchorplan"
        answer = engine.solve(problem)
    assert answer.status is PlanGenerationResultStatus.SOLVED_SATISFICING
    task = ground(problem)
    report = validate(task, from_contingent_plan(answer.plan, problem, task))
    assert report.valid, report.first_failure()


def test_an_object_fluent_observed_is_read_back_from_its_value():
    problem = a_robot_per_parameter()
    with OneshotPlanner(name="anchorplan") as engine:
        plan = engine.solve(problem).plan
    sense = plan.root_node
    assert sense.action_instance.action.name == "look"
    assert {str(v) for obs, _ in sense.children for v in obs.values()} == {"r1", "r2"}


def test_a_contingent_plan_that_skips_the_sensing_is_invalid():
    problem = a_goal_between_two_fluents()
    move = problem.action("move")
    r0, r1 = problem.object("r0"), problem.object("r1")
    wrong = ContingentPlan(ContingentPlanNode(ActionInstance(move, (r0, r1))))
    task = ground(problem)
    report = validate(task, from_contingent_plan(wrong, problem, task))
    assert not report.valid


def _no_initial_value() -> ContingentProblem:
    robot_at = Fluent("robot_at", Room)
    done = Fluent("done", BoolType())
    places = rooms(2)
    act = InstantaneousAction("act")
    for place in places:  # true of no value of robot_at: a state of no world
        act.add_precondition(Not(Equals(robot_at, place)))
    act.add_effect(done, True)
    problem = ContingentProblem("unset")
    problem.add_objects(places)
    problem.add_fluent(robot_at)
    problem.add_fluent(done, default_initial_value=False)
    problem.add_action(act)
    problem.add_goal(done)
    return problem


def _observes(observed) -> ContingentProblem:  # type: ignore[no-untyped-def]
    holding = Fluent("holding", Item)
    location = Fluent("location", Room, i=Item)
    a, b = Fluent("a", BoolType()), Fluent("b", BoolType())
    look = SensingAction("look")
    look.add_observed_fluent(observed(holding, location, a, b))
    problem = ContingentProblem("observe")
    places, item = rooms(2), Object("i1", Item)
    problem.add_objects([*places, item])
    problem.add_fluent(holding)
    problem.add_fluent(location)
    problem.add_fluent(a, default_initial_value=False)
    problem.add_fluent(b, default_initial_value=False)
    problem.add_action(look)
    problem.set_initial_value(holding, item)
    problem.add_oneof_initial_constraint([Equals(location(item), p) for p in places])
    problem.add_unknown_initial_constraint(a)
    problem.add_goal(a)
    return problem


@pytest.mark.parametrize(
    "make, says",
    [
        (_no_initial_value, "object fluent robot_at has no initial value"),
        (
            lambda: _observes(lambda holding, location, a, b: location(holding)),
            "observes location(holding), an object fluent of an object fluent",
        ),
        (
            lambda: _observes(lambda holding, location, a, b: And(a, b)),
            "observes (a and b), which is no fluent",
        ),
    ],
    ids=["no-initial-value", "observed-nested", "observed-formula"],
)
def test_what_cannot_be_planned_soundly_is_refused_in_one_line(make, says):
    problem = make()
    with pytest.raises(
        GroundingError, match=says.replace("(", r"\(").replace(")", r"\)")
    ) as caught:
        solve(problem, timeout=60)
    assert "\n" not in str(caught.value)
    with OneshotPlanner(name="anchorplan") as engine:
        answer = engine.solve(problem)
    assert answer.status is PlanGenerationResultStatus.UNSUPPORTED_PROBLEM
    assert says in answer.log_messages[0].message
