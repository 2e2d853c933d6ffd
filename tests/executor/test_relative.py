import numpy as np
import pytest

import anchoring
from executor.resolution.relative import RelativeAnchors, pose_of, with_pose
from tests.executor import cases
from tests.executor.test_execute import FETCH, executor


def anchor(symbol: str, x: float, y: float, t: float = 0.0) -> anchoring.Anchor:
    state = anchoring.SpatialState(
        np.array([x, y, 0.5, 0, 0, 0]), np.diag([1e-3, 1e-3, 1e-3, 1, 1, 1])
    )
    return anchoring.Anchor(
        symbol,
        anchoring.the("red"),
        None,
        {},
        state,
        t,
        t,
        anchoring.AnchorStatus.GROUNDED,
    )


def test_a_related_anchor_is_derived_after_the_robot_moved() -> None:
    net = RelativeAnchors()
    p, q = anchor("p", 1.0, 0.0), anchor("q", 1.0, 0.5)
    net.grounded(p)
    net.grounded(q)
    net.robot_moved()
    assert net.derived(q, 1.0) is None  # nothing seen yet in this epoch
    net.grounded(anchor("p", 1.1, -0.05, 1.0))  # p seen again, shifted by drift
    derived = net.derived(q, 1.0)
    assert derived is not None
    np.testing.assert_allclose(derived.position[:2], [1.1, 0.45], atol=1e-6)
    assert derived.position[2] == 0.5 and derived.time == 1.0


def test_a_manipulated_object_loses_its_relations() -> None:
    net = RelativeAnchors()
    net.grounded(anchor("p", 1.0, 0.0))
    net.grounded(anchor("q", 1.0, 0.5))
    net.manipulated("q")
    net.robot_moved()
    net.grounded(anchor("p", 1.0, 0.0, 1.0))
    assert net.derived(anchor("q", 1.0, 0.5), 1.0) is None


def test_pose_round_trip_keeps_height_and_velocity() -> None:
    a = anchor("p", 2.0, 3.0)
    pose = pose_of(a, 0)
    assert pose.mean.tolist() == [2.0, 3.0, 0.0]
    b = with_pose(a, pose, 4.0)
    np.testing.assert_allclose(b.state.x, a.state.x)
    assert b.time == 4.0


@pytest.fixture(scope="module")
def plans():
    from executor.runner import PlanCache

    return PlanCache()


def test_relative_mode_re_anchors_the_other_candidate_without_a_camera(plans) -> None:
    relative = 0
    for sweet in ("p", "q"):
        world = cases.boxes(sweet=sweet)
        run = executor(world, "relative", solver=plans)
        outcome = run.execute(FETCH)
        assert outcome.success, outcome.reason
        assert world.held == sweet
        relative += run.resolver.counts["relative"]
    assert relative >= 1
