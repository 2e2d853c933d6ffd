"""The frame sink: a world hands out each camera image with its percepts, on request."""

import numpy as np
import pytest

import worlds


def test_a_world_without_a_sink_keeps_no_image() -> None:
    with worlds.make_world("suitcase", seed=0) as world:
        assert world.frame_sink is None
        world.sense(worlds.CameraRequest("suitcase"))


def test_each_head_camera_image_reaches_the_sink_with_its_percepts() -> None:
    frames: list[worlds.CapturedFrame] = []
    with worlds.make_world("suitcase", seed=0, frame_sink=frames.append) as world:
        percepts = world.sense(worlds.CameraRequest("suitcase"))
        world.sense(worlds.CameraRequest("suitcase"))
        assert len(frames) == 2
        frame = frames[0]
        assert frame.sensor == "camera" and frame.category == "suitcase"
        config = world.camera_config
        assert frame.rgb.shape == (config.height, config.width, 3)
        # The boxes a report draws are the percepts' own segmented regions.
        assert frame.percepts == percepts and all(p.bbox for p in percepts)
        assert frame.believed_pose == world.pose_belief()
        assert frame.evaluator_pose == world.true_pose()


def test_a_captured_frame_needs_an_rgb_image() -> None:
    pose = worlds.Pose2D(0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="H×W×3 uint8"):
        worlds.CapturedFrame("camera", "cup", 0.0, np.zeros((4, 4)), (), pose, pose)
