"""End to end: plan, anchor and execute the seed scenarios in their pybullet worlds."""

import math
from pathlib import Path

import pytest

import worlds
from executor.runner import PlanCache, run_in_world
from executor.scenario import Scenario
from executor.scenarios import SCENARIOS
from executor.trace import Trace


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


def near(world, name: str) -> float:
    pose, (x, y, _) = world.true_pose(), world.true_position(name)
    return math.hypot(pose.x - x, pose.y - y)


@pytest.mark.parametrize("mode", ["none", "absolute", "relative"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_suitcase_ends_before_the_labelled_suitcase(seed, mode, plans) -> None:
    with worlds.make_world("suitcase", seed=seed) as world:
        trace = Trace()
        report = run_in_world("suitcase", world, seed, mode, trace=trace, plans=plans)
        assert report.success, report.reason
        assert near(world, world.labelled) < 1.3
        # b and c are alike in the world model: symbol b denotes whichever small
        # black suitcase Find chose, so the label read decides the branch.
        observed = trace.of_kind("branch")[0]["observed"]["white-label b"]
        assert report.steps == (2 if observed else 3)
        assert report.mv_operations == sum(world.counters.camera.values()) > 0
        assert report.hand_camera == sum(world.counters.hand_camera.values())


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_coffee_grasps_the_coffee_and_never_the_chocolate(seed, plans) -> None:
    with worlds.make_world("coffee", seed=seed) as world:
        trace = Trace()
        report = run_in_world(
            "coffee", world, seed, "absolute", trace=trace, plans=plans
        )
        assert report.success, report.reason
        held = [n for n in ("cup1", "cup2") if world._objects[n].held]
        assert held == [world.coffee_in]
        grasps = [r for r in trace.of_kind("step") if r["action"].startswith("grasp")]
        assert len(grasps) == 1
        assert trace.of_kind("ambiguity")[0]["distinguishing"] == ["coffee"]
        assert world.counters.nose >= 1


def test_report_json_has_the_issue_keys(plans) -> None:
    with worlds.make_world("suitcase", seed=0) as world:
        data = run_in_world("suitcase", world, 0, plans=plans).to_json()
    assert set(data) == {
        "scenario",
        "seed",
        "mode",
        "success",
        "steps",
        "mv_operations",
        "replans",
        "anchoring",
        "hand_camera",
        "failed_acquisitions",
    }
    assert set(data["anchoring"]) == {"find", "track", "reacquire", "relative"}


def test_every_scenario_names_a_registered_world() -> None:
    assert all(spec.world in worlds.WORLDS for spec in SCENARIOS.values())
    with pytest.raises(ValueError, match="world name"):
        Scenario("", "", "", Path("."))
