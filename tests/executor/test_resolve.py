"""The resolver tells look-alikes apart by where they are (the scripted double)."""

import numpy as np
import pytest

import anchoring
import worlds
from executor.double import ScriptedObject, ScriptedWorld
from executor.resolution import ResolutionError
from executor.resolution.resolver import Resolver
from executor.trace import Trace
from tests.executor import cases

SMALL_RED = {"size": 0.3, "hue": 5.0}


def twins(*positions, **kwargs) -> ScriptedWorld:
    """Return identical small red boxes at the given (x, y) (named t0, t1, ...)."""
    return ScriptedWorld(
        [
            ScriptedObject(f"t{i}", "box", (x, y, 0.3), SMALL_RED)
            for i, (x, y) in enumerate(positions)
        ],
        **kwargs,
    )


def resolver(world, mode="absolute", expected=None) -> Resolver:
    return Resolver(world, cases.table(), mode, Trace(), expected)


def planar(anchor: anchoring.Anchor) -> tuple[float, float]:
    return tuple(np.round(anchor.position[:2], 3).tolist())


def turn(world, yaw: float) -> None:
    pose = world.pose_belief()
    world.apply(worlds.MoveTo(worlds.Pose2D(pose.x, pose.y, yaw)))


def test_each_look_alike_is_found_at_its_own_expected_position() -> None:
    # t0 is seen first, but the world model expects p where t1 stands.
    world = twins((3.0, 0.0), (3.0, -0.8))
    run = resolver(world, expected={"p": (3.1, -0.75), "q": (2.9, 0.1)})
    assert planar(run.resolve("p")) == (3.0, -0.8)
    assert planar(run.resolve("q")) == (3.0, 0.0)


def test_a_look_alike_far_from_the_expected_position_is_not_taken() -> None:
    # Only t0 is in view; p is expected well off to the left, out of the view,
    # where nothing stands: turning there finds nothing, so p is not anchored.
    world = twins((3.0, 0.0))
    run = resolver(world, expected={"p": (1.0, 2.5)})
    with pytest.raises(ResolutionError, match=r"nothing in view matches .* near"):
        run.resolve("p")
    assert world.pose_belief().yaw == pytest.approx(np.arctan2(2.5, 1.0))
    assert "p" not in run.manager.anchors


def test_a_new_image_of_an_anchored_object_is_not_anchored_to_a_second_symbol() -> None:
    # No priors: p takes one twin; after a move p is obsolete and the new image
    # has new percept ids, yet q must take the other twin, by position.
    world = twins((3.0, 0.0), (3.0, -0.8))
    run = resolver(world)
    first = planar(run.resolve("p"))
    turn(world, -0.05)
    run.invalidate("p", "the robot moved")
    second = planar(run.resolve("q"))
    assert {first, second} == {(3.0, 0.0), (3.0, -0.8)}


def test_a_moved_object_no_longer_claims_its_old_place() -> None:
    world = twins((3.0, 0.0))
    run = resolver(world)
    assert planar(run.resolve("p")) == (3.0, 0.0)
    turn(world, 0.01)
    run.invalidate("p", "the robot moved")
    with pytest.raises(ResolutionError):
        run.resolve("q")  # the only twin is p's
    run.manipulated("p")
    run.invalidate("p", "the object was moved")
    assert planar(run.resolve("q")) == (3.0, 0.0)


def test_none_mode_rejects_a_look_alike_far_from_the_anchored_spot() -> None:
    # p is anchored at t0 (left, out of view once the robot faces t1): re-detecting
    # p must not take t1, in view 2 m from where p was; it turns back to t0.
    world = twins((2.0, 1.5), (3.0, 0.0))
    run = resolver(world, "none", expected={"p": (2.0, 1.5)})
    assert planar(run.resolve("p")) == (2.0, 1.5)
    turn(world, 0.0)
    assert planar(run.resolve("p")) == (2.0, 1.5)
    assert world.pose_belief().yaw == pytest.approx(np.arctan2(1.5, 2.0))


def test_none_mode_fails_rather_than_take_the_look_alike() -> None:
    world = twins((2.0, 1.5), (3.0, 0.0))
    run = resolver(world, "none", expected={"p": (2.0, 1.5)})
    run.resolve("p")
    world.hidden.add("t0")  # p's object is no longer seen anywhere
    turn(world, 0.0)
    with pytest.raises(ResolutionError, match="nothing in view near"):
        run.resolve("p")


def test_none_mode_does_not_take_the_look_alike_another_symbol_denotes() -> None:
    # q is expected loosely (its prior covers both twins). With q's own object out
    # of sight the only twin in view is p's, nearer p's anchor than where q was:
    # re-detecting q fails instead of taking it.
    world = twins((3.0, 0.0), (3.0, -0.5))
    expected = {"p": (3.0, 0.0), "q": ((3.0, -0.5), 0.5)}
    run = resolver(world, "none", expected=expected)
    assert planar(run.resolve("p")) == (3.0, 0.0)
    assert planar(run.resolve("q")) == (3.0, -0.5)
    world.hidden.add("t1")
    with pytest.raises(ResolutionError, match="nothing in view near"):
        run.resolve("q")


def test_none_mode_close_look_alikes_each_keep_their_own() -> None:
    # 0.25 m apart, each twin lies inside the other's re-detection gate (as two
    # cups told apart by smell): each symbol takes the one nearer its anchor.
    world = twins((3.0, 0.0), (3.0, -0.25))
    run = resolver(world, "none")
    by_y = sorted(run.acquire("box").percepts, key=lambda p: -p.position()[1])
    run.bind("p", by_y[0])
    run.bind("q", by_y[1])
    for _ in range(2):
        assert planar(run.resolve("q")) == (3.0, -0.25)
        assert planar(run.resolve("p")) == (3.0, 0.0)


def test_none_mode_falls_back_to_the_expected_place_when_the_view_moved() -> None:
    # Seen from another station the detected centre moved 0.45 m from where it was
    # detected (the library's cart once books have left it): too far for the last
    # detection's gate, near the world model's expected place. One image, no turn.
    world = twins((2.0, 0.0))
    run = resolver(world, "none", expected={"p": (2.2, 0.0)})
    assert planar(run.resolve("p")) == (2.0, 0.0)
    world.move_object("t0", 2.45, 0.0)
    before = sum(world.counters.camera.values())
    assert planar(run.resolve("p")) == (2.45, 0.0)
    assert sum(world.counters.camera.values()) == before + 1
    assert world.pose_belief().yaw == 0.0


def approach(world, run, x: float) -> None:
    """Drive straight toward +x (the anchors become obsolete, as after gonear)."""
    world.apply(worlds.MoveTo(worlds.Pose2D(x, 0.0, 0.0)))
    for symbol in list(run.manager.anchors):
        run.invalidate(symbol, "the robot moved")


def test_reacquire_after_a_move_accepts_the_object_a_little_off() -> None:
    # From close by the object is measured 0.18 m from where it was seen from
    # afar (odometry, viewpoint): the detections' own 1 cm would gate it out.
    world = twins((3.0, 0.0), (3.0, -0.8))
    run = resolver(world, expected={"p": (3.0, 0.0)})
    run.resolve("p")
    approach(world, run, 1.5)
    world.move_object("t0", 3.1, 0.15)
    anchor = run.resolve("p")
    assert anchor.status is anchoring.AnchorStatus.GROUNDED
    assert planar(anchor) == pytest.approx((3.1, 0.15), abs=0.02)
    assert run.counts["reacquire"] == 1


def test_reacquire_takes_a_fresh_image_before_giving_up_and_again_on_replan() -> None:
    world = twins((3.0, 0.0), (3.0, -0.8))
    run = resolver(world, expected={"p": (3.0, 0.0)})
    run.resolve("p")
    approach(world, run, 1.5)
    world.hidden.add("t0")  # missed by the detector, the look-alike in view
    images = world.counters.camera["box"]
    anchor = run.resolve("p")
    assert anchor.status is anchoring.AnchorStatus.PREDICTED
    assert planar(anchor) == (3.0, 0.0)  # the look-alike 0.8 m off is not taken
    assert world.counters.camera["box"] == images + 2
    assert run.current_percept("p") is None
    world.hidden.clear()  # seen in the next image: a replan's resolve takes one
    anchor = run.resolve("p")
    assert anchor.status in (
        anchoring.AnchorStatus.GROUNDED,
        anchoring.AnchorStatus.TRACKED,
    )
    assert planar(anchor) == (3.0, 0.0)
    assert run.current_percept("p") is anchor.percept


def test_reacquire_does_not_take_a_look_alike_another_symbol_denotes() -> None:
    # q's twin is 0.35 m from p: inside p's Reacquire gate after the move, but
    # q's (obsolete) anchor places q there, so p is only predicted.
    world = twins((3.0, 0.0), (3.0, -0.35))
    run = resolver(world, expected={"p": (3.0, 0.0), "q": (3.0, -0.35)})
    run.resolve("p")
    run.resolve("q")
    approach(world, run, 1.5)
    world.hidden.add("t0")
    anchor = run.resolve("p")
    assert anchor.status is anchoring.AnchorStatus.PREDICTED
    assert planar(anchor) == (3.0, 0.0)
    assert planar(run.resolve("q")) == (3.0, -0.35)
