"""Resolve plan symbols to anchors: Find, Track and Reacquire over head-camera cycles.

One :class:`Resolver` per run holds the :class:`anchoring.Anchoring` manager, the
latest acquisition of each object class and the operation counters. An acquisition
is reused while the robot has not moved and no time has passed (it is still the
current image); every new acquisition tracks the anchors that are still live.

Look-alikes are told apart by where they are: a symbol with an expected position
(the world model's prior) is found only near it, nearest first, and a percept lying
where another symbol's anchor places its object is not anchored to a second symbol
(compared by position, since every new image has new percept ids).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

import anchoring
import worlds
from executor.anchor_records import event_fields, related_symbols
from executor.configuration import AnchoringConfig
from executor.context import MODES
from executor.percepts import convert_all
from executor.places import SensedPlaces
from executor.port import WorldPort
from executor.priors import (
    MOVED_STD,
    after_move,
    distance2,
    expected_prior,
    near_prior,
    position_covariance,
)
from executor.relative import RelativeAnchors
from executor.symbols import SymbolTable
from executor.trace import Trace

_COUNTED = {
    anchoring.EventKind.FOUND: "find",
    anchoring.EventKind.TRACKED: "track",
    anchoring.EventKind.REACQUIRED: "reacquire",
}




#: Fresh images Find takes (the first after turning toward the expected place)
#: when the object is not in the current one.
FIND_LOOKS = 2


class ResolutionError(RuntimeError):
    """A symbol could not be anchored (nothing matches its description)."""


@dataclass(frozen=True, slots=True)
class Acquisition:
    """One head-camera cycle, in the believed world frame."""

    category: str
    time: float
    pose: worlds.Pose2D
    percepts: tuple[anchoring.Percept, ...]


class Resolver:
    """Anchors the symbols of one run.

    Args:
        world: The world port.
        table: Groundings and descriptions.
        mode: ``none`` (acquire and re-anchor before every use), ``absolute``,
            ``relative`` or ``accuracy`` (the relation net, as ``relative``).
        trace: Where operations are recorded.
        expected: Prior (x, y) per symbol, to turn toward when a symbol is not in
            view.
        config: Find / Track / Reacquire parameters, constraints, prediction,
            retries and observers of the anchoring manager (see
            :class:`executor.configuration.AnchoringConfig`).
        on_moved: Called after the resolver turned the robot (the executor applies
            the context rules).

    Raises:
        ValueError: If ``mode`` is unknown.
    """

    def __init__(
        self,
        world: WorldPort,
        table: SymbolTable,
        mode: str,
        trace: Trace,
        expected: Mapping[str, tuple[float, float]] | None = None,
        config: AnchoringConfig | None = None,
        on_moved: Callable[[], None] | None = None,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"unknown mode {mode!r}; choose from {', '.join(MODES)}")
        config = config or AnchoringConfig()
        self.retries = config.retries
        self.world = world
        self.table = table
        self.mode = mode
        self.trace = trace
        self.expected = dict(expected or {})
        self.on_moved = on_moved
        self.manager = config.manager(table.grounding)
        self.counts: Counter[str] = Counter(
            {"find": 0, "track": 0, "reacquire": 0, "relative": 0}
        )
        #: Head-camera images taken (failed ones included), for counting apart.
        self.images = 0
        self._latest: dict[str, Acquisition] = {}
        self._last_track: float | None = None
        self._displaced: set[str] = set()
        #: Where sensing established a symbol's identity (its anchor stays there).
        self.places = SensedPlaces()
        self.relative = RelativeAnchors() if mode in ("relative", "accuracy") else None
        self.manager.subscribe(self._on_event)
        config.subscribe(self.manager)

    def _on_event(self, event: anchoring.AnchorEvent) -> None:
        name = _COUNTED.get(event.kind)
        if name is not None:
            self.counts[name] += 1
            self._displaced.discard(event.symbol)  # seen again where it is now
            if self.relative is not None and event.anchor is not None:
                self.relative.grounded(event.anchor)
        self.trace.emit("anchoring", self.world.time, **event_fields(event))

    def describe(self, symbol: str, description: anchoring.SymbolicDescription) -> None:
        """Describe one more symbol (a disambiguation's candidate) for this run."""
        self.table = self.table.with_symbol(symbol, description)

    def category_of(self, symbol: str) -> str:
        """Return the object class whose detector perceives ``symbol``."""
        return self.table.types[symbol]

    def image(self, category: str) -> Acquisition:
        """Take one new head-camera image of ``category`` and record it in the trace.

        A failed detection (an empty image) is repeated up to ``retries`` times.
        The image is neither kept as the current one nor used to track the
        anchors: :meth:`acquire` does both; a skill that updates its anchor
        itself, frame by frame (traffic's ``follow``), takes its images here.
        """
        pose, now = self.world.pose_belief(), self.world.time
        raw = self.world.sense(worlds.CameraRequest(category))
        self.images += 1
        for _ in range(self.retries):
            if raw:
                break
            self.trace.emit(
                "acquisition",
                now,
                sensor="camera",
                category=category,
                percepts=0,
                failed=True,
            )
            raw = self.world.sense(worlds.CameraRequest(category))
            self.images += 1
        percepts = convert_all(raw, pose, self.table.vectors)
        self.trace.emit(
            "acquisition", now, sensor="camera", category=category, percepts=len(raw)
        )
        return Acquisition(category, now, pose, percepts)

    def acquire(self, category: str, fresh: bool = False) -> Acquisition:
        """Return the current head-camera cycle for ``category``, acquiring if needed.

        A new image becomes the current one and tracks the live anchors of its
        category (not in mode ``none``).

        Args:
            category: The detector to run.
            fresh: Acquire even if the last image is still current.
        """
        pose, now = self.world.pose_belief(), self.world.time
        last = self._latest.get(category)
        if not fresh and last is not None and last.time == now and last.pose == pose:
            return last
        acquisition = self.image(category)
        percepts = acquisition.percepts
        self._latest[category] = acquisition
        live = [
            a
            for s, a in self.manager.anchors.items()
            if a.status is not anchoring.AnchorStatus.OBSOLETE
            and self.table.types.get(s) == category
        ]
        if live and self.mode != "none":
            dt = 0.0 if self._last_track is None else now - self._last_track
            # An anchor reacquired since the last track is newer than that: no
            # anchor is predicted past the image's time.
            dt = min(dt, now - max(a.time for a in live))
            trackable = self._trackable(category, percepts, live)
            self.manager.track_all(trackable, max(dt, 0.0))
            self._last_track = now
        return acquisition

    def _trackable(
        self,
        category: str,
        percepts: tuple[anchoring.Percept, ...],
        live: Sequence[anchoring.Anchor],
    ) -> tuple[anchoring.Percept, ...]:
        """Return the percepts the live anchors may be tracked onto.

        Not those lying where an obsolete anchor of another object places it
        (see :meth:`unclaimed`): with its own object missed in an image, a
        predicted anchor would otherwise take the look-alike beside it (the
        chocolate cup, which a candidate's anchor had been excluded on). An
        obsolete anchor where a live one is claims nothing: both are one object.
        """
        here = [a.position[:2] for a in live if a.position is not None]
        claims = [
            claim
            for symbol, anchor in self.manager.anchors.items()
            if anchor.status is anchoring.AnchorStatus.OBSOLETE
            and self.table.types.get(symbol) == category
            and symbol not in self._displaced
            and (claim := near_prior(anchor)) is not None
            and not any(np.hypot(*(claim.mean - h)) < MOVED_STD for h in here)
        ]
        return self._outside(percepts, claims)

    def _outside(
        self,
        percepts: Sequence[anchoring.Percept],
        claims: Sequence[anchoring.SpatialPrior],
    ) -> tuple[anchoring.Percept, ...]:
        """Return the percepts inside no claim's planar χ² gate (in order)."""
        if not claims:
            return tuple(percepts)
        free = []
        for percept in percepts:
            position = percept.position()
            if position is not None:
                cov = position_covariance(percept, self.manager.find_params)
                if any(claim.admits(position, cov) for claim in claims):
                    continue
            free.append(percept)
        return tuple(free)

    def forget_images(self) -> None:
        """Drop the current images (the scene changed in front of the camera)."""
        self._latest.clear()

    def resolve(
        self, symbol: str, detect: bool = False
    ) -> anchoring.Anchor | anchoring.Ambiguous:
        """Return the anchor of ``symbol``: Find, Reacquire or the tracked anchor.

        ``detect``: acquire even if the relations could re-anchor it. An anchor
        away from where the symbol's identity was sensed is refused
        (:meth:`executor.places.SensedPlaces.hold`).

        Raises:
            ResolutionError: If nothing in view or at the expected place matches.
            SymbolTableError: If the symbol has no description.
        """
        found = self._resolve(symbol, detect)
        if isinstance(found, anchoring.Anchor):
            return self.places.hold(self, symbol, found)
        return found

    def _resolve(
        self, symbol: str, detect: bool
    ) -> anchoring.Anchor | anchoring.Ambiguous:
        description = self.table.description(symbol)
        category = self.category_of(symbol)
        anchor = self.manager.anchors.get(symbol)
        if anchor is None:
            return self._find(symbol, description, category)
        current = anchor.status in (
            anchoring.AnchorStatus.GROUNDED,
            anchoring.AnchorStatus.TRACKED,
        )
        if current and self.mode != "none":
            return anchor
        if self.relative is not None and not detect:
            derived = self.relative.derived(anchor, self.world.time)
            if derived is not None:
                self.counts["relative"] += 1
                relations = self.relative.net.relations_of(symbol)
                self.trace.emit(
                    "anchoring",
                    self.world.time,
                    operation="relative",
                    symbol=symbol,
                    position=derived.position,
                    position_cov=None
                    if derived.state is None
                    else derived.state.position_cov,
                    related=related_symbols(relations, symbol),
                )
                return derived
        if self.mode == "none":
            return self._detect_again(symbol, description, category, anchor)
        anchor = self._reacquire(symbol, self.acquire(category))
        if not _grounded(anchor):
            # Not in that image: look again before giving up (a replan, too,
            # acquires again instead of retrying the image that failed).
            anchor = self._reacquire(symbol, self.acquire(category, fresh=True))
        if anchor.status is anchoring.AnchorStatus.OBSOLETE:
            self.turn_toward(
                anchor.position[:2] if anchor.position is not None else None
            )
            anchor = self._reacquire(symbol, self.acquire(category))
        if anchor.status is anchoring.AnchorStatus.OBSOLETE:
            raise ResolutionError(
                f"{symbol}: its anchor is lost and was not reacquired"
            )
        return anchor

    def _reacquire(self, symbol: str, acquisition: Acquisition) -> anchoring.Anchor:
        """Return the anchor of ``symbol``, reacquired in ``acquisition`` if needed.

        The prediction is the anchor's (and the manager's hook, if any), its
        position covariance at least :data:`MOVED_STD` along every axis: the
        robot has moved since the object was seen, and neither the anchor's
        covariance (that of one detection) nor the object's motion model accounts
        for the odometry drift and the change of viewpoint. Percepts where another
        symbol's anchor places its object are left out (:meth:`unclaimed`), so a
        wider prediction cannot take a look-alike that is denoted already.
        """
        anchor = self.manager[symbol]
        if _grounded(anchor):
            return anchor
        self.manager.reacquire(
            self.unclaimed(symbol, acquisition.percepts),
            max(self.world.time - anchor.time, 0.0),
            [symbol],
            prediction=after_move(
                self.manager.prediction,
                self.manager.reacquire_params.effective_track().cycle.accel_std,
            ),
        )
        return self.manager[symbol]

    def _detect_again(
        self,
        symbol: str,
        description: anchoring.SymbolicDescription,
        category: str,
        previous: anchoring.Anchor,
    ) -> anchoring.Anchor:
        """Detect ``symbol`` afresh (no anchoring): a new image and a new Find.

        Nothing is tracked or predicted; look-alikes are told apart only by where
        they were. So only the percepts near where the symbol was last detected are
        candidates, the nearest first; a match elsewhere is another object (the
        chocolate cup in view while the coffee is out of it). When none is near,
        the robot turns toward that spot and looks again.

        Raises:
            ResolutionError: If nothing matching is near the last position.
        """
        prior = near_prior(previous)
        expected = self.expected.get(symbol)
        # Near where it was last detected; failing that near the world model's
        # expected place: seen from elsewhere (the user pushed the robot to another
        # station) an object's detected centre moves with the viewpoint by more than
        # the last detection's spread.
        priors = [p for p in (prior, expected and expected_prior(expected)) if p]
        acquisition = self.acquire(category, fresh=True)
        result = self._findnear_prior(symbol, description, acquisition.percepts, priors)
        if isinstance(result, anchoring.NotFound) and prior is not None:
            self.turn_toward(prior.mean)
            acquisition = self.acquire(category, fresh=True)
            result = self._findnear_prior(symbol, description, acquisition.percepts, priors)
        if isinstance(result, anchoring.Ambiguous):
            # Several look-alikes near the spot: the nearest is taken.
            nearest = result.candidates[0].percept
            if prior is not None:
                params = self.manager.find_params
                nearest = min(
                    (c.percept for c in result.candidates),
                    key=lambda p: distance2(prior, p, params),
                )
            result = self.manager.find(symbol, description, [nearest])
        if not isinstance(result, anchoring.Anchor):
            where = "" if prior is None else f" near {tuple(prior.mean.round(2))}"
            raise ResolutionError(
                f"{symbol}: nothing in view{where} matches {description}"
            )
        return result

    def _findnear_prior(
        self,
        symbol: str,
        description: anchoring.SymbolicDescription,
        percepts: tuple[anchoring.Percept, ...],
        priors: list[anchoring.SpatialPrior],
    ) -> anchoring.Anchor | anchoring.Ambiguous | anchoring.NotFound:
        """Find ``symbol`` under the first prior that admits a match (none: anywhere)."""
        if not priors:
            return self.manager.find(symbol, description, percepts)
        for prior in priors:
            result = self.manager.find(symbol, description, percepts, prior=prior)
            if not isinstance(result, anchoring.NotFound):
                break
        return result

    def _find(
        self,
        symbol: str,
        description: anchoring.SymbolicDescription,
        category: str,
    ) -> anchoring.Anchor | anchoring.Ambiguous:
        """Find ``symbol`` in the current image, else toward its expected position.

        With an expected position only the percepts near it are candidates (the
        nearest first), so of two look-alikes each symbol takes its own; percepts
        where another symbol's anchor places its object are left out either way.
        """
        expected = self.expected.get(symbol)
        prior = None if expected is None else expected_prior(expected)
        acquisition = self.acquire(category)
        result = self.manager.find(
            symbol,
            description,
            self.unclaimed(symbol, acquisition.percepts),
            exclude_anchored=True,
            prior=prior,
        )
        # Toward the expected place, then fresh looks (misses happen): an image
        # that missed the object is not looked at again, on a replan neither.
        for look in range(FIND_LOOKS):
            if not isinstance(result, anchoring.NotFound):
                break
            if look == 0:
                self.turn_toward(expected)
            acquisition = self.acquire(category, fresh=True)
            result = self.manager.find(
                symbol,
                description,
                self.unclaimed(symbol, acquisition.percepts),
                exclude_anchored=True,
                prior=prior,
            )
        if isinstance(result, anchoring.NotFound):
            where = "" if expected is None else f" near {tuple(expected)}"
            raise ResolutionError(
                f"{symbol}: nothing in view matches {description}{where} "
                f"(best degree {result.best:.2f})"
            )
        return result

    def redetect(self, symbol: str) -> anchoring.Anchor:
        """Find ``symbol`` anew in a fresh image, its current anchor set aside.

        For an anchor that may be wrong (a spurious percept, a look-alike): the
        last images are dropped and Find runs as the first time did, near the
        expected position when there is one, so the new anchor does not inherit
        the old one's place.

        Raises:
            ResolutionError: If nothing matches, or several candidates do.
        """
        # Obsolete first, so the fresh image does not track the suspect anchor.
        self.invalidate(symbol, "detected again")
        self.forget_images()
        description = self.table.description(symbol)
        result = self._find(symbol, description, self.category_of(symbol))
        if isinstance(result, anchoring.Ambiguous):
            raise ResolutionError(
                f"{symbol}: detected again, {len(result.candidates)} candidates match"
            )
        return result

    def unclaimed(
        self, symbol: str, percepts: Sequence[anchoring.Percept]
    ) -> tuple[anchoring.Percept, ...]:
        """Return the percepts not lying where another symbol's anchor places its object.

        Every anchor of another symbol of the same class counts, obsolete ones too
        (a robot move makes an anchor obsolete, not its object gone), except those
        of objects the robot moved since (:meth:`manipulated`): their last position
        is stale. A percept is claimed when it lies inside the planar χ² gate of
        the anchor's position (:func:`executor.priors.near_prior`). An anchor
        within :data:`MOVED_STD` of the symbol's own anchor claims nothing from it:
        both denote one object
        (a disambiguation candidate and the symbol it was chosen for).
        """
        category = self.category_of(symbol)
        own = self.manager.anchors.get(symbol)
        here = None if own is None or own.position is None else own.position[:2]
        claims = [
            claim
            for other, anchor in self.manager.anchors.items()
            if other != symbol
            and other not in self._displaced
            and self.table.types.get(other) == category
            and (claim := near_prior(anchor)) is not None
            and not (here is not None and np.hypot(*(claim.mean - here)) < MOVED_STD)
        ]
        return self._outside(percepts, claims)

    def turn_toward(self, point: object) -> None:
        """Turn the robot on the spot toward ``point`` (x, y); None: stay."""
        if point is None:
            return
        pose = self.world.pose_belief()
        x, y = float(point[0]), float(point[1])  # type: ignore[index]
        yaw = math.atan2(y - pose.y, x - pose.x)
        if abs(math.remainder(yaw - pose.yaw, math.tau)) < 1e-3:
            return
        self.world.apply(worlds.MoveTo(worlds.Pose2D(pose.x, pose.y, yaw)))
        self.trace.emit("event", self.world.time, event="robot_turned", toward=(x, y))
        if self.on_moved is not None:
            self.on_moved()

    def robot_moved(self) -> None:
        """Drop the images (they show the old view); new relation-net epoch.

        The images must go even when the belief and the clock did not change: the
        user parks the robot at a station it believes exactly, without a clock
        tick, and an image from the earlier visit there is not the current one.
        """
        self._latest.clear()
        if self.relative is not None:
            self.relative.robot_moved()

    def manipulated(self, symbol: str) -> None:
        """Note that the object moved (its anchor claims no place); drop its relations.

        The relations are deleted in relative mode.
        """
        self._displaced.add(symbol)
        self.places.forget(symbol)
        if self.relative is not None:
            self.relative.manipulated(symbol)

    def invalidate(self, symbol: str, reason: str, since: float | None = None) -> None:
        """Make the anchor of ``symbol`` obsolete (the context rules decided so).

        Args:
            symbol: The anchor's symbol.
            reason: Why.
            since: When it stopped holding (default now). A robot move makes the
                anchors obsolete from its start: Reacquire then predicts over
                the whole move, not from its end.
        """
        anchor = self.manager.anchors.get(symbol)
        if anchor is None or anchor.status is anchoring.AnchorStatus.OBSOLETE:
            return
        time = self.world.time if since is None else since
        self.manager.invalidate(symbol, max(time, anchor.time), reason)

    def bind(self, symbol: str, percept: anchoring.Percept) -> anchoring.Anchor:
        """Anchor ``symbol`` to one chosen percept (after disambiguation).

        Raises:
            ResolutionError: If the percept does not match the symbol's description.
        """
        description = self.table.description(symbol)
        result = self.manager.find(symbol, description, [percept])
        if not isinstance(result, anchoring.Anchor):
            raise ResolutionError(f"{symbol}: the chosen percept does not match")
        return result

    def current_percept(self, symbol: str) -> anchoring.Percept | None:
        """Return the percept of ``symbol`` in the current image, or None.

        Acquires if the last image is stale (the robot moved since), then tracks or
        reacquires the anchor in it.
        """
        category = self.category_of(symbol)
        anchor = self.manager.anchors.get(symbol)
        for fresh in (False, True):  # not in the current image: look once more
            acquisition = self.acquire(category, fresh=fresh)
            in_image = {id(p) for p in acquisition.percepts}
            if anchor is None or anchor.percept is None:
                return None
            if id(anchor.percept) in in_image:
                return anchor.percept
            anchor = self._reacquire(symbol, acquisition)
            if anchor.percept is not None and id(anchor.percept) in in_image:
                return anchor.percept
        return None


def _grounded(anchor: anchoring.Anchor) -> bool:
    """Return whether the anchor was updated from a percept of the current cycle."""
    return anchor.status in (
        anchoring.AnchorStatus.GROUNDED,
        anchoring.AnchorStatus.TRACKED,
    )
