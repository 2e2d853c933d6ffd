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

import numpy as np

import anchoring
import worlds
from executor.configuration import AnchoringConfig
from executor.context import MODES
from executor.port import WorldPort
from executor.resolution import IdentityLost, ResolutionError
from executor.resolution.camera import Acquisition, HeadCamera
from executor.resolution.claims import Keeps, LeftOut, claims, outside, partition
from executor.resolution.explore import Sightings
from executor.resolution.find import Finder
from executor.resolution.places import LOOKS, SensedPlaces, near, planar
from executor.resolution.priors import Expected, after_move, expected_all
from executor.resolution.records import event_fields, related_symbols
from executor.resolution.relative import RelativeAnchors
from executor.symbols import SymbolTable
from executor.trace import Trace

_COUNTED = {
    anchoring.EventKind.FOUND: "find",
    anchoring.EventKind.TRACKED: "track",
    anchoring.EventKind.REACQUIRED: "reacquire",
}


class Resolver:
    """Anchors the symbols of one run.

    Args:
        world: The world port.
        table: Groundings and descriptions.
        mode: ``none`` (acquire and re-anchor before every use), ``absolute``,
            ``relative`` or ``accuracy`` (the relation net, as ``relative``).
        trace: Where operations are recorded.
        expected: Where each symbol with a prior is expected (``(x, y)``,
            ``((x, y), sigma)``, a :class:`~executor.resolution.priors.Region` or
            an :class:`~executor.resolution.priors.Expected`); a symbol without
            one that is not in view is searched for.
        config: Find / Track / Reacquire parameters, constraints, prediction,
            retries and observers of the anchoring manager (see
            :class:`executor.configuration.AnchoringConfig`).
        on_moved: Called after the resolver turned the robot (the executor applies
            the context rules).
        place_unsure: Whether a symbol may have been moved, unseen, since a
            time (:meth:`executor.resolution.unseen.Unseen.place_unsure_since`):
            an object not at the place its identity was sensed, unseen since,
            has lost that identity (:class:`~executor.resolution.IdentityLost`).

    Raises:
        ValueError: If ``mode`` is unknown.
    """

    def __init__(
        self,
        world: WorldPort,
        table: SymbolTable,
        mode: str,
        trace: Trace,
        expected: Mapping[str, object] | None = None,
        config: AnchoringConfig | None = None,
        on_moved: Callable[[], None] | None = None,
        place_unsure: Callable[[str, float], bool] | None = None,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"unknown mode {mode!r}; choose from {', '.join(MODES)}")
        config = config or AnchoringConfig()
        self.retries = config.retries
        self.camera = HeadCamera(world, trace, table.vectors, config.retries)
        self.world = world
        self.table = table
        self.mode = mode
        self.trace = trace
        self.expected: dict[str, Expected] = expected_all(expected or {})
        self.on_moved = on_moved
        self.manager = config.manager(table.grounding)
        #: Every percept the head camera saw (where to look for a symbol first).
        self.sightings = Sightings()
        self.finder = Finder(
            self.manager, self.expected, self, self.sightings, config.search
        )
        self.counts: Counter[str] = Counter(
            {"find": 0, "track": 0, "reacquire": 0, "relative": 0}
        )
        self._last_track: float | None = None
        self._displaced: set[str] = set()
        #: Where sensing established a symbol's identity (its anchor stays there).
        self.places = SensedPlaces()
        #: Symbols to Find afresh at their next resolution (identity lost).
        self._refind: set[str] = set()
        #: Whether a symbol may have been moved, unseen, since a time
        #: (:meth:`executor.resolution.unseen.Unseen.place_unsure_since`).
        self.place_unsure = place_unsure or _never
        self.relative = RelativeAnchors() if mode in ("relative", "accuracy") else None
        self.manager.subscribe(self._on_event)
        config.subscribe(self.manager)

    def _on_event(self, event: anchoring.AnchorEvent) -> None:
        name = _COUNTED.get(event.kind)
        if name is not None:
            self.counts[name] += 1
            self._displaced.discard(event.symbol)  # seen again at its present place
            if self.relative is not None and event.anchor is not None:
                self.relative.grounded(event.anchor)
        self.trace.emit("anchoring", self.world.time, **event_fields(event))

    def describe(self, symbol: str, description: anchoring.SymbolicDescription) -> None:
        """Describe one more symbol (a disambiguation's candidate) for this run."""
        self.table = self.table.with_symbol(symbol, description)

    def category_of(self, symbol: str) -> str:
        """Return the object class whose detector perceives ``symbol``."""
        return self.table.types[symbol]

    @property
    def images(self) -> int:
        """Return the head-camera images taken (failed ones included)."""
        return self.camera.images

    def image(self, category: str) -> Acquisition:
        """Take one new head-camera image of ``category`` and record it in the trace.

        A failed detection (an empty image) is repeated up to ``retries`` times.
        The image is neither kept as the current one nor used to track the
        anchors: :meth:`acquire` does both; a skill that updates its anchor
        itself, frame by frame (traffic's ``follow``), takes its images here.
        """
        return self.camera.image(category)

    def acquire(self, category: str, fresh: bool = False) -> Acquisition:
        """Return the current head-camera cycle for ``category``, acquiring if needed.

        A new image becomes the current one and tracks the live anchors of its
        category (not in mode ``none``).

        Args:
            category: The detector to run.
            fresh: Acquire even if the last image is still current.
        """
        pose, now = self.world.pose_belief(), self.world.time
        last = self.camera.current(category, pose, now)
        if not fresh and last is not None:
            return last
        acquisition = self.camera.image(category)
        percepts = acquisition.percepts
        self.camera.keep(acquisition)
        self.sightings.remember(category, percepts)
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
        chocolate cup, where the anchor of a candidate excluded by smell lies). An
        obsolete anchor where a live one is claims nothing: both are one object.
        """
        here = [a.position[:2] for a in live if a.position is not None]
        claimed = claims(
            self.manager.anchors,
            self.table.types,
            category,
            skip=self._displaced,
            obsolete_only=True,
            near=here,
        )
        return outside(percepts, claimed, self.manager.find_params)

    def forget_images(self) -> None:
        """Drop the current images (the scene changed in front of the camera)."""
        self.camera.forget()

    def resolve(
        self, symbol: str, detect: bool = False
    ) -> anchoring.Anchor | anchoring.Ambiguous:
        """Return the anchor of ``symbol``: Find, Reacquire or the tracked anchor.

        ``detect``: acquire even if the relations could re-anchor it. An anchor
        away from where the symbol's identity was sensed is refused
        (:meth:`executor.resolution.places.SensedPlaces.hold`).

        Raises:
            ResolutionError: If nothing in view or at the expected place matches.
            SymbolTableError: If the symbol has no description.
        """
        found = self._resolve(symbol, detect)
        if isinstance(found, anchoring.Anchor):
            return self._at_sensed_place(symbol, found)
        return found

    def _at_sensed_place(
        self, symbol: str, anchor: anchoring.Anchor
    ) -> anchoring.Anchor:
        """Return ``anchor`` if it lies at the symbol's sensed place, else the object there.

        Raises:
            ResolutionError: If the object is not seen at its sensed place in
                :data:`~executor.resolution.places.LOOKS` fresh images.
        """
        if self.places.at_place(symbol, anchor.percept):
            return anchor
        place = self.places.places[symbol]
        since = self.places.since.get(symbol, 0.0)
        self.trace.emit(
            "anchoring",
            self.world.time,
            operation="refused",
            symbol=symbol,
            position=anchor.position,
            detail=f"not where {symbol} was sensed ({place[0]:.2f}, {place[1]:.2f})",
        )
        category = self.category_of(symbol)
        percept = self.look_at(category, place)
        if percept is not None:
            return self.bind(symbol, percept)
        if self.place_unsure(symbol, since):
            raise IdentityLost(
                symbol,
                f"{symbol}: nothing seen at ({place[0]:.2f}, {place[1]:.2f}), where "
                "it was sensed, and the robot did not see it since",
            )
        raise ResolutionError(
            f"{symbol}: nothing seen at ({place[0]:.2f}, {place[1]:.2f}), where it "
            f"was sensed, in {LOOKS} fresh images (the {category} its anchor "
            "went to was never sensed)"
        )

    def look_at(self, category: str, place: np.ndarray) -> anchoring.Percept | None:
        """Return a percept at ``place`` in up to ``LOOKS`` fresh images, or None."""
        for _ in range(LOOKS):
            for percept in self.acquire(category, fresh=True).percepts:
                if near(percept, place):
                    return percept
        return None

    def _resolve(
        self, symbol: str, detect: bool
    ) -> anchoring.Anchor | anchoring.Ambiguous:
        description = self.table.description(symbol)
        category = self.category_of(symbol)
        anchor = self.manager.anchors.get(symbol)
        if anchor is None or symbol in self._refind:
            self._refind.discard(symbol)
            return self.finder.find(symbol, description, category)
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
            return self.finder.detect_again(symbol, description, category, anchor)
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
        result = self.finder.find(symbol, description, self.category_of(symbol))
        if isinstance(result, anchoring.Ambiguous):
            raise ResolutionError(
                f"{symbol}: detected again, {len(result.candidates)} candidates match"
            )
        return result

    def unclaimed(
        self, symbol: str, percepts: Sequence[anchoring.Percept]
    ) -> tuple[anchoring.Percept, ...]:
        """Return the percepts not lying where another symbol's anchor places its object.

        See :meth:`partition`, whose first half this is.
        """
        return self.partition(symbol, percepts)[0]

    def partition(
        self, symbol: str, percepts: Sequence[anchoring.Percept]
    ) -> tuple[tuple[anchoring.Percept, ...], tuple[LeftOut, ...]]:
        """Return the percepts ``symbol`` may take, and those another anchor claims.

        Every anchor of another symbol of the same class counts, obsolete ones too
        (a robot move makes an anchor obsolete, not its object gone), except those
        of objects the robot moved since (:meth:`manipulated`): their last position
        is stale. A percept is claimed when it lies inside the planar χ² gate of
        the anchor's position (:func:`executor.resolution.priors.near_prior`)
        and the claimant's description fits it at least as well as ``symbol``'s
        does (a look-alike; the green box beside the red box's anchor is the
        green box's). An anchor within :data:`MOVED_STD` of the symbol's own
        anchor claims nothing from it: both denote one object (a disambiguation
        candidate and the symbol it was chosen for).
        """
        category = self.category_of(symbol)
        own = self.manager.anchors.get(symbol)
        here = [] if own is None or own.position is None else [own.position[:2]]
        claimed = claims(
            self.manager.anchors,
            self.table.types,
            category,
            skip={symbol, *self._displaced},
            near=here,
        )
        return partition(
            percepts, claimed, self.manager.find_params, self._keeps(symbol)
        )

    def _keeps(self, symbol: str) -> Keeps:
        """Return whether a claimant keeps a percept from ``symbol`` (see :meth:`partition`)."""
        mine = self.table.descriptions.get(symbol)
        grounding, tnorm = self.manager.grounding, self.manager.find_params.tnorm

        def keeps(claimant: str, percept: anchoring.Percept) -> bool:
            theirs = self.table.descriptions.get(claimant)
            if mine is None or theirs is None:
                return True
            fit = anchoring.match(theirs, percept.attributes, grounding, tnorm)
            own = anchoring.match(mine, percept.attributes, grounding, tnorm)
            return fit.possibility >= own.possibility

        return keeps

    @property
    def descriptions(self) -> Mapping[str, anchoring.SymbolicDescription]:
        """Return every symbol's description (the candidates described so far too)."""
        return self.table.descriptions

    def pose(self) -> worlds.Pose2D:
        """Return where the robot believes it is."""
        return self.world.pose_belief()

    def look(self, category: str) -> worlds.Pose2D:
        """Take a fresh image of ``category`` (the current one after); its pose."""
        return self.acquire(category, fresh=True).pose

    def turn_to(self, yaw: float, symbol: str, why: str) -> None:
        """Turn on the spot to heading ``yaw`` (rad), for a search, and trace why."""
        pose = self.world.pose_belief()
        self.drive_to(worlds.Pose2D(pose.x, pose.y, yaw), symbol, why)

    def drive_to(self, pose: worlds.Pose2D, symbol: str, why: str) -> None:
        """Drive to ``pose``, for a search, and trace why (an ``anchoring`` search record)."""
        result = self.world.apply(worlds.MoveTo(pose))
        self.trace.emit(
            "anchoring",
            self.world.time,
            operation="search",
            symbol=symbol,
            position=(pose.x, pose.y),
            detail=why if result.success else f"{why}: {result.message}",
        )
        if self.on_moved is not None:
            self.on_moved()

    def wait(self, seconds: float, symbol: str) -> None:
        """Let ``seconds`` of world time pass (the robot stands still), and trace it."""
        self.world.apply(worlds.Wait(seconds))
        self.trace.emit("event", self.world.time, event="robot_waited", symbol=symbol)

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
        self.camera.forget()
        if self.relative is not None:
            self.relative.robot_moved()

    def manipulated(self, symbol: str) -> None:
        """Note that the object moved (its anchor claims no place); drop its relations.

        The relations are deleted in relative mode.
        """
        self.release(symbol)
        if self.relative is not None:
            self.relative.manipulated(symbol)

    def release(self, symbol: str) -> None:
        """Note that the anchor's last position no longer says where its object is.

        It claims no place from other symbols (:meth:`partition`), and its
        sensed place goes: the object may have been moved since.
        """
        self._displaced.add(symbol)
        self.places.forget(symbol)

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

    def refind(self, symbol: str) -> None:
        """Find ``symbol`` afresh at its next resolution; its sensed place goes.

        For a symbol whose identity no longer holds (:class:`IdentityLost`):
        its anchor stays in the history, but the next resolution runs Find, as
        the first one did.
        """
        self._refind.add(symbol)
        self.places.forget(symbol)

    def bind(self, symbol: str, percept: anchoring.Percept) -> anchoring.Anchor:
        """Anchor ``symbol`` to one chosen percept (after disambiguation).

        A percept older than the symbol's anchor (the candidate's percept of an
        image taken before the symbol was last anchored) is not bound as it is:
        the object is looked for at its place in the current image, then in
        fresh ones, and the symbol is anchored to what is seen there now.

        Raises:
            ResolutionError: If the percept does not match the symbol's
                description, or the object is not seen at its place again.
        """
        percept = self._current(symbol, percept)
        description = self.table.description(symbol)
        result = self.manager.find(symbol, description, [percept])
        if not isinstance(result, anchoring.Anchor):
            raise ResolutionError(f"{symbol}: the chosen percept does not match")
        return result

    def _current(self, symbol: str, percept: anchoring.Percept) -> anchoring.Percept:
        """Return ``percept``, or the object at its place now if it is out of date."""
        anchor = self.manager.anchors.get(symbol)
        if anchor is None or percept.timestamp >= anchor.time:
            return percept
        place = planar(percept)
        category = self.category_of(symbol)
        if place is not None:
            for seen in self.acquire(category).percepts:
                if near(seen, place):
                    return seen
            again = self.look_at(category, place)
            if again is not None:
                return again
        raise ResolutionError(
            f"{symbol}: the object chosen was not seen again at its place"
        )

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


def _never(symbol: str, since: float) -> bool:
    """Return False: no object ever changes unseen (nothing kept)."""
    return False


def _grounded(anchor: anchoring.Anchor) -> bool:
    """Return whether the anchor was updated from a percept of the current cycle."""
    return anchor.status in (
        anchoring.AnchorStatus.GROUNDED,
        anchoring.AnchorStatus.TRACKED,
    )
