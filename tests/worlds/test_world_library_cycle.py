import colorsys

import numpy as np
import pytest

from worlds import (
    CameraRequest,
    Grasp,
    HandCameraRequest,
    OperateHolder,
    Place,
    UserMoveRobot,
    make_world,
)
from worlds.library import USER_MOVES


def robot_frame(world, xyz) -> np.ndarray:
    return world.true_pose().to_frame(np.array([xyz], dtype=float))[0]


def hue_gap(a: float, b: float) -> float:
    return min(abs(a - b), 360.0 - abs(a - b))


def same_colour(percepts, reference):
    return min(
        percepts,
        key=lambda p: hue_gap(p.attributes["hue"], reference.attributes["hue"]),
    )


def fine_approach(world, coarse):
    """Look from above the coarse estimate; pick the region of the same colour."""
    return same_colour(world.sense(HandCameraRequest("book", coarse.position)), coarse)


@pytest.mark.parametrize("n", [1, 3, pytest.param(20, marks=pytest.mark.slow)])
def test_the_cataloguing_cycle_runs_for_every_book(n: int) -> None:
    """Tasks 1-5 for each book, with the user's moves from the task list."""
    # One hand look at the head camera's estimate, no servoing: the oracle's
    # exact top faces (the executor's skill servos the pixel detector's).
    with make_world("library", n=n, seed=9, detector="oracle") as world:
        for i in range(1, n + 1):
            # Task 1: the head camera finds the book (the test knows its colour; the
            # executor would have it from the anchor), the hand camera finely.
            r, g, b, _ = world._objects[f"book{i}"].spec.rgba
            hue = colorsys.rgb_to_hsv(r, g, b)[0] * 360.0
            coarse = min(
                world.sense(CameraRequest("book")),
                key=lambda p: hue_gap(p.attributes["hue"], hue),
            )
            fine = fine_approach(world, coarse)
            assert world.apply(Grasp(fine.position)).success, i
            world.apply(UserMoveRobot(USER_MOVES[1]))
            # Task 2: onto the holder, where the camera sees it.
            (holder,) = world.sense(CameraRequest("holder"))
            above = np.array(holder.position) + [0.0, 0.0, 0.25]
            assert world.apply(Place(tuple(above))).success, i
            # Task 3: open, catalogue, close.
            assert world.apply(OperateHolder(True)).success
            assert world.apply(OperateHolder(False)).success
            # Task 4: find it on the holder by its colour, then approach finely.
            coarse = same_colour(world.sense(CameraRequest("book")), fine)
            fine = fine_approach(world, coarse)
            assert world.apply(Grasp(fine.position)).success, i
            world.apply(UserMoveRobot(USER_MOVES[4]))
            # Task 5: onto the second shelf, side by side.
            x, y = world.second_shelf
            slot = robot_frame(world, (x, y + 0.035 * (i - (n + 1) / 2), 0.6))
            assert world.apply(Place(tuple(slot))).success, i
            assert world.true_position(f"book{i}")[2] == pytest.approx(0.54)
        assert world.counters.hand_camera["book"] == 2 * n
        assert world.counters.camera == {"book": 2 * n, "holder": n}
