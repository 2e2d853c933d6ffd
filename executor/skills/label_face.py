"""When a reading of *no label* is the label's absence: the face it was read on.

A label reader that works on pixels reads the widest vertical face of a region
and reports the heading of that face's outward normal (``label_face``, in the
believed world frame once converted). A box's back is as wide as its front and
looks the same: *no label* on the back says nothing of the front. A reading of
no label counts only on the face the object's type carries its label on, the
face turned toward the type's label side
(:attr:`~executor.skills.contract.SkillConfig.label_side`); on another face, or
for a type whose label side is not known, the atom is not measured (the step
reads again, from the label side). A reading that shows a label is a label
whatever face it is on; a reading without a face heading (the oracle knows the
true front) is taken as it is.
"""

from __future__ import annotations

import math

import numpy as np

import anchoring

#: A face counts as the label's when its normal turns at most this far from
#: the bearing toward the label side (°): the front of a case a person moved
#: up to a metre still turns within it, its sides turn 90° away, its back 180°.
LABEL_SIDE_DEG = 60.0

#: A label is read again on the line of sight while the reading saw the
#: label's face at most this far (°) off its normal (nearly head-on: a pixel
#: reader says *no label* only on a face turned at most 35° toward it); from
#: farther round, on the line from the label side.
READ_ALONG_DEG = 30.0

#: The attribute of the label reader's face heading (degrees, mod 360).
FACE = "label_face"


def face_turn(
    face_deg: float, position: tuple[float, float], side: tuple[float, float]
) -> float:
    """Return how far (°, in [0, 180]) a face turns from the bearing toward ``side``.

    Args:
        face_deg: Heading of the face's outward normal (degrees).
        position: Where the object is (x, y).
        side: The point its label face turns toward (x, y).

    >>> round(face_turn(180.0, (3.0, 0.0), (0.0, 0.0)))
    0
    >>> round(face_turn(0.0, (3.0, 0.0), (0.0, 0.0)))
    180
    >>> round(face_turn(270.0, (3.0, 1.0), (0.0, 0.0)))
    72
    """
    toward = math.degrees(math.atan2(side[1] - position[1], side[0] - position[0]))
    return abs((face_deg - toward + 180.0) % 360.0 - 180.0)


def read_from(
    robot: tuple[float, float],
    target: tuple[float, float],
    side: tuple[float, float] | None,
    face_deg: float | None,
) -> tuple[float, float]:
    """Return the point on whose line to ``target`` a label is read again.

    The reading that could not measure it says which face it read
    (``face_deg``, its normal's heading). When that face is the label's
    (within :data:`LABEL_SIDE_DEG` of the label side) seen nearly head-on
    (within :data:`READ_ALONG_DEG` of the line to the robot), the robot's own
    place: the same face, nearer or farther. Otherwise, the label side: from a
    case's back or side the line of sight shows another face, and at a steep
    angle a reader says nothing of a face without a label. A reading that
    measured no face, or a type whose label side is not known, reads again on
    the line of sight.

    >>> read_from((1.0, 0.2), (3.0, 0.0), (0.0, 0.0), 174.0)
    (1.0, 0.2)
    >>> read_from((2.0, -0.8), (3.0, 0.0), (0.0, 0.0), 180.0)
    (0.0, 0.0)
    >>> read_from((4.0, 0.0), (3.0, 0.0), (0.0, 0.0), 0.0)
    (0.0, 0.0)
    >>> read_from((4.0, 0.0), (3.0, 0.0), (0.0, 0.0), None)
    (4.0, 0.0)
    """
    if side is None or face_deg is None:
        return robot
    if face_turn(face_deg, target, side) <= LABEL_SIDE_DEG and (
        face_turn(face_deg, target, robot) <= READ_ALONG_DEG
    ):
        return robot
    return side


def face_unread(
    percept: anchoring.Percept, side: tuple[float, float] | None
) -> str | None:
    """Return why a reading of no label on ``percept`` is not its absence, or None.

    None when the percept carries no face heading (the reader knows the
    label's face) or its face turns toward ``side``.

    Args:
        percept: The percept the label was read on (believed world frame).
        side: The point the object type's label face turns toward, or None
            when it is not known.

    >>> p = anchoring.Percept("camera:1", "camera", 0.0, {
    ...     "label": 0.0, "label_face": 0.0, "position": (3.0, 0.0, 0.2)})
    >>> face_unread(p, (0.0, 0.0))
    'the face read turns 180° from the side its label is on'
    >>> face_unread(p, (6.0, 0.0)) is None
    True
    >>> face_unread(p, None)
    'the side its label is on is not known'
    """
    face = percept.attributes.get(FACE)
    if face is None:
        return None
    if side is None:
        return "the side its label is on is not known"
    where = percept.position()
    if where is None:
        return "the face read has no position"
    position = (float(np.asarray(where)[0]), float(np.asarray(where)[1]))
    turn = face_turn(float(face), position, side)  # type: ignore[arg-type]
    if turn <= LABEL_SIDE_DEG:
        return None
    return f"the face read turns {turn:.0f}° from the side its label is on"
