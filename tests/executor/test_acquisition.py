"""``--mode accuracy``: the prediction, the skip/acquire decision per skill, recovery.

The library's task steps run on the scripted double (as in the Table I counting
tests) with the library's declared needs and tolerances; the skills only succeed,
except where a test makes one fail.
"""

import math

import numpy as np
import pytest

from anchoring.poses import PoseEstimate
from executor.cli import main
from executor.configuration import AnchoringConfig
from executor.resolution.accuracy import LEVEL, odometry_cov
from executor.runner import PlanCache
from executor.scenarios.library.skills import ARITY, NEEDS, LibrarySkills
from executor.skills import Needs, Skill, SkillResult
from executor.symbols import symbol_table
from tests.executor import cases
from tests.executor.scenarios.test_library_counts import double, replace, succeed
from worlds.library import descriptions, grounding
from worlds.library.problem_pddl import library_problem

ODOMETRY = (0.03, 0.03)


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


@pytest.fixture(scope="module")
def domain() -> str:
    from executor.scenarios_pddl import scenario_files

    return scenario_files("library")[0].read_text(encoding="utf-8")


def skills(runs=None) -> dict[str, Skill]:
    table = {name: succeed for name in NEEDS}
    table["user-moves-robot"] = LibrarySkills().user_moves_robot
    table["replace-cart"] = replace
    table.update(runs or {})
    return {
        name: Skill(run, arity=ARITY.get(name, 1), needs=NEEDS[name])
        for name, run in table.items()
    }


def executor_for(n, plans, domain, runs=None, mode="accuracy", extra=None):
    world = double()
    table = symbol_table(grounding(n), descriptions(n, 1))
    executor = cases.build(
        world,
        table,
        skills={**skills(runs), **(extra or {})},
        mode=mode,
        anchoring_config=AnchoringConfig(retries=3, odometry=ODOMETRY),
    )
    return world, executor, plans(domain, library_problem(n, 1))


def camera_before_each_step(executor) -> list[tuple[str, int]]:
    """Return (action, head-camera acquisitions just before it) for every step."""
    out, images = [], 0
    for record in executor.trace.records:
        if record["kind"] == "acquisition" and record.get("sensor") == "camera":
            images += 1
        elif record["kind"] == "step":
            out.append((record["action"].split()[0].strip("("), images))
            images = 0
    return out


def test_odometry_prediction_matches_monte_carlo(plans, domain) -> None:
    """The predicted Eq. 1 accuracy against sampled parkings of the robot."""
    _, executor, _ = executor_for(1, plans, domain)
    acquisition = executor.accuracy
    net = acquisition.net
    detection = np.diag([4e-4, 2.25e-4, 1e-6])
    net.ground(PoseEstimate("cart", np.array([0.6, -0.8, 0.0]), detection, 0))
    net.robot_moved()
    net.robot_moved()
    robot = executor.world.pose_belief()
    target = np.array([0.6, -0.8])
    rng = np.random.default_rng(7)
    samples = 200_000
    for eps, odometry in ((0.07, (0.03, 0.0)), (0.07, (0.03, 0.03)), (0.12, ODOMETRY)):
        acquisition.odometry = odometry
        predicted = acquisition.predict("cart", eps)
        assert predicted.source == "predicted"
        # Two parkings, each off by (dx, dy, dθ): the object, seen from the
        # believed pose, is displaced by the position error and by the heading
        # error turning the robot-object vector.
        error = rng.multivariate_normal([0, 0], detection[:2, :2], samples)
        lever = target - np.array([robot.x, robot.y])
        for _ in range(2):
            sd_xy, sd_yaw = odometry
            error += rng.normal(0.0, sd_xy, (samples, 2))
            theta = rng.normal(0.0, sd_yaw, samples)
            turned = np.stack(
                [
                    np.cos(theta) * lever[0] - np.sin(theta) * lever[1],
                    np.sin(theta) * lever[0] + np.cos(theta) * lever[1],
                ],
                axis=1,
            )
            error += turned - lever
        sampled = float(np.mean(np.all(np.abs(error) < eps, axis=1)))
        if odometry[1] == 0.0:
            assert predicted.accuracy == pytest.approx(sampled, abs=0.01)
        else:
            # Isotropic σ_θ² d² is conservative: a heading error moves the
            # object across the line of sight only.
            assert predicted.accuracy <= sampled + 0.01
            assert predicted.accuracy >= sampled - 0.15


def test_odometry_grows_with_the_moves_since_the_epoch() -> None:
    one = odometry_cov(1, 2.0, ODOMETRY)
    assert np.allclose(odometry_cov(3, 2.0, ODOMETRY), 3 * one)
    assert odometry_cov(0, 2.0, ODOMETRY).sum() == 0.0


def test_each_skill_acquires_only_when_its_tolerance_needs_it(
    plans,
    domain,
) -> None:
    world, executor, plan = executor_for(3, plans, domain)
    outcome = executor.execute(plan)
    assert outcome.success, outcome.reason
    steps = camera_before_each_step(executor)
    first_book = steps[: steps.index(("put-on-cart", 1)) + 1]
    # Book 1: the cart and the holder are found at the cart (nothing predicts
    # them); the holder is not acquired again at the holder station (predicted
    # from that detection through one parking: within the hand camera's view).
    assert first_book[0] == ("take-from-cart", 2)
    assert all(images == 0 for action, images in first_book[1:-1])
    # Task 5 needs the cart within the second shelf's margin (7 cm): after two
    # parkings the prediction falls short, so the cart is acquired every time,
    # and Task 1 of the next book uses that image.
    puts = [images for action, images in steps if action == "put-on-cart"]
    assert puts == [1, 1, 1]
    later = [images for action, images in steps if action != "put-on-cart"][1:]
    assert sum(later) == 0
    assert sum(world.counters.camera.values()) == 2 + 3
    assert executor.resolver.counts["predicted"] > 0
    assert executor.state.recoveries == 0


def test_a_tight_tolerance_makes_the_skill_acquire(plans, domain) -> None:
    tight = Needs(("holder",), (), (("holder", 0.005),))
    extra = {"take-from-holder": Skill(succeed, needs=tight)}
    _, executor, plan = executor_for(2, plans, domain, extra=extra)
    assert executor.execute(plan).success
    steps = camera_before_each_step(executor)
    assert all(images >= 1 for action, images in steps if action == "take-from-holder")
    prediction = executor.accuracy.predict("holder", 0.005)
    assert prediction.accuracy < LEVEL


def test_a_wrongly_skipped_acquisition_is_recovered_and_counted(
    plans,
    domain,
) -> None:
    """A placing that misses the holder (given it without an image) is retried."""
    missed = []

    def place(ctx, call) -> SkillResult:
        if not missed:
            missed.append(call.anchors["holder"].position)
            return SkillResult(False, "the book landed off the holder")
        return SkillResult(True)

    world, executor, plan = executor_for(2, plans, domain, {"place-on-holder": place})
    outcome = executor.execute(plan)
    assert outcome.success and outcome.replans == 0
    assert executor.state.recoveries == 1
    (recovery,) = executor.trace.of_kind("recovery")
    assert recovery["skipped"] == ["cart", "holder"]
    assert recovery["reason"] == "the book landed off the holder"
    # Book 1's two finds, the recovery's two detections, Task 5's two carts.
    assert sum(world.counters.camera.values()) == 2 + 2 + 2


def test_a_failure_with_detected_anchors_is_no_recovery(plans, domain) -> None:
    failed = []

    def take(ctx, call) -> SkillResult:
        if not failed:
            failed.append(True)
            return SkillResult(False, "the grasp missed")
        return SkillResult(True)

    _, executor, plan = executor_for(1, plans, domain, {"take-from-cart": take})
    executor.solver = None  # no replan: the failure ends the run
    outcome = executor.execute(plan)
    assert not outcome.success and executor.state.recoveries == 0


def test_accuracy_mode_on_skills_without_tolerances_exits_2(capsys) -> None:
    assert main(["run", "suitcase", "--mode", "accuracy"]) == 2
    err = capsys.readouterr().err
    assert "'gonear'" in err and "'observe'" in err and "tolerance" in err
    assert "Traceback" not in err


def test_needs_tolerances_are_checked() -> None:
    with pytest.raises(ValueError):
        Needs(("cart",), (), (("holder", 0.1),))
    with pytest.raises(ValueError):
        Needs(("cart",), (), (("cart", 0.0),))
    assert not Needs(("cart",)).stated and Needs().stated
    assert math.isclose(NEEDS["take-from-holder"].tolerance_of(("b",))["holder"], 0.2)


def test_the_detection_chosen_may_be_another_object_than_the_target(
    plans, domain
) -> None:
    """Sec. II-C: detect what raises the needed accuracies most, here the obstacle.

    The holder (the target, 10 cm) and the cart (an obstacle, 4 cm) are both
    short after two parkings. Detecting the holder (σ² 1e-3) would leave the
    cart derived through the relation, too coarse for 4 cm; detecting the cart
    (σ² 1e-4) also gives the holder through the relation within 10 cm.
    """
    _, executor, plan = executor_for(1, plans, domain)
    assert executor.execute(plan).success
    acquisition = executor.accuracy
    executor._robot_moved()
    executor._robot_moved()
    needed = {"holder": 0.1, "cart": 0.04}
    assert all(acquisition.predict(s, e).accuracy < LEVEL for s, e in needed.items())
    variances = {"cart": 1e-4, "holder": 1e-3}
    acquisition._detection_cov = lambda s: np.diag([variances[s]] * 2 + [1e-6])
    assert acquisition.choose(needed) == "cart"
    variances.update(cart=1e-3, holder=1e-4)  # the other way round: the target
    assert acquisition.choose({"holder": 0.04, "cart": 0.1}) == "holder"
