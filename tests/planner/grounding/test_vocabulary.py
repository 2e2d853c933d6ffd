"""Problems built in Python the way unified-planning's documentation writes them."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from unified_planning.model import ContingentProblem
from unified_planning.model.action import SensingAction
from unified_planning.shortcuts import (
    BoolType,
    Equals,
    Fluent,
    InstantaneousAction,
    IntType,
    Not,
    Object,
    UserType,
)

from planner.grounding.ground import GroundingError, ground
from planner.grounding.vocabulary import needs_rewrite, to_boolean
from planner.plan import SenseNode, iter_nodes
from planner.solve import Status, solve
from planner.validation.validate import validate

Location = UserType("Location")


def ball_problem(
    *, observe_value: bool = False, default_at: bool = False, n: int = 3
) -> ContingentProblem:
    """Return a robot that must pick up a ball in one of ``n`` rooms (``oneof``).

    Args:
        observe_value: the sensing action observes the object fluent ``ball_at`` itself
            (its value) instead of ``Equals(ball_at, here)``.
        default_at: the robot's place comes from the fluent's default value.
        n: rooms.
    """
    robot_at = Fluent("robot_at", Location)
    ball_at = Fluent("ball_at", Location)
    holding = Fluent("holding", BoolType())
    free = Fluent("free", BoolType(), at=Location)
    move = InstantaneousAction("move", src=Location, dst=Location)
    src, dst = move.parameters
    move.add_precondition(Equals(robot_at, src))
    move.add_precondition(free(dst))
    move.add_precondition(Not(Equals(src, dst)))
    move.add_effect(robot_at, dst)
    look = SensingAction("look", here=Location)
    here = look.parameter("here")
    look.add_precondition(Equals(robot_at, here))
    look.add_observed_fluent(ball_at if observe_value else Equals(ball_at, here))
    pick = InstantaneousAction("pick", here=Location)
    (spot,) = pick.parameters
    pick.add_precondition(Equals(robot_at, spot))
    pick.add_precondition(Equals(ball_at, spot))
    pick.add_effect(holding, True)
    rooms = [Object(f"room{i}", Location) for i in range(1, n + 1)]
    problem = ContingentProblem("ball")
    problem.add_objects(rooms)
    problem.add_fluent(robot_at, default_initial_value=rooms[0] if default_at else None)
    problem.add_fluent(ball_at)
    problem.add_fluent(holding, default_initial_value=False)
    problem.add_fluent(free, default_initial_value=True)  # every room is free
    problem.add_actions([move, look, pick])
    if not default_at:
        problem.set_initial_value(robot_at, rooms[0])
    problem.add_oneof_initial_constraint([Equals(ball_at, r) for r in rooms])
    problem.add_goal(holding)
    return problem


def test_object_fluents_are_rewritten_into_boolean_atoms():
    problem = ball_problem()
    assert needs_rewrite(problem)
    boolean = to_boolean(problem)
    assert not needs_rewrite(boolean)
    assert to_boolean(boolean) is boolean
    assert all(f.type.is_bool_type() for f in boolean.fluents)
    # The precondition Equals(robot_at, src) fixes the old value: set dst, clear src.
    assert [str(e) for e in boolean.action("move").effects] == [
        "robot_at(dst) := true",
        "if (not (src == dst)) then robot_at(src) := false",
    ]
    task = ground(problem)
    hidden = sorted(task.atom_label(a) for a in task.hidden)
    assert hidden == ["ball_at room1", "ball_at room2", "ball_at room3"]
    assert [
        task.atom_label(i) for i in range(len(task.atoms)) if task.init >> i & 1
    ] == ["robot_at room1"]


@pytest.mark.parametrize(
    "kw",
    [{}, {"observe_value": True}, {"default_at": True}],
    ids=["equals", "observe-value", "default-value"],
)
def test_a_problem_written_with_object_fluents_is_solved_and_valid(kw):
    problem = ball_problem(**kw)
    result = solve(problem, engine="pyperplan", timeout=60)
    assert result.status is Status.SOLVED, result.message
    report = validate(result.task, result.plan)
    assert report.valid and report.checked == report.total_worlds == 3
    senses = [n for n in iter_nodes(result.plan) if isinstance(n, SenseNode)]
    assert senses and all(n.action.startswith("look") for n in senses)


def test_observing_an_object_fluent_observes_each_of_its_values():
    task = ground(ball_problem(observe_value=True))
    look = task.actions[task.by_label["look room1"]]
    assert [task.atom_label(a) for a in look.observes] == [
        "ball_at room1",
        "ball_at room2",
        "ball_at room3",
    ]


def test_moving_sets_the_new_place_and_clears_every_other():
    task = ground(ball_problem())
    move = task.actions[task.by_label["move room1 room2"]]
    state = move.apply(task.init)
    assert [task.atom_label(a) for a in range(len(task.atoms)) if state >> a & 1] == [
        "robot_at room2"
    ]


def test_a_fluent_compared_with_a_fluent_and_assigned_from_one():
    robot_at = Fluent("robot_at", Location)
    target = Fluent("target", Location)
    arrived = Fluent("arrived", BoolType())
    jump = InstantaneousAction("jump")
    jump.add_effect(robot_at, target)
    stop = InstantaneousAction("stop")
    stop.add_precondition(Equals(robot_at, target))
    stop.add_effect(arrived, True)
    rooms = [Object(f"r{i}", Location) for i in range(3)]
    problem = ContingentProblem("jump")
    problem.add_objects(rooms)
    problem.add_fluent(robot_at)
    problem.add_fluent(target)
    problem.add_fluent(arrived, default_initial_value=False)
    problem.add_actions([jump, stop])
    problem.set_initial_value(robot_at, rooms[0])
    problem.add_oneof_initial_constraint([Equals(target, r) for r in rooms[1:]])
    problem.add_goal(arrived)
    result = solve(problem, engine="pyperplan", timeout=60)
    assert result.status is Status.SOLVED, result.message
    assert validate(result.task, result.plan).valid
    assert result.worlds == 2  # the oneof names two of the three rooms


def test_a_numeric_fluent_is_named_as_outside_the_vocabulary():
    problem = ball_problem()
    problem.add_fluent(Fluent("battery", IntType(0, 10)), default_initial_value=5)
    with pytest.raises(GroundingError, match="battery"):
        ground(problem)


def test_a_hidden_object_fluent_needs_its_values_named():
    problem = ball_problem()
    problem.hidden_fluents.add(problem.fluent("robot_at")())
    with pytest.raises(GroundingError, match="name its values"):
        ground(problem)


def test_object_fluents_with_parameters_and_as_arguments_of_other_fluents():
    """``pos(r): Location`` per robot, and ``link(pos(r), dst)`` with ``pos(r)`` as an argument."""
    Robot = UserType("Robot")
    pos = Fluent("pos", Location, r=Robot)
    link = Fluent("link", BoolType(), a=Location, b=Location)
    home = Fluent("home", BoolType(), r=Robot)
    go = InstantaneousAction("go", r=Robot, dst=Location)
    r, dst = go.parameters
    go.add_precondition(link(pos(r), dst))
    go.add_effect(pos(r), dst)
    rooms = [Object(f"room{i}", Location) for i in range(3)]
    robots = [Object(f"bot{i}", Robot) for i in range(2)]
    dock = InstantaneousAction("dock", r=Robot)
    (rr,) = dock.parameters
    dock.add_precondition(Equals(pos(rr), rooms[2]))
    dock.add_effect(home(rr), True)
    problem = ContingentProblem("bots")
    problem.add_objects(rooms + robots)
    problem.add_fluent(pos, default_initial_value=rooms[0])
    problem.add_fluent(link, default_initial_value=False)
    problem.add_fluent(home, default_initial_value=False)
    problem.add_actions([go, dock])
    problem.set_initial_value(link(rooms[0], rooms[1]), True)
    problem.set_initial_value(link(rooms[1], rooms[2]), True)
    problem.set_initial_value(pos(robots[1]), rooms[1])
    for bot in robots:
        problem.add_goal(home(bot))
    result = solve(problem, engine="pyperplan", timeout=60)
    assert result.status is Status.SOLVED, result.message
    assert validate(result.task, result.plan).valid
    assert result.nodes == 5  # bot0: two moves and dock; bot1: one move and dock


@pytest.mark.parametrize("feature", ["metric", "timed-goal"])
def test_features_the_planner_ignored_are_named(feature):
    from unified_planning.model.metrics import MinimizeSequentialPlanLength
    from unified_planning.shortcuts import GlobalStartTiming

    problem = ball_problem()
    if feature == "metric":
        problem.add_quality_metric(MinimizeSequentialPlanLength())
        match = "quality metrics"
    else:
        problem.add_timed_goal(GlobalStartTiming(5), problem.fluent("holding")())
        match = "timed goals"
    with pytest.raises(GroundingError, match=match):
        ground(problem)


def _bots_classical():
    """Two robots on a line of three rooms: ``pos(r): Location``, moves guarded by links."""
    from unified_planning.shortcuts import Problem

    Robot = UserType("Robot")
    pos = Fluent("pos", Location, r=Robot)
    link = Fluent("link", BoolType(), a=Location, b=Location)
    home = Fluent("home", BoolType(), r=Robot)
    go = InstantaneousAction("go", r=Robot, dst=Location)
    r, dst = go.parameters
    go.add_precondition(link(pos(r), dst))
    go.add_effect(pos(r), dst)
    swap = InstantaneousAction("swap", a=Robot, b=Robot)
    a, b = swap.parameters
    swap.add_precondition(Not(Equals(a, b)))
    swap.add_effect(pos(a), pos(b))
    swap.add_effect(pos(b), pos(a))
    rooms = [Object(f"room{i}", Location) for i in range(3)]
    robots = [Object(f"bot{i}", Robot) for i in range(2)]
    dock = InstantaneousAction("dock", r=Robot)
    (rr,) = dock.parameters
    dock.add_precondition(Equals(pos(rr), rooms[2]))
    dock.add_effect(home(rr), True)
    problem = Problem("bots")
    problem.add_objects(rooms + robots)
    problem.add_fluent(pos, default_initial_value=rooms[0])
    problem.add_fluent(link, default_initial_value=False)
    problem.add_fluent(home, default_initial_value=False)
    problem.add_actions([go, swap, dock])
    for x, y in ((0, 1), (1, 2), (1, 0), (2, 1)):
        problem.set_initial_value(link(rooms[x], rooms[y]), True)
    problem.set_initial_value(pos(robots[1]), rooms[1])
    problem.add_goal(home(robots[0]))
    return problem, robots, rooms


_BOTS = _bots_classical()
_BOTS_TASK = ground(_BOTS[0])


@settings(max_examples=25, deadline=None)
@given(st.lists(st.integers(min_value=0, max_value=1000), max_size=8))
def test_the_rewrite_follows_unified_plannings_own_simulator(choices):
    """Every state and applicable-action set agrees with SequentialSimulator's."""
    from unified_planning.shortcuts import SequentialSimulator

    problem, robots, rooms = _BOTS
    task = _BOTS_TASK
    with SequentialSimulator(problem=problem) as sim:
        state, ours = sim.get_initial_state(), task.init
        for choice in [*choices, 0]:
            theirs = {
                " ".join([act.name, *(str(p) for p in params)]): (act, params)
                for act, params in sim.get_applicable_actions(state)
            }
            mine = {
                a.label: a for a in task.actions if not a.is_sensing and a.test(ours)
            }
            assert sorted(mine) == sorted(theirs)
            for bot in robots:
                value = str(state.get_value(problem.fluent("pos")(bot)))
                held = [
                    room.name
                    for room in rooms
                    if ours >> task.atoms.index(("pos", (bot.name, room.name))) & 1
                ]
                assert held == [value]
            label = sorted(mine)[choice % len(mine)]
            state = sim.apply(state, *theirs[label])
            ours = mine[label].apply(ours)
