"""The library's base parks within the arm's reach of what the hand must reach.

The arm's reach and the base's odometry error are the robot's published spec;
a point beyond the reach moves the base toward it before the hand camera looks
or the gripper closes, so no look is asked from a parking it cannot be taken
from, and the skill says the robot moved.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest

import worlds
from executor.percepts import to_robot_frame
from executor.scenarios.library.reach import parking
from executor.scenarios.library.skills import LibrarySkills
from executor.skills import SkillResult
from executor.trace import Trace

STILL = worlds.MotionNoise(0.0, 0.0, 0.0)


class Base:
    """A world port's base: the pose belief, and the moves commanded."""

    def __init__(self, pose: worlds.Pose2D) -> None:
        self.pose = pose
        self.moves: list[worlds.Pose2D] = []
        self.time = 0.0

    def pose_belief(self) -> worlds.Pose2D:
        return self.pose

    def apply(self, command: worlds.Command) -> worlds.CommandResult:
        assert isinstance(command, worlds.MoveTo)
        self.moves.append(command.believed_pose)
        self.pose = command.believed_pose
        return worlds.CommandResult(True)


@pytest.mark.parametrize("distance", [0.5, 1.0, 1.4])
def test_a_point_within_reach_needs_no_parking(distance: float) -> None:
    assert parking((0.0, distance, 0.8), 1.4, 0.05, STILL) is None


@pytest.mark.parametrize("distance", [1.41, 1.6, 2.5])
def test_a_point_beyond_reach_lies_the_margin_inside_it_after_the_move(
    distance: float,
) -> None:
    angle = 0.3
    point = (distance * math.cos(angle), distance * math.sin(angle), 0.8)
    move = parking(point, 1.4, 0.05, STILL)
    assert move is not None and move.yaw == 0.0
    after = math.hypot(point[0] - move.x, point[1] - move.y)
    assert after == pytest.approx(1.35)


def test_the_move_s_own_drift_widens_the_margin() -> None:
    point = (1.6, 0.0, 0.8)
    still = parking(point, 1.4, 0.05, STILL)
    drifting = parking(point, 1.4, 0.05, worlds.MotionNoise(0.02, 0.02, 0.01))
    assert still is not None and drifting is not None
    assert drifting.x > still.x


def test_a_margin_outside_zero_to_the_reach_is_refused() -> None:
    with pytest.raises(ValueError, match="margin"):
        parking((2.0, 0.0, 0.8), 1.4, 1.4, STILL)


def test_the_skills_park_closer_before_a_look_beyond_the_arm_s_reach() -> None:
    skills = LibrarySkills(robot=worlds.RobotConfig(arm=worlds.ArmConfig(reach=1.4)))
    base = Base(worlds.Pose2D(0.0, 0.0, -0.6))
    ctx = SimpleNamespace(world=base, trace=Trace())
    book = base.pose.from_frame(np.array([[1.21, -0.73, 0.85]]))[0]  # 1.41 m off
    local = skills._within_reach(ctx, book)  # type: ignore[arg-type]
    assert len(base.moves) == 1 and skills.state.parked
    assert math.hypot(local[0], local[1]) <= 1.4 - skills.config.reach_margin
    assert np.allclose(local, to_robot_frame(book, base.pose))
    # Within reach now: a second look parks nowhere else.
    skills._within_reach(ctx, book)  # type: ignore[arg-type]
    assert len(base.moves) == 1
    assert [r["kind"] for r in ctx.trace.records] == ["parking"]


def test_a_skill_that_parked_closer_says_the_robot_moved() -> None:
    skills = LibrarySkills(robot=worlds.RobotConfig(arm=worlds.ArmConfig(reach=1.4)))
    base = Base(worlds.Pose2D(0.0, 0.0, 0.0))
    ctx = SimpleNamespace(world=base, trace=Trace())

    def look_far(ctx, call) -> SkillResult:
        skills._within_reach(ctx, (1.5, 0.0, 0.8))
        return SkillResult(True)

    result = skills._noting_parking(look_far)(ctx, None)  # type: ignore[arg-type]
    assert result.success and result.moved
    result = skills._noting_parking(look_far)(ctx, None)  # type: ignore[arg-type]
    assert not result.moved  # already within reach: no move this time
