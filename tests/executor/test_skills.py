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
        raise ValueError("hand camera: point (1.3, -0.7, 0.8) is beyond the arm's reach")

    world = SimpleNamespace(sense=sense, time=0.0)
    ctx = SimpleNamespace(world=world, trace=Trace())
    with pytest.raises(SkillError, match="fine approach impossible: hand camera"):
        hand_look(ctx, "book", (1.3, -0.7, 0.8))  # type: ignore[arg-type]
