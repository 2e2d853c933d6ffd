"""Track (re)initiation, M of N: a new track is confirmed before it grounds an anchor.

A detector's false positive does not persist: it is not there in the next image at
the place predicted from it, while a real object is. So the percept that Reacquire
accepts for a lost anchor only starts a *tentative* track (an anchor value of its
own, grounded on that percept), which is then followed through the next images on
its own prediction, as Track would follow it. The rule of M-of-N track initiation
(standard practice in multi-target tracking) decides: the tentative is *confirmed*
once it has hit in M of its first N frames, and *dropped* once it no longer can;
only a confirmed tentative re-grounds the anchor. The record of a tentative is its
hits frame by frame, the first (its initiation) always a hit.

:class:`Confirmation` is the rule, :class:`Tentative` one tentative track, and
:func:`advance` follows tentatives one frame with Track;
:func:`anchoring.reacquire.reacquire_confirmed` combines them with Reacquire.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from anchoring.anchor import Anchor, AnchorStatus
from anchoring.percept import Percept
from anchoring.predicates import Grounding
from anchoring.track import Constraint, TrackOutcome, TrackParams, track_many


@dataclass(frozen=True, slots=True)
class Confirmation:
    """The M-of-N rule of track initiation.

    Attributes:
        hits: M, the hits a tentative needs (its initiating percept included).
        frames: N, the frames (from its initiation on) it has to get them in.
        max_tentatives: Most tentatives kept per anchor at once (the oldest
            first; a newer percept waits until one is dropped or confirmed).

    Raises:
        ValueError: Unless 1 <= hits <= frames and max_tentatives >= 1.

    >>> Confirmation().immediate, Confirmation(2, 3).immediate
    (True, False)
    """

    hits: int = 1
    frames: int = 1
    max_tentatives: int = 4

    def __post_init__(self) -> None:
        if not 1 <= self.hits <= self.frames:
            raise ValueError(
                f"need 1 <= hits <= frames, got {self.hits} of {self.frames}"
            )
        if self.max_tentatives < 1:
            raise ValueError(f"max_tentatives must be >= 1, got {self.max_tentatives}")

    @property
    def immediate(self) -> bool:
        """Return whether the initiating percept confirms at once (1 of N)."""
        return self.hits == 1


@dataclass(frozen=True, slots=True)
class Tentative:
    """A tentative track: its current anchor value and its hits frame by frame.

    Attributes:
        anchor: The tentative's value (grounded on its last hit's percept).
        record: Hit (True) or miss per frame since its initiation, the first True.

    Raises:
        ValueError: If the record is empty or does not start with a hit.
    """

    anchor: Anchor
    record: tuple[bool, ...] = (True,)

    def __post_init__(self) -> None:
        record = tuple(bool(hit) for hit in self.record)
        if not record or not record[0]:
            raise ValueError("a tentative's record starts with its initiating hit")
        object.__setattr__(self, "record", record)

    def after(self, anchor: Anchor, hit: bool) -> Tentative:
        """Return the tentative one frame on: its new value, hit or missed."""
        return Tentative(anchor, (*self.record, bool(hit)))

    def hits(self, rule: Confirmation) -> int:
        """Return the hits within the rule's first N frames."""
        return sum(self.record[: rule.frames])

    def confirmed(self, rule: Confirmation) -> bool:
        """Return whether M of the first N frames hit (:func:`confirmed`)."""
        return confirmed(self.record, rule)

    def alive(self, rule: Confirmation) -> bool:
        """Return whether it can still be confirmed (:func:`alive`)."""
        return alive(self.record, rule)


def confirmed(record: Sequence[bool], rule: Confirmation) -> bool:
    """Return whether a record of hits holds M hits within its first N frames.

    >>> rule = Confirmation(2, 3)
    >>> confirmed((True,), rule), confirmed((True, False, True), rule)
    (False, True)
    >>> confirmed((True, False, False, True), rule)
    False
    """
    return sum(bool(hit) for hit in record[: rule.frames]) >= rule.hits


def alive(record: Sequence[bool], rule: Confirmation) -> bool:
    """Return whether M hits within the first N frames can still be reached.

    >>> rule = Confirmation(2, 3)
    >>> alive((True, False), rule), alive((True, False, False), rule)
    (True, False)
    """
    remaining = max(rule.frames - len(record), 0)
    return sum(bool(hit) for hit in record[: rule.frames]) + remaining >= rule.hits


def advance(
    tentatives: Sequence[Tentative],
    percepts: Sequence[Percept],
    now: float,
    grounding: Grounding,
    params: TrackParams,
    constraints: Sequence[Constraint] = (),
) -> tuple[list[Tentative], set[str]]:
    """Follow every tentative one frame: Track it on its own prediction.

    The tentatives go oldest first, each on the percepts the ones before it did
    not take, so no percept feeds two of them. A frame is counted once: a
    tentative whose last hit is one of these very percepts (the image that
    started it, offered again by a second call on the same image) is left as it
    is, and that percept taken, so one image cannot confirm M of N on its own.

    Args:
        tentatives: The tentatives (of any anchors), oldest first.
        percepts: The percepts of this frame.
        now: The frame's time (no earlier than any tentative's).
        grounding: The predicate grounding relation g.
        params: Track's configuration (gate, motion model, tolerances).
        constraints: Symbolic constraints that may veto a percept.

    Returns:
        The tentatives one frame on (in input order) and the ids of the percepts
        they took.
    """
    free = list(percepts)
    used: set[str] = set()
    out = []
    for tentative in tentatives:
        last = tentative.anchor.percept
        if any(p is last for p in free):  # this image fed it already
            assert last is not None
            used.add(last.id)
            free = [p for p in free if p is not last]
            out.append(tentative)
            continue
        dt = max(now - tentative.anchor.time, 0.0)
        outcome = track_many(
            [tentative.anchor], free, dt, grounding, params, constraints
        )[0]
        hit = outcome.percept_id is not None
        if hit:
            used.add(str(outcome.percept_id))
            free = [p for p in free if p.id != outcome.percept_id]
        out.append(tentative.after(outcome.anchor, hit))
    return out, used


def confirm_pending(
    anchors: Sequence[Anchor],
    tentatives: Mapping[str, Sequence[Tentative]],
    percepts: Sequence[Percept],
    elapsed: float,
    grounding: Grounding,
    params: TrackParams,
    rule: Confirmation,
    status: AnchorStatus,
    constraints: Sequence[Constraint] = (),
) -> tuple[dict[int, TrackOutcome], dict[str, tuple[Tentative, ...]], set[str]]:
    """Follow each anchor's tentatives one frame and confirm the best, M of N.

    The anchors go in order, each on the percepts the ones before did not take.

    Args:
        anchors: The anchors whose tentatives to follow (of distinct symbols).
        tentatives: Symbol -> its tentatives so far, oldest first.
        percepts: The percepts of this frame.
        elapsed: Seconds since the anchors' time (the frame's time is each
            anchor's time plus ``elapsed``).
        grounding: The predicate grounding relation g.
        params: How tentatives are followed (Track's configuration).
        rule: The M-of-N rule.
        status: The status a confirmed value gets (GROUNDED for a
            reacquisition, TRACKED for a Track hit after coasting).
        constraints: Symbolic constraints that may veto a percept.

    Returns:
        Index -> outcome of each anchor grounded on a confirmed tentative (the
        one with the most hits, the oldest on ties); symbol -> the tentatives
        still alive of every other anchor; the ids of the percepts taken.
    """
    outcomes: dict[int, TrackOutcome] = {}
    kept: dict[str, tuple[Tentative, ...]] = {}
    taken: set[str] = set()
    for i, anchor in enumerate(anchors):
        followed, used = advance(
            tentatives.get(anchor.symbol, ()),
            [p for p in percepts if p.id not in taken],
            anchor.time + elapsed,
            grounding,
            params,
            constraints,
        )
        taken |= used
        confirmed_ = [t for t in followed if t.confirmed(rule)]
        if not confirmed_:
            kept[anchor.symbol] = tuple(t for t in followed if t.alive(rule))
            continue
        best = max(confirmed_, key=lambda t: t.hits(rule))  # the oldest on ties
        value = best.anchor.evolve(
            params.epsilon, status=status, accuracy=best.anchor.accuracy
        )
        assert value.percept is not None  # its last frame was a hit
        outcomes[i] = TrackOutcome(value, value.percept.id)
    return outcomes, kept, taken
