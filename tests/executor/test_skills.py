import math

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from executor.skills import SkillConfig, SkillResult, split_atom, standoff_pose

coord = st.floats(-20, 20, allow_nan=False)


@given(coord, coord, coord, coord, st.floats(0.1, 3.0))
def test_the_standoff_pose_faces_the_target_at_the_distance(rx, ry, tx, ty, d) -> None:
    assume(math.hypot(tx - rx, ty - ry) > 1e-3)
    pose = standoff_pose((rx, ry), (tx, ty), d)
    assert math.hypot(tx - pose.x, ty - pose.y) == pytest.approx(d, rel=1e-9)
    bearing = math.atan2(ty - pose.y, tx - pose.x)
    assert math.remainder(bearing - pose.yaw, math.tau) == pytest.approx(0.0, abs=1e-9)


def test_a_failed_skill_must_say_why() -> None:
    with pytest.raises(ValueError, match="must say why"):
        SkillResult(False)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.inf, math.nan])
def test_standoff_must_be_positive(bad) -> None:
    with pytest.raises(ValueError, match="stand-off"):
        SkillConfig(standoff={"box": bad})


def test_split_atom() -> None:
    assert split_atom("near a b") == ("near", ("a", "b"))


def test_needs_resolve_targets_first_and_check_their_entries() -> None:
    from executor.skills import OBSTACLE, TARGET, Needs, Skill, SkillResult

    needs = Needs(targets=("cart", 0), obstacles=("holder",))
    assert needs.resolve(("book1",)) == (
        ("cart", TARGET),
        ("book1", TARGET),
        ("holder", OBSTACLE),
    )
    for bad in ({"targets": ("",)}, {"targets": (-1,)}, {"targets": (True,)}):
        with pytest.raises(ValueError, match="bad needs entry"):
            Needs(**bad)
    with pytest.raises(ValueError, match="named twice"):
        Needs(targets=("cart",), obstacles=("cart",))
    plain = Skill(lambda ctx, call: SkillResult(True), arity=2)
    assert plain.anchored(("a", "a")) == (("a", TARGET),)


def test_a_hand_camera_look_out_of_reach_is_a_failed_skill_not_a_crash() -> None:
    """The world refuses a hand-camera point beyond the arm's reach (ValueError)."""
    from types import SimpleNamespace

    from executor.skills import SkillError
    from executor.skills.hand_camera import hand_look
    from executor.trace import Trace

    def sense(request):
        raise ValueError(
            "hand camera: point (1.3, -0.7, 0.8) is beyond the arm's reach"
        )

    world = SimpleNamespace(sense=sense, time=0.0)
    ctx = SimpleNamespace(world=world, trace=Trace())
    with pytest.raises(SkillError, match="fine approach impossible: hand camera"):
        hand_look(ctx, "book", (1.3, -0.7, 0.8))  # type: ignore[arg-type]


class _Port:
    """A world port of one robot pose: moves are recorded and always succeed."""

    def __init__(self) -> None:
        import worlds

        self.pose = worlds.Pose2D(0.0, 0.0, 0.0)
        self.moves: list = []
        self.time = 0.0

    def pose_belief(self):
        return self.pose

    def apply(self, command):
        from worlds import CommandResult

        self.moves.append(command.believed_pose)
        self.pose = command.believed_pose
        return CommandResult(True, "moved")


def _observe(images, planned=True):
    """Run the default observe of ``tagged p`` on a scripted sequence of images."""
    from types import SimpleNamespace

    import anchoring
    from executor.skills import SkillCall
    from executor.skills.defaults import observe
    from tests.executor import cases

    seen = iter(images)

    def percept(attributes):
        return anchoring.Percept("c:1", "camera", 0.0, attributes)

    port = _Port()
    ctx = SimpleNamespace(
        world=port,
        table=cases.table(),
        skill_config=SkillConfig(standoff={"box": 1.0}),
        current_percept=lambda symbol: percept(next(seen)),
    )
    call = SkillCall("observe", ("p",), {}, observes=("tagged p",), planned=planned)
    return observe(ctx, call), port.moves  # type: ignore[arg-type]


def test_observe_reads_again_from_the_stand_off_of_the_closer_view() -> None:
    # The first image holds the box 1.6 m ahead without its label (too far to
    # read): the robot drives to 1 m short of where that image places it.
    import numpy as np

    result, moves = _observe(
        [
            {"position": np.array([1.6, 0.2, 0.3])},
            {"position": np.array([1.6, 0.2, 0.3]), "label": 1.0},
        ]
    )
    assert result.success and result.moved
    assert result.observations == {"tagged p": True}
    (goal,) = moves
    assert math.hypot(1.6 - goal.x, 0.2 - goal.y) == pytest.approx(1.0)


def test_a_verification_observe_from_the_stand_off_already_does_not_move() -> None:
    # The goal check looks again its own way (detects again, moves around).
    import numpy as np

    result, moves = _observe([{"position": np.array([1.0, 0.0, 0.3])}], planned=False)
    assert not result.success and not moves
    assert "could not measure tagged p" in result.message


def test_the_plan_observe_from_the_stand_off_already_reads_from_nearer() -> None:
    # Standing at the stand-off already, the plan's own reading that measured
    # nothing is taken again from 0.8 of it, on the line of sight.
    import numpy as np

    result, moves = _observe(
        [
            {"position": np.array([1.0, 0.0, 0.3])},
            {"position": np.array([1.0, 0.0, 0.3]), "label": 1.0},
        ]
    )
    assert result.success and result.moved
    assert result.observations == {"tagged p": True}
    (goal,) = moves
    assert math.hypot(1.0 - goal.x, 0.0 - goal.y) == pytest.approx(0.8)
