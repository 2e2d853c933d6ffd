"""The traffic world's PDDL, frame rate and evaluator-only percept sources."""

import math

import numpy as np
import pytest

import planner
from worlds import CameraRequest, MoveTo, Pose2D, Wait, make_world
from worlds.traffic import ROAD_GRAPH, TrafficWorld


def test_the_shipped_pddl_plans_following_car1_node_by_node() -> None:
    with make_world("traffic", seed=0) as world:
        domain, problem = world.pddl_files()
    result = planner.solve(planner.read_problem(domain, problem))
    assert result.status is planner.Status.SOLVED
    assert planner.to_lisp(result.plan) == (
        "((follow car1 west under-bridge) (follow car1 under-bridge east) (:success))"
    )
    # The PDDL's roads are the road graph's edges.
    text = domain.read_text() + problem.read_text()
    for edge in ROAD_GRAPH["edges"]:
        assert f"(road {edge['from']} {edge['to']})" in text


@pytest.mark.parametrize("rate", [0.0, -5.0, math.inf])
def test_bad_frame_rates_are_refused(rate) -> None:
    with pytest.raises(ValueError, match="frame rate"):
        TrafficWorld(frame_rate=rate)


def test_the_evaluator_learns_which_car_made_each_percept() -> None:
    with make_world("traffic", seed=2) as world:
        assert world.frame_rate == 10.0
        world.apply(MoveTo(Pose2D(0.0, 0.0, 0.0)))  # over the bridge
        world.apply(Wait(world.meet_time - 2.0 - world.time))  # both cars in view
        percepts = world.sense(CameraRequest("car"))
        assert len(percepts) == 2
        pose = world.true_pose()
        for percept in percepts:
            # Nothing on the percept names the car...
            assert not {"car1", "car2", "name"} & set(percept.attributes)
            # ...but the evaluator's record agrees with the geometry: car1 lies
            # along x (the lower road), car2 along y (on the deck).
            x, y = pose.from_frame(np.array([percept.position]))[0][:2]
            expected = "car1" if abs(y) < abs(x) else "car2"
            assert world.percept_source(percept.percept_id) == expected
        assert world.percept_source(percepts[0].percept_id + 1000) is None
        world.reset(2)
        assert world.percept_source(percepts[0].percept_id) is None
