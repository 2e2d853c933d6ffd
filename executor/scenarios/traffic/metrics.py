"""Referential correctness of the followed car's anchor (evaluation only).

The executor never learns which car produced a percept. Afterwards, an evaluator
asks the world (``TrafficWorld.percept_source``, kept out of the percepts and out
of the world port) who produced the percept each frame's anchor was grounded on.
A frame is correct when that percept is the followed car's; a frame updated by
prediction only keeps its last percept, so it is correct exactly when that
prediction continues from the right car.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from executor.scenarios.traffic.follow import FrameRecord

#: Asks the world who produced a (world) percept id: a car's name, or None.
Source = Callable[[int], "str | None"]


def world_id(percept_id: str | None) -> int | None:
    """Return the world's percept id inside an anchoring percept id.

    ``executor.percepts.convert`` names a percept ``"<sensor>:<world id>"``.

    >>> world_id("camera:1234567"), world_id(None)
    (1234567, None)
    """
    if percept_id is None:
        return None
    tail = percept_id.rsplit(":", 1)[-1]
    return int(tail) if tail.isdigit() else None


@dataclass(frozen=True, slots=True)
class FollowScore:
    """How well the anchor kept referring to the followed car.

    Attributes:
        frames: Frames scored.
        correct: Frames whose anchor was grounded on the followed car's percept.
        wrong_switches: Times the anchor went from the followed car to another.
        wrong_frames: Frames grounded on another car (or an unknown percept).
        first_wrong: World time of the first wrong frame, or None.
        first_wrong_by: Modality (track / reacquire) of the first wrong frame.
    """

    frames: int
    correct: int
    wrong_switches: int
    wrong_frames: int
    first_wrong: float | None
    first_wrong_by: str | None = None

    @property
    def correctness(self) -> float | None:
        """Return the share of correct frames; None (undefined) for no frames.

        A run that followed no frame says nothing of whether its anchor kept
        referring to the car: its correctness is undefined, not 100%.

        >>> FollowScore(0, 0, 0, 0, None).correctness is None
        True
        """
        return None if self.frames == 0 else self.correct / self.frames


def score(records: Sequence[FrameRecord], source: Source, target: str) -> FollowScore:
    """Score frame records against the world's record of percept sources.

    Args:
        records: The follow skill's frames, in order.
        source: The world's evaluator-only lookup.
        target: The car that should be followed.

    >>> r = lambda t, pid: FrameRecord(t, "car1", "track", "tracked", pid, pid,
    ...                                (), (0.0, 0.0), 0.1, 1)
    >>> truth = {1: "car1", 2: "car2"}.get
    >>> s = score([r(0.1, "camera:1"), r(0.2, "camera:2"), r(0.3, "camera:2")],
    ...           truth, "car1")
    >>> s.correct, s.wrong_switches, round(s.correctness, 3), s.first_wrong
    (1, 1, 0.333, 0.2)
    """
    correct = switches = 0
    first_wrong: float | None = None
    first_wrong_by: str | None = None
    was_right = True
    for record in records:
        pid = world_id(record.grounded_on)
        right = pid is not None and source(pid) == target
        if right:
            correct += 1
        else:
            if was_right:
                switches += 1
            if first_wrong is None:
                first_wrong, first_wrong_by = record.time, record.modality
        was_right = right
    return FollowScore(
        len(records),
        correct,
        switches,
        len(records) - correct,
        first_wrong,
        first_wrong_by,
    )
