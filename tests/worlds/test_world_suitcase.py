import math

import pytest

from worlds import CameraRequest, MoveTo, Pose2D, make_world
from worlds.suitcase import DESCRIPTIONS, GROUNDING


@pytest.fixture(scope="module")
def suitcases():
    with make_world("suitcase", seed=7) as world:
        yield world


def stand_before(world, name: str, distance: float, behind: bool = False) -> None:
    """Drive (true pose = belief, no noise needed here) to face a suitcase."""
    world.reset(world.seed)
    x, y, _ = world.true_position(name)
    obj_yaw = world._objects[name].yaw
    side = -1.0 if behind else 1.0
    sx = x + side * distance * math.cos(obj_yaw)
    sy = y + side * distance * math.sin(obj_yaw)
    world.apply(MoveTo(Pose2D(sx, sy, math.atan2(y - sy, x - sx))))


def nearest(world, name: str):
    truth = world.true_pose()
    x, y, _ = world.true_position(name)
    rel = truth.inverse().compose(Pose2D(x, y, 0.0))
    percepts = world.sense(CameraRequest("suitcase"))
    return min(
        percepts, key=lambda p: math.hypot(p.position[0] - rel.x, p.position[1] - rel.y)
    )


def test_the_label_is_unreadable_from_far(suitcases) -> None:
    suitcases.reset(suitcases.seed)
    percepts = suitcases.sense(CameraRequest("suitcase"))
    assert len(percepts) == 3
    assert all("label" not in p.attributes for p in percepts)


def test_the_label_is_readable_from_near(suitcases) -> None:
    stand_before(suitcases, suitcases.labelled, 1.0)
    assert nearest(suitcases, suitcases.labelled).attributes["label"] == 1.0


def test_at_the_stand_off_the_reader_says_no_label_on_an_unlabelled_suitcase(
    suitcases,
) -> None:
    other = "c" if suitcases.labelled == "b" else "b"
    stand_before(suitcases, other, 1.15)
    assert nearest(suitcases, other).attributes["label"] == 0.0


def test_near_an_unlabelled_suitcase_the_oracle_says_no_label() -> None:
    # From 1 m the lower image border cuts the small case: the oracle says no
    # label where the part of the front a label stands on is in the image; the
    # pixel reader says nothing of a face the border cuts (the scenario stands
    # 1.15 m off).
    with make_world("suitcase", seed=7, detector="oracle") as oracle:
        other = "c" if oracle.labelled == "b" else "b"
        stand_before(oracle, other, 1.0)
        assert nearest(oracle, other).attributes["label"] == 0.0


def test_the_oracle_cannot_read_the_label_from_behind() -> None:
    with make_world("suitcase", seed=7, detector="oracle") as oracle:
        stand_before(oracle, oracle.labelled, 1.0, behind=True)
        assert "label" not in nearest(oracle, oracle.labelled).attributes


def test_the_pixel_reader_sees_no_label_on_the_back() -> None:
    # The back face is as wide as the front: a reader of pixels cannot tell
    # them apart and reads the face it sees, which has no label.
    with make_world("suitcase", seed=7, detector="pixels") as pixels:
        stand_before(pixels, pixels.labelled, 1.0, behind=True)
        attributes = nearest(pixels, pixels.labelled).attributes
        assert attributes.get("label") == 0.0
        # ...and says which face it read: the back, turned away from the start
        back = pixels._objects[pixels.labelled].yaw + math.pi
        face = math.radians(attributes["label_face"]) + pixels._truth.yaw
        assert abs(math.remainder(face - back, 2 * math.pi)) < math.radians(10.0)


def test_colour_and_size_separate_a_from_b_and_c(suitcases) -> None:
    suitcases.reset(suitcases.seed)
    percepts = suitcases.sense(CameraRequest("suitcase"))
    large = [
        p
        for p in percepts
        if p.attributes["size"] > GROUNDING["suitcase"]["large"]["params"][1]
    ]
    assert len(large) == 1
    assert 80.0 < large[0].attributes["hue"] < 170.0
    dark = [p for p in percepts if p.attributes["value"] < 0.2]
    assert len(dark) == 2


def test_positions_and_label_vary_with_the_seed() -> None:
    labelled, positions = set(), set()
    for seed in range(6):
        with make_world("suitcase", seed=seed) as world:
            labelled.add(world.labelled)
            positions.add(round(world.true_position("a")[0], 3))
    assert labelled == {"b", "c"}
    assert len(positions) == 6


def test_descriptions_use_only_grounded_predicates() -> None:
    assert set(DESCRIPTIONS) == {"a", "b", "c"}
    for description in DESCRIPTIONS.values():
        table = GROUNDING[description["type"]]
        assert description["predicates"] <= set(table)
    assert GROUNDING["suitcase"]["white-label"]["attribute"] == "label"


def test_expected_positions_are_near_but_not_the_truth(suitcases) -> None:
    suitcases.reset(suitcases.seed)
    expected = suitcases.expected_positions()
    for name, (x, y) in expected.items():
        tx, ty, _ = suitcases.true_position(name)
        assert 0.0 < math.hypot(x - tx, y - ty) < 0.8


def test_negative_prior_error_is_rejected() -> None:
    with pytest.raises(ValueError, match="prior_sd"):
        make_world("suitcase", prior_sd=-0.1)
