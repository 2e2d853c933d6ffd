"""The anchoring manager: anchors by symbol, their histories, snapshots and events.

The executor keeps one :class:`Anchoring` and calls :meth:`Anchoring.find` when a plan
step first needs a symbol, :meth:`Anchoring.track_all` once per perception cycle, and
:meth:`Anchoring.reacquire` for anchors that were lost. Every change is published as an
:class:`AnchorEvent` to the subscribers. Each call validates everything before it
changes anything, so a bad percept or argument never loses an anchor.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TypeVar

from anchoring.anchor import Anchor, AnchorStatus, AnchorTimeline
from anchoring.coasting import coasting, track_confirmed
from anchoring.description import SymbolicDescription
from anchoring.find import (
    Ambiguous,
    FindParams,
    NotFound,
    SpatialPrior,
    find,
    find_verified,
)
from anchoring.hypotheses import Hypotheses
from anchoring.initiation import Tentative
from anchoring.percept import Percept, check_unique_ids
from anchoring.predicates import Grounding
from anchoring.reacquire import (
    ReacquireParams,
    SymbolicPrediction,
    reacquire_confirmed,
)
from anchoring.track import (
    Constraint,
    TrackOutcome,
    TrackParams,
    Veto,
    check_dt,
    track_many,
)

#: What a Find answers (:meth:`Anchoring.find`, :meth:`Anchoring.find_verified`).
_Found = TypeVar("_Found", bound="Anchor | Ambiguous | NotFound | Hypotheses")


class EventKind(enum.Enum):
    """What happened to an anchor."""

    FOUND = "found"
    AMBIGUOUS = "ambiguous"
    HYPOTHESIS = "hypothesis"  # only from find_verified
    NOT_FOUND = "not_found"
    TRACKED = "tracked"
    PREDICTED = "predicted"
    OBSOLETE = "obsolete"
    REACQUIRED = "reacquired"
    VETOED = "vetoed"
    RESTORED = "restored"


@dataclass(frozen=True, slots=True)
class AnchorEvent:
    """One change, as published to subscribers.

    Attributes:
        kind: What happened.
        symbol: The symbol concerned.
        anchor: The anchor's new value (None for AMBIGUOUS / NOT_FOUND).
        detail: The :class:`Ambiguous` / :class:`NotFound` result, the veto, or the
            reason an anchor was invalidated.
    """

    kind: EventKind
    symbol: str
    anchor: Anchor | None = None
    detail: object = None


@dataclass(frozen=True, slots=True)
class AnchoringSnapshot:
    """The current anchor of every symbol, to restore later (e.g. after a replan)."""

    anchors: Mapping[str, Anchor] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "anchors", MappingProxyType(dict(self.anchors)))


Subscriber = Callable[[AnchorEvent], None]

_TRACK_EVENTS = {
    AnchorStatus.TRACKED: EventKind.TRACKED,
    AnchorStatus.GROUNDED: EventKind.REACQUIRED,
    AnchorStatus.PREDICTED: EventKind.PREDICTED,
    AnchorStatus.OBSOLETE: EventKind.OBSOLETE,
}


class Anchoring:
    """Holds the anchors of the symbols in play and runs Find, Track and Reacquire.

    Args:
        grounding: The predicate grounding relation g.
        find_params: Configuration of Find.
        track_params: Configuration of Track.
        reacquire_params: Configuration of Reacquire.
        constraints: Symbolic constraints consulted by Find, Track and Reacquire.
        prediction: Symbolic prediction hook consulted by Reacquire.
    """

    def __init__(
        self,
        grounding: Grounding,
        *,
        find_params: FindParams | None = None,
        track_params: TrackParams | None = None,
        reacquire_params: ReacquireParams | None = None,
        constraints: Sequence[Constraint] = (),
        prediction: SymbolicPrediction | None = None,
    ) -> None:
        self.grounding = grounding
        self.find_params = find_params or FindParams()
        self.track_params = track_params or TrackParams()
        self.reacquire_params = reacquire_params or ReacquireParams()
        self.constraints = tuple(constraints)
        self.prediction = prediction
        self._timelines: dict[str, AnchorTimeline] = {}
        #: Tentative tracks of lost anchors awaiting confirmation (M of N).
        self._tentatives: dict[str, tuple[Tentative, ...]] = {}
        self._subscribers: list[tuple[Subscriber, frozenset[EventKind] | None]] = []

    def subscribe(
        self, callback: Subscriber, kinds: Iterable[EventKind] | None = None
    ) -> Callable[[], None]:
        """Call ``callback`` on every event (or only those of ``kinds``).

        Returns:
            A function that cancels the subscription.
        """
        entry = (callback, None if kinds is None else frozenset(kinds))
        self._subscribers.append(entry)

        def unsubscribe() -> None:
            if entry in self._subscribers:
                self._subscribers.remove(entry)

        return unsubscribe

    def _emit(self, event: AnchorEvent) -> None:
        for callback, kinds in list(self._subscribers):
            if kinds is None or event.kind in kinds:
                callback(event)

    @property
    def anchors(self) -> Mapping[str, Anchor]:
        """Return the current anchor of every symbol (read-only)."""
        return MappingProxyType(
            {s: t.latest for s, t in self._timelines.items() if t.latest is not None}
        )

    def __getitem__(self, symbol: str) -> Anchor:
        """Return the current anchor of ``symbol``.

        Raises:
            KeyError: If the symbol was never anchored.
        """
        timeline = self._timelines.get(symbol)
        if timeline is None or timeline.latest is None:
            raise KeyError(f"symbol {symbol!r} is not anchored")
        return timeline.latest

    def __contains__(self, symbol: object) -> bool:
        return symbol in self._timelines

    def history(self, symbol: str) -> AnchorTimeline:
        """Return the anchor of ``symbol`` as a partial function of time.

        Raises:
            KeyError: If the symbol was never anchored.
        """
        if symbol not in self._timelines:
            raise KeyError(f"symbol {symbol!r} is not anchored")
        return self._timelines[symbol]

    def tentatives(self, symbol: str) -> tuple[Tentative, ...]:
        """Return the tentative tracks awaiting confirmation for ``symbol``."""
        return self._tentatives.get(symbol, ())

    def _record(self, anchor: Anchor) -> None:
        if anchor.status is not AnchorStatus.PREDICTED:
            # Grounded, tracked or given up: a pending reacquisition is moot.
            self._tentatives.pop(anchor.symbol, None)
        self._timelines.setdefault(anchor.symbol, AnchorTimeline(anchor.symbol)).append(
            anchor
        )

    def find(
        self,
        symbol: str,
        description: SymbolicDescription,
        percepts: Sequence[Percept],
        *,
        exclude_anchored: bool = False,
        prior: SpatialPrior | None = None,
    ) -> Anchor | Ambiguous | NotFound:
        """Run Find for ``symbol``; a new anchor replaces any previous one.

        Args:
            symbol: The symbol.
            description: Its symbolic description.
            percepts: The percepts of the current cycle.
            exclude_anchored: Skip percepts that are the last percept of another
                symbol's anchor (they already denote something else).
            prior: Where the object is expected (see :func:`anchoring.find.find`).

        Returns:
            The anchor, or the :class:`Ambiguous` / :class:`NotFound` result.
        """
        return self._allowed(
            find, symbol, description, percepts, exclude_anchored, prior
        )

    def find_verified(
        self,
        symbol: str,
        description: SymbolicDescription,
        percepts: Sequence[Percept],
        *,
        exclude_anchored: bool = False,
        prior: SpatialPrior | None = None,
    ) -> Anchor | Ambiguous | NotFound | Hypotheses:
        """Run :func:`anchoring.find.find_verified`: never ground a partial match.

        The arguments are those of :meth:`find`. A :class:`Hypotheses` answer
        publishes a HYPOTHESIS event and stores no anchor.
        """
        return self._allowed(
            find_verified, symbol, description, percepts, exclude_anchored, prior
        )

    def _allowed(
        self,
        finder: Callable[..., _Found],
        symbol: str,
        description: SymbolicDescription,
        percepts: Sequence[Percept],
        exclude_anchored: bool,
        prior: SpatialPrior | None,
    ) -> _Found:
        """Run ``finder`` (a Find) for an anchor no constraint vetoes; publish it.

        An anchor grounded on a percept that a constraint refuses to it (asked
        as Track asks, with the anchor Find would make) is not made: the percept
        is left out, a VETOED event says why, and Find runs again on the rest.
        """
        left = set(self._anchored_elsewhere(symbol) if exclude_anchored else ())

        def run(excluded: Collection[str]) -> _Found:
            return finder(
                symbol,
                description,
                percepts,
                self.grounding,
                self.find_params,
                excluded,
                prior,
            )

        result = run(left)
        while isinstance(result, Anchor) and result.percept is not None:
            percept = result.percept
            reason = next(
                (
                    str(why) or f"vetoed by {constraint!r}"
                    for constraint in self.constraints
                    if (why := constraint(result, percept)) is not None
                ),
                None,
            )
            if reason is None or percept.id in left:
                break
            left.add(percept.id)
            self._emit(
                AnchorEvent(
                    EventKind.VETOED, symbol, None, Veto(symbol, percept.id, reason)
                )
            )
            result = run(left)
        self._found(symbol, result)
        return result

    def _anchored_elsewhere(self, symbol: str) -> Collection[str]:
        return {
            a.percept.id
            for s, a in self.anchors.items()
            if s != symbol and a.percept is not None
        }

    def _found(
        self, symbol: str, result: Anchor | Ambiguous | NotFound | Hypotheses
    ) -> None:
        if isinstance(result, Anchor):
            self._record(result)
            self._emit(AnchorEvent(EventKind.FOUND, symbol, result))
        elif isinstance(result, Ambiguous):
            self._emit(AnchorEvent(EventKind.AMBIGUOUS, symbol, None, result))
        elif isinstance(result, Hypotheses):
            self._emit(AnchorEvent(EventKind.HYPOTHESIS, symbol, None, result))
        else:
            self._emit(AnchorEvent(EventKind.NOT_FOUND, symbol, None, result))

    def _commit(self, outcomes: Sequence[TrackOutcome]) -> dict[str, TrackOutcome]:
        for outcome in outcomes:
            self._record(outcome.anchor)
        for outcome in outcomes:
            for veto in outcome.vetoes:
                self._emit(
                    AnchorEvent(EventKind.VETOED, veto.symbol, outcome.anchor, veto)
                )
            kind = _TRACK_EVENTS[outcome.anchor.status]
            self._emit(AnchorEvent(kind, outcome.anchor.symbol, outcome.anchor))
        return {o.anchor.symbol: o for o in outcomes}

    def track_all(
        self, percepts: Sequence[Percept], dt: float
    ) -> dict[str, TrackOutcome]:
        """Run Track on every anchor that is not obsolete, assigning percepts globally.

        With ``track_params.reconfirm_after`` set, a hit on an anchor that has
        coasted that long only starts a tentative track, which grounds the anchor
        once confirmed by ``reacquire_params.confirmation``
        (:func:`anchoring.coasting.track_confirmed`).

        Returns:
            Symbol -> outcome for every tracked anchor.
        """
        dt = check_dt(dt)
        percepts = check_unique_ids(percepts)
        live = [
            a for a in self.anchors.values() if a.status is not AnchorStatus.OBSOLETE
        ]
        if self.track_params.reconfirm_after is None:
            outcomes = track_many(
                live, percepts, dt, self.grounding, self.track_params, self.constraints
            )
            return self._commit(outcomes)
        eligible = {a.symbol for a in live if self._last_hit_tracked(a)}
        outcomes, tentatives = track_confirmed(
            live,
            self._tentatives,
            percepts,
            dt,
            self.grounding,
            self.track_params,
            self.reacquire_params.confirmation,
            self.constraints,
            eligible,
        )
        committed = self._commit(outcomes)
        for anchor in live:
            if anchor.symbol in eligible and coasting(anchor, dt, self.track_params):
                self._tentatives.pop(anchor.symbol, None)
        self._tentatives.update(tentatives)
        return committed

    def _last_hit_tracked(self, anchor: Anchor) -> bool:
        """Return whether the anchor's last grounding was a Track hit (motion known)."""
        timeline = self._timelines.get(anchor.symbol)
        grounded = None if timeline is None else timeline.at(anchor.time_grounded)
        return grounded is not None and grounded.status is AnchorStatus.TRACKED

    def reacquire(
        self,
        percepts: Sequence[Percept],
        elapsed: float,
        symbols: Iterable[str] | None = None,
        *,
        prediction: SymbolicPrediction | None = None,
    ) -> dict[str, TrackOutcome]:
        """Run Reacquire on the given symbols (default: PREDICTED and OBSOLETE ones).

        Percepts that are the current percept of another anchor are left out, so
        Reacquire can follow ``track_all`` on the same percepts of one cycle.
        Under an M-of-N confirmation rule (``reacquire_params.confirmation``) an
        accepted percept starts a tentative track and the anchor stays predicted
        until a later frame confirms it (:func:`anchoring.reacquire.reacquire_confirmed`).

        Args:
            percepts: The percepts of this cycle.
            elapsed: Seconds since the anchors' time, >= 0.
            symbols: The symbols to reacquire.
            prediction: Symbolic prediction for this call, in place of the
                manager's own hook (which it may consult).

        Raises:
            KeyError: If a symbol is not anchored (nothing is changed).
        """
        elapsed = check_dt(elapsed)
        percepts = check_unique_ids(percepts)
        if symbols is None:
            lost = [
                a
                for a in self.anchors.values()
                if a.status in (AnchorStatus.PREDICTED, AnchorStatus.OBSOLETE)
            ]
        else:
            lost = [self[s] for s in symbols]
        # A percept already feeding another anchor this cycle denotes that object;
        # compared by identity, since ids are only unique within one cycle.
        targets = {a.symbol for a in lost}
        used = {
            id(a.percept)
            for a in self.anchors.values()
            if a.symbol not in targets and a.percept is not None
        }
        percepts = tuple(p for p in percepts if id(p) not in used)
        outcomes, tentatives = reacquire_confirmed(
            lost,
            self._tentatives,
            percepts,
            elapsed,
            self.grounding,
            self.reacquire_params,
            self.track_params,
            self.prediction if prediction is None else prediction,
            self.constraints,
        )
        committed = self._commit(outcomes)
        for anchor in lost:
            self._tentatives.pop(anchor.symbol, None)
        self._tentatives.update(tentatives)
        return committed

    def invalidate(self, symbol: str, time: float, reason: str) -> Anchor:
        """Mark the anchor of ``symbol`` OBSOLETE (e.g. the object was moved unseen).

        Raises:
            KeyError: If the symbol is not anchored.
            ValueError: If ``time`` is before the anchor's time.
        """
        current = self[symbol]
        if time < current.time:
            raise ValueError(
                f"cannot invalidate {symbol} at {time} before {current.time}"
            )
        anchor = current.evolve(
            self.track_params.epsilon, time=float(time), status=AnchorStatus.OBSOLETE
        )
        self._record(anchor)
        self._emit(AnchorEvent(EventKind.OBSOLETE, symbol, anchor, reason))
        return anchor

    def snapshot(self) -> AnchoringSnapshot:
        """Return the current anchors as an immutable snapshot."""
        return AnchoringSnapshot(dict(self.anchors))

    def restore(self, snapshot: AnchoringSnapshot) -> None:
        """Make the snapshot's anchors current again (the histories keep growing).

        A restored value is re-recorded at the latest time its timeline has reached,
        so the timeline stays a function of time.
        """
        for symbol, anchor in snapshot.anchors.items():
            timeline = self._timelines.get(symbol)
            now = anchor.time
            if timeline is not None and timeline.latest is not None:
                now = max(now, timeline.latest.time)
            restored = anchor.evolve(self.track_params.epsilon, time=now)
            self._tentatives.pop(symbol, None)
            self._record(restored)
            self._emit(AnchorEvent(EventKind.RESTORED, symbol, restored))
