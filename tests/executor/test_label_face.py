"""A reading of no label is the label's absence only on the face the label is on.

Unit tests of the rule (:mod:`executor.skills.label_face`) and of the observe
skill that applies it: a pixel reader's *no label* on a face turned away from
the type's label side is not measured, and the step reads again from the
label side.
"""

from __future__ import annotations

import math

import pytest

import anchoring
from executor.skills import SkillConfig
from executor.skills.label_face import LABEL_SIDE_DEG, face_turn, face_unread, read_from

START = (0.0, 0.0)


def _percept(face_deg: float | None, at=(3.0, 1.0), label: float = 0.0):
    attributes: dict = {"label": label, "position": (*at, 0.2)}
    if face_deg is not None:
        attributes["label_face"] = face_deg
    return anchoring.Percept("camera:1", "camera", 0.0, attributes)


def _toward_start(at=(3.0, 1.0)) -> float:
    return math.degrees(math.atan2(-at[1], -at[0])) % 360.0


def test_the_front_toward_the_label_side_reads_no_label() -> None:
    assert face_unread(_percept(_toward_start()), START) is None


@pytest.mark.parametrize("off", [LABEL_SIDE_DEG - 5.0, -(LABEL_SIDE_DEG - 5.0)])
def test_a_front_turned_less_than_the_limit_still_counts(off: float) -> None:
    assert face_unread(_percept(_toward_start() + off), START) is None


@pytest.mark.parametrize("off", [90.0, -90.0, 180.0, LABEL_SIDE_DEG + 5.0])
def test_a_side_or_the_back_is_not_the_labels_face(off: float) -> None:
    why = face_unread(_percept(_toward_start() + off), START)
    assert why is not None
    assert f"{abs((off + 180.0) % 360.0 - 180.0):.0f}°" in why


def test_an_unknown_label_side_makes_any_face_unread() -> None:
    assert face_unread(_percept(_toward_start()), None) == (
        "the side its label is on is not known"
    )


def test_a_reading_without_a_face_heading_is_taken_as_it_is() -> None:
    # the oracle's reader knows the true front and reports no heading
    assert face_unread(_percept(None), START) is None
    assert face_unread(_percept(None), None) is None


def test_the_turn_wraps_around() -> None:
    assert face_turn(359.0, (1.0, 0.0), (0.0, 0.0)) == pytest.approx(179.0)
    assert face_turn(181.0, (1.0, 0.0), (0.0, 0.0)) == pytest.approx(1.0)


def test_the_skill_config_keeps_label_sides_and_refuses_non_finite_ones() -> None:
    config = SkillConfig(label_side={"suitcase": (0, 0)})
    assert config.label_side_of("suitcase") == (0.0, 0.0)
    assert config.label_side_of("cup") is None
    with pytest.raises(ValueError, match="label side of suitcase"):
        SkillConfig(label_side={"suitcase": (math.nan, 0.0)})


def test_a_label_is_read_again_along_the_line_of_sight_only_head_on() -> None:
    case, robot = (3.0, 0.0), (1.85, 0.0)
    assert read_from(robot, case, START, 180.0) == robot  # the front, head-on
    assert read_from(robot, case, START, 180.0 + 40.0) == START  # steep
    assert read_from(robot, case, START, 0.0) == START  # the back
    assert read_from(robot, case, None, 0.0) == robot  # side not known
    assert read_from(robot, case, START, None) == robot  # no face measured
