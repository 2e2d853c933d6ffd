"""What the robot's own images showed: which anchors may have moved or been swapped."""

import numpy as np

import worlds
from executor.double import ScriptedObject, ScriptedWorld
from executor.resolution.unseen import Unseen, Watch

CUPS = {"a": ("cup", np.array([1.0, 0.5])), "b": ("cup", np.array([1.0, -0.5]))}


def _watched(fail=()) -> tuple[ScriptedWorld, Watch]:
    cups = [
        ScriptedObject(name, "cup", (float(x), float(y), 0.8))
        for name, (_, (x, y)) in CUPS.items()
    ]
    world = ScriptedWorld(cups, fov_deg=70.0, fail_acquisitions=fail)
    return world, Watch(world, Unseen(), lambda: CUPS, lambda p, q: True)


def test_what_the_last_look_did_not_show_may_have_moved() -> None:
    world, watch = _watched()
    watch.sense(worlds.CameraRequest("cup"))  # from the start, both in view
    watch.apply(worlds.MoveTo(worlds.Pose2D(0.0, 0.5, 0.0)))  # facing a only
    watch.sense(worlds.CameraRequest("cup"))
    watch.apply(worlds.Wait(1.0))
    unseen = watch.unseen
    assert unseen.place_unsure_since("b", world.time - 0.5)
    assert not unseen.place_unsure_since("a", 0.0)
    assert not unseen.identity_unsure_since("a", 0.0)  # a was seen: no swap


def test_a_failed_look_shows_nothing_and_look_alikes_may_be_swapped() -> None:
    world, watch = _watched(fail=(0,))
    assert watch.sense(worlds.CameraRequest("cup")) == ()
    watch.apply(worlds.Wait(1.0))
    assert watch.unseen.identity_unsure_since("a", 0.0)
    assert watch.unseen.identity_unsure_since("b", 0.0)
    assert watch.counters is world.counters and watch.time == world.time


def test_without_an_image_since_the_last_boundary_the_look_before_stands() -> None:
    world, watch = _watched()
    watch.sense(worlds.CameraRequest("cup"))  # from the start, both in view
    watch.apply(worlds.Wait(1.0))
    watch.apply(worlds.Wait(1.0))
    assert not watch.unseen.place_unsure_since("a", 0.0)
    assert not watch.unseen.place_unsure_since("b", 0.0)


def _one_found(fail=()) -> tuple[ScriptedWorld, Watch]:
    """Both cups in the world, only ``a`` anchored, one look-alike not found yet."""
    world, _ = _watched(fail)
    only_a = {"a": CUPS["a"]}
    unfound = {"a": 1}
    watch = Watch(world, Unseen(), lambda: only_a, lambda p, q: True, lambda _: unfound)
    return world, watch


def test_one_out_of_sight_with_a_look_alike_not_found_may_be_swapped() -> None:
    world, watch = _one_found(fail=(0,))
    assert watch.sense(worlds.CameraRequest("cup")) == ()  # a person before the camera
    watch.apply(worlds.Wait(1.0))
    assert watch.unseen.identity_unsure_since("a", 0.0)


def test_the_look_alike_not_found_seen_away_from_the_anchors_is_not_swapped() -> None:
    world, watch = _one_found()
    watch.sense(worlds.CameraRequest("cup"))  # from the start, both in view
    watch.apply(worlds.MoveTo(worlds.Pose2D(0.0, -0.5, 0.0)))  # facing b only
    assert len(watch.sense(worlds.CameraRequest("cup"))) == 1
    watch.apply(worlds.Wait(1.0))
    assert watch.unseen.place_unsure_since("a", world.time - 0.5)  # a out of view
    assert not watch.unseen.identity_unsure_since("a", 0.0)  # b in view, unanchored
