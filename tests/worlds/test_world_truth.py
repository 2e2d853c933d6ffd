"""The worlds' evaluator-only truth about what the gripper holds."""

import numpy as np
import pytest

from worlds import Grasp, MoveTo, Pose2D, make_world


def test_held_object_names_the_grasped_object_and_none_before() -> None:
    with make_world("coffee", seed=2) as world:
        assert world.held_object() is None
        x, y, z = world.true_position("cup2")
        world.apply(MoveTo(Pose2D(x - 0.45, y, 0.0)))
        point = world.true_pose().to_frame(np.array([[x, y, z]]))[0]
        assert world.apply(Grasp(tuple(point))).success
        assert world.held_object() == "cup2"


def test_held_object_refuses_a_closed_world() -> None:
    world = make_world("suitcase", seed=0)
    world.close()
    with pytest.raises(RuntimeError, match="closed"):
        world.held_object()
