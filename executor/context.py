"""The context-aware module (seed 000, Section II-B): events and invalidation rules.

The executor reports what happens (a task started, an acquisition failed, the robot
moved, an object was manipulated); :func:`decide` says, as pure data, which anchors
become obsolete and which relations are deleted. The executor applies the decisions.
"""

from __future__ import annotations

import enum
from collections.abc import Collection
from dataclasses import dataclass

#: The anchoring modes compared in the experiments.
MODES = ("none", "absolute", "relative", "accuracy")


class Event(enum.Enum):
    """What the context-aware module is told."""

    TASK_STARTED = "task_started"
    TASK_FINISHED = "task_finished"
    TASK_ABORTED = "task_aborted"
    ACQUISITION_SUCCEEDED = "acquisition_succeeded"
    ACQUISITION_FAILED = "acquisition_failed"
    ROBOT_MOVED = "robot_moved"
    OBJECT_MANIPULATED = "object_manipulated"
    OBJECT_REPLACED = "object_replaced"


class Verdict(enum.Enum):
    """What becomes of an anchor or a relation."""

    OBSOLETE = "obsolete"
    DELETE = "delete"


@dataclass(frozen=True, slots=True)
class Occurrence:
    """One event, with the symbol it concerns (if any).

    Raises:
        ValueError: If an event about one object names none, or vice versa.
    """

    event: Event
    symbol: str | None = None

    def __post_init__(self) -> None:
        about_object = self.event in (
            Event.OBJECT_MANIPULATED,
            Event.OBJECT_REPLACED,
            Event.ACQUISITION_FAILED,
            Event.ACQUISITION_SUCCEEDED,
        )
        if about_object and not self.symbol:
            raise ValueError(f"event {self.event.value} needs the symbol it concerns")
        if not about_object and self.symbol is not None:
            raise ValueError(f"event {self.event.value} concerns no single symbol")


@dataclass(frozen=True, slots=True)
class Decision:
    """One consequence of an event: an anchor (or its relations) and its verdict."""

    symbol: str
    verdict: Verdict
    relations: bool
    reason: str


def decide(
    occurrence: Occurrence, mode: str, anchored: Collection[str]
) -> tuple[Decision, ...]:
    """Return the decisions the context rules take on one event.

    Rules: when the robot moves, absolute anchors (trusted only while it stands
    still: odometry drifts) become obsolete in every mode, and their relations are
    kept (``relative`` mode re-anchors through them once a related object is seen
    again); a manipulated object's anchor becomes obsolete and its relations are
    deleted (they no longer describe where it is), and so does a replaced one's
    (the finished book cart: a new one stands about where it stood); a failed
    acquisition makes that anchor obsolete; an aborted task makes every anchor
    obsolete. Finishing a task and successful acquisitions change nothing.

    Args:
        occurrence: The event.
        mode: One of :data:`MODES`.
        anchored: The symbols that have an anchor now.

    Returns:
        The decisions, in the order of ``anchored``.

    Raises:
        ValueError: If ``mode`` is unknown.

    >>> [d.symbol for d in decide(Occurrence(Event.ROBOT_MOVED), "absolute", ["a"])]
    ['a']
    >>> decide(Occurrence(Event.ROBOT_MOVED), "relative", ["a"])[0].relations
    False
    >>> decide(Occurrence(Event.OBJECT_MANIPULATED, "b"), "relative", ["a", "b"])[0].relations
    True
    """
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r}; choose from {', '.join(MODES)}")
    event, symbol = occurrence.event, occurrence.symbol
    if event is Event.ROBOT_MOVED:
        return tuple(
            Decision(s, Verdict.OBSOLETE, False, "the robot moved") for s in anchored
        )
    if event is Event.TASK_ABORTED:
        return tuple(
            Decision(s, Verdict.OBSOLETE, True, "the task was aborted")
            for s in anchored
        )
    if symbol is None or symbol not in anchored:
        return ()
    if event is Event.OBJECT_MANIPULATED:
        return (Decision(symbol, Verdict.OBSOLETE, True, "the object was moved"),)
    if event is Event.OBJECT_REPLACED:
        return (Decision(symbol, Verdict.OBSOLETE, True, "the object was replaced"),)
    if event is Event.ACQUISITION_FAILED:
        return (Decision(symbol, Verdict.OBSOLETE, False, "the object was not seen"),)
    return ()
