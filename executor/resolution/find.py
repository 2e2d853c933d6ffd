"""Find: ground a symbol on a percept of a fresh or current image.

The first time a symbol is anchored, and in mode ``none`` every time it is used,
the resolver finds it in an image. With an expected position (the world model's
prior, or the user's: :class:`~executor.resolution.priors.Expected`) the
percepts near it are the candidates, nearest first, so of two look-alikes each
symbol takes its own; the prior is a hint, not a gate: a match outside it is
taken when no other symbol's description fits it as well. Percepts where
another symbol's anchor places a look-alike are left out
(:mod:`executor.resolution.claims`). Not in view, the robot turns toward where
the symbol is expected and looks again, and once more after a moment; with no
expected position it looks where a match was seen before, around, and then from
elsewhere (:mod:`executor.resolution.explore`).
When nothing is found, the message says what was left out and why.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial

import numpy as np

import anchoring
from anchoring.find import Candidate, candidates
from executor.resolution import GONE, AnchorConflict, ResolutionError
from executor.resolution.absence import (
    GONE_AFTER,
    GONE_LOOKS,
    Absences,
    backed_off,
    conflict,
    empty_near,
    radius,
    shows_place,
)
from executor.resolution.camera import Acquisition
from executor.resolution.claims import LeftOut
from executor.resolution.explore import Answer, SearchParams, Sightings, search
from executor.resolution.looks import Looks
from executor.resolution.priors import Expected, distance2, near_prior
from executor.resolution.vacancy import (
    candidate_of,
    kin_places,
    note_vacant,
    vacancy,
    vacant_clause,
    view_from,
)

#: Fresh images Find takes (the first after turning toward the expected place,
#: each further one after waiting :data:`FIND_WAIT_S`) when the object is not in
#: the current one.
FIND_LOOKS = 2

#: Seconds Find waits before a further fresh look: what stood between the camera
#: and the object (a person) may have stepped away.
FIND_WAIT_S = 1.0


@dataclass(frozen=True, slots=True)
class Finder:
    """Finds symbols in images for one run's resolver.

    Attributes:
        manager: The anchoring manager (Find's parameters, the anchors).
        expected: Where each symbol with a prior is expected.
        looks: The resolver's images, claims, turns, drives and descriptions.
        sightings: What the head camera has seen (the places to look first).
        search: How a symbol without an expected position is searched for.
        absences: The images that showed each symbol's expected place empty.
        vacant: Per world-model object, the images that showed its expected
            place with nothing of its class in view, while a symbol without an
            expected place of that class was looked for (:mod:`.vacancy`).
        misses: Symbol -> its Finds that failed in the run.
        moved: Symbols whose objects the robot moved: the world model's
            expected place no longer says where they are.
    """

    manager: anchoring.Anchoring
    expected: Mapping[str, Expected]
    looks: Looks
    sightings: Sightings
    search: SearchParams = SearchParams()
    absences: Absences = field(default_factory=Absences)
    vacant: Absences = field(default_factory=Absences)
    misses: dict[str, int] = field(default_factory=dict)
    moved: set[str] = field(default_factory=set)

    def detect_again(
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
        chocolate cup in view while the coffee is out of it), and so is a percept
        nearer where another symbol's anchor places a look-alike than where this
        symbol was (the candidate just smelled, the only cup in view beside the
        robot). When none is near, the robot turns toward that spot and looks
        again.

        Raises:
            ResolutionError: If nothing matching is near the last position.
        """
        prior = near_prior(previous)
        expected = self.expected.get(symbol)
        # Near where it was last detected; failing that near the world model's
        # expected place: seen from elsewhere (the user pushed the robot to another
        # station) an object's detected centre moves with the viewpoint by more than
        # the last detection's spread.
        priors = [p for p in (prior, expected and expected.prior()) if p]
        acquisition = self.looks.acquire(category, fresh=True)
        free = self._nearer_own(symbol, acquisition.percepts, prior)
        result = self._near_priors(symbol, description, free, priors)
        if isinstance(result, anchoring.NotFound) and prior is not None:
            self.looks.turn_toward(prior.mean)
            acquisition = self.looks.acquire(category, fresh=True)
            free = self._nearer_own(symbol, acquisition.percepts, prior)
            result = self._near_priors(symbol, description, free, priors)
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
            where = (
                ""
                if prior is None
                else f" near ({prior.mean[0]:.2f}, {prior.mean[1]:.2f})"
            )
            raise ResolutionError(
                f"{symbol}: nothing in view{where} matches {description}"
            )
        return result

    def _nearer_own(
        self,
        symbol: str,
        percepts: tuple[anchoring.Percept, ...],
        prior: anchoring.SpatialPrior | None,
    ) -> tuple[anchoring.Percept, ...]:
        """Return the percepts but those nearer another anchor's look-alike than ``prior``.

        A percept another symbol's anchor claims (:meth:`Looks.partition`) stays
        when it lies nearer (χ² distance) where ``symbol`` was last detected than
        where the claimant places its object: of two close look-alikes each
        keeps its own. A symbol and the candidates it was told from
        (``symbol-k…``, ``symbol-h…``) claim nothing from each other: the chosen
        one denotes the symbol's object.
        """
        _, left = self.looks.partition(symbol, percepts)
        if not left:
            return percepts
        params = self.manager.find_params
        out = set()
        for item in left:
            if candidate_of(symbol, item.claimant):
                continue
            theirs = near_prior(self.manager.anchors[item.claimant])
            if theirs is None or prior is None:
                out.add(item.percept.id)
            elif distance2(theirs, item.percept, params) < distance2(
                prior, item.percept, params
            ):
                out.add(item.percept.id)
        return tuple(p for p in percepts if p.id not in out)

    def _near_priors(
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

    def find(
        self,
        symbol: str,
        description: anchoring.SymbolicDescription,
        category: str,
    ) -> anchoring.Anchor | anchoring.Ambiguous:
        """Find ``symbol`` in the current image, else toward where it may be.

        With an expected position the percepts near it come first (nearest
        first), so of two look-alikes each symbol takes its own; a match outside
        it is taken only when it is no look-alike of another symbol. Percepts
        where another symbol's anchor places a look-alike are left out. Not in
        view, the robot turns toward the expected place (without one, toward
        where a match was seen before) and takes :data:`FIND_LOOKS` fresh
        images (waiting :data:`FIND_WAIT_S` before each further one); without an
        expected position it then searches
        (:func:`~executor.resolution.explore.search`).

        Raises:
            ResolutionError: If nothing matches, naming what was left out and why.
        """
        expected = self.expected.get(symbol)
        prior = None if expected is None else expected.prior()
        left: list[LeftOut] = []
        #: Claimant -> a percept it holds that matches at the expected place.
        held: dict[str, LeftOut] = {}
        names = self.looks.descriptions
        kin = [] if expected else kin_places(symbol, description, self.expected, names)

        def attempt() -> Answer:
            acquisition = self.looks.acquire(category)
            free, out = self.looks.partition(symbol, acquisition.percepts)
            left[:] = out
            if expected is not None:
                self._note_absence(
                    symbol, description, expected, acquisition, free, out
                )
                fits = self._fits(description)
                for item in conflict(expected.mean, radius(expected.sigma), out, fits):
                    held[item.claimant] = item
            elif kin:
                detects = bool(self.sightings.seen.get(acquisition.category))
                note_vacant(self.vacant, kin, acquisition, detects, self.search)
            return self._in_view(symbol, description, free, prior)

        result = attempt()
        if kin and self.misses.get(symbol) and isinstance(result, anchoring.NotFound):
            result = self._view_kin(symbol, category, kin, attempt, result)
        places: list[np.ndarray] = []
        toward: object = None if expected is None else expected.mean
        if isinstance(result, anchoring.NotFound) and expected is None:
            places = self._seen_at(symbol, description)
            toward = places.pop(0) if places else None
        # Toward the expected place, then fresh looks (misses happen): an image
        # that missed the object is not looked at again, on a replan neither.
        for look in range(FIND_LOOKS):
            if not isinstance(result, anchoring.NotFound):
                break
            if look == 0:
                self.looks.turn_toward(toward)
            else:
                self.looks.wait(FIND_WAIT_S, symbol)
            self.looks.acquire(category, fresh=True)
            result = attempt()
        if expected is not None and isinstance(result, anchoring.NotFound):
            result = self._look_at_place(symbol, category, expected, attempt, result)
        if kin and isinstance(result, anchoring.NotFound):
            # Where its class is expected, before the search leads elsewhere;
            # once a Find of it failed (failing anyway), from the first image.
            after = 1 if self.misses.get(symbol) else GONE_AFTER
            empty = partial(vacancy, self.vacant, kin)
            where = kin[0][1].mean
            result = self._look_longer(
                symbol, category, attempt, result, empty, where, after
            )
        searched = ""
        if isinstance(result, anchoring.NotFound) and expected is None:
            result, searched = search(
                self.search, self.looks, symbol, category, attempt, places
            )
        if isinstance(result, anchoring.NotFound):
            self.misses[symbol] = self.misses.get(symbol, 0) + 1
            message = self._not_found(
                symbol, description, result, expected, left, searched, held, kin
            )
            for claimant in held:
                off = self._off_place(claimant)
                if off is not None:
                    raise AnchorConflict(
                        symbol,
                        claimant,
                        f"{message}; {claimant}'s anchor lies {off:.2f} m from where "
                        f"{claimant} is expected: {claimant} is found anew",
                    )
            raise ResolutionError(message)
        self.absences.clear(symbol)
        return result

    def _fits(
        self, description: anchoring.SymbolicDescription
    ) -> Callable[[anchoring.Percept], bool]:
        """Return whether a percept matches ``description`` (Find's least degree)."""
        least = self.manager.find_params.min_degree
        return lambda percept: self._degree(description, percept) >= least

    def _degree(
        self, description: anchoring.SymbolicDescription, percept: anchoring.Percept
    ) -> float:
        """Return how well ``percept`` matches ``description`` (its possibility)."""
        return anchoring.match(
            description,
            percept.attributes,
            self.manager.grounding,
            self.manager.find_params.tnorm,
        ).possibility

    def _off_place(self, symbol: str) -> float | None:
        """Return how far (m) ``symbol``'s anchor lies beyond its expected place, or None.

        None when it lies within :func:`~executor.resolution.absence.radius` of
        it, or either is unknown, or the robot moved the object (its expected
        place is stale).
        """
        if symbol in self.moved:
            return None
        expected = self.expected.get(symbol)
        anchor = self.manager.anchors.get(symbol)
        if expected is None or anchor is None or anchor.position is None:
            return None
        here = np.asarray(anchor.position[:2], dtype=float)
        off = float(np.hypot(*(here - np.asarray(expected.mean[:2], dtype=float))))
        return off if off > radius(expected.sigma) else None

    def _note_absence(
        self,
        symbol: str,
        description: anchoring.SymbolicDescription,
        expected: Expected,
        acquisition: Acquisition,
        free: Sequence[anchoring.Percept],
        left: Sequence[LeftOut],
    ) -> None:
        """Count an image that showed ``symbol``'s expected place empty (:mod:`.absence`).

        An image with no percept says nothing from a detector that has shown
        nothing of the class yet.
        """
        params = self.manager.find_params

        def other(percept: anchoring.Percept) -> bool:
            """Return True if another symbol's description fits it and ours not at all."""
            return self._degree(description, percept) == 0.0 and any(
                self._degree(theirs, percept) >= params.min_degree
                for name, theirs in self.looks.descriptions.items()
                if name != symbol and theirs.object_type == description.object_type
            )

        category = acquisition.category
        shown = bool(
            acquisition.percepts or self.sightings.seen.get(category)
        ) and shows_place(acquisition.pose, expected.mean, self.search)
        empty = empty_near(
            expected.mean,
            radius(expected.sigma),
            free,
            left,
            self._fits(description),
            other,
        )
        self.absences.note(symbol, acquisition, shown, empty)

    def _look_at_place(
        self,
        symbol: str,
        category: str,
        expected: Expected,
        attempt: Callable[[], Answer],
        result: Answer,
    ) -> Answer:
        """Return Find's answer after looking longer at ``symbol``'s expected place.

        Once a Find of ``symbol`` failed before (a run failing anyway), a robot
        standing too near the place for an image to show it
        (:func:`~executor.resolution.absence.backed_off`) backs off, facing the
        place, and looks longer at once (no image before showed the place);
        otherwise it does after :data:`GONE_AFTER` empty images
        (:meth:`_look_longer`).
        """
        back = None
        if self.misses.get(symbol):
            back = backed_off(self.looks.pose(), expected.mean, self.search)
        if back is not None:
            self.looks.drive_to(
                back, symbol, "its expected place too near to be in view"
            )
            self.looks.acquire(category, fresh=True)
            result = attempt()
        empty = partial(self.absences.of, symbol)
        after = GONE_AFTER if back is None else 1
        return self._look_longer(symbol, category, attempt, result, empty, None, after)

    def _look_longer(
        self,
        symbol: str,
        category: str,
        attempt: Callable[[], Answer],
        result: Answer,
        empty: Callable[[], int],
        toward: object = None,
        after: int = GONE_AFTER,
    ) -> Answer:
        """Return Find's answer after more looks at a place shown empty over several Finds.

        After ``after`` (:data:`~executor.resolution.absence.GONE_AFTER`) empty
        images in a row (``empty``; a run failing anyway), fresh images, :data:`FIND_WAIT_S`
        apart (turned ``toward`` the place first, if given), up to
        :data:`~executor.resolution.absence.GONE_LOOKS`, before the place is
        said to be empty; they stop once one does not add to the count (the
        place not in view, or something in it that may be the object).
        """
        if empty() < after or empty() >= GONE_LOOKS:
            return result
        if toward is not None:
            self.looks.turn_toward(toward)
        for _ in range(GONE_LOOKS - empty()):
            if not isinstance(result, anchoring.NotFound):
                break
            before = empty()
            self.looks.wait(FIND_WAIT_S, symbol)
            self.looks.acquire(category, fresh=True)
            result = attempt()
            if empty() <= before:
                break
        return result

    def _view_kin(
        self,
        symbol: str,
        category: str,
        kin: Sequence[tuple[str, Expected]],
        attempt: Callable[[], Answer],
        result: Answer,
    ) -> Answer:
        """Return Find's answer after backing away to show where ``kin`` are expected.

        Only when the current image shows nothing of the class, standing too
        near the place for an image to show it
        (:func:`~executor.resolution.vacancy.view_from`); one fresh image there.
        """
        if self.looks.acquire(category).percepts:
            return result
        place = kin[0][1].mean
        standing = view_from(self.looks.pose(), place, self.search)
        if standing is None:
            return result
        self.looks.drive_to(standing, symbol, "back from where its class is expected")
        self.looks.acquire(category, fresh=True)
        return attempt()

    def _seen_at(
        self, symbol: str, description: anchoring.SymbolicDescription
    ) -> list[np.ndarray]:
        """Return where a percept matching ``symbol`` and no other's anchor was seen."""
        params = self.manager.find_params
        category = description.object_type or ""

        def fits(percept: anchoring.Percept) -> float:
            if self.looks.partition(symbol, [percept])[1]:
                return 0.0  # where another symbol's anchor places a look-alike
            return self._degree(description, percept)

        return self.sightings.places(category, fits, params.min_degree)

    def _in_view(
        self,
        symbol: str,
        description: anchoring.SymbolicDescription,
        percepts: tuple[anchoring.Percept, ...],
        prior: anchoring.SpatialPrior | None,
    ) -> Answer:
        """Find ``symbol`` among ``percepts``: near its prior, else a unique match.

        A match outside the prior's gate is the symbol's only when no other
        symbol of its class is described so that it fits the percept as well (a
        look-alike, which only the prior tells apart).
        """
        result = self.manager.find(
            symbol, description, percepts, exclude_anchored=True, prior=prior
        )
        if prior is None or not isinstance(result, anchoring.NotFound):
            return result
        params = self.manager.find_params
        found, _ = candidates(description, percepts, self.manager.grounding, params)
        if len(found) != 1 or self._look_alike(symbol, description, found[0]):
            return result
        chosen = found[0].percept
        anchor = self.manager.find(symbol, description, [chosen], exclude_anchored=True)
        return anchor if not isinstance(anchor, anchoring.NotFound) else result

    def _look_alike(
        self,
        symbol: str,
        description: anchoring.SymbolicDescription,
        candidate: Candidate,
    ) -> bool:
        """Return True if another symbol of the class fits ``candidate`` as well."""
        params = self.manager.find_params
        own = candidate.match.possibility
        for other, theirs in self.looks.descriptions.items():
            if other == symbol or theirs.object_type != description.object_type:
                continue
            if self._degree(theirs, candidate.percept) >= own - params.margin:
                return True
        return False

    def _not_found(
        self,
        symbol: str,
        description: anchoring.SymbolicDescription,
        result: anchoring.NotFound,
        expected: Expected | None,
        left: Sequence[LeftOut],
        searched: str,
        held: Mapping[str, LeftOut],
        kin: Sequence[tuple[str, Expected]] = (),
    ) -> str:
        """Return why ``symbol`` was not found: the best degree, what was left out.

        A percept matching it at its expected place that another symbol's
        anchor holds (``held``, by claimant) is named as such: it may be the
        object, the claimant's anchor on it.

        After :data:`~executor.resolution.absence.GONE_LOOKS` consecutive images
        that showed its expected place with nothing of its class near it, the
        message says so, and that the object is
        :data:`~executor.resolution.GONE`. Without an expected place of its
        own, the same holds of the world model's objects of its class, after
        as many images that showed where they are expected and nothing of the
        class at all.
        """
        params = self.manager.find_params
        where = "" if expected is None else f" ({expected.describe()})"
        parts = [
            f"{symbol}: nothing in view matches {description}{where} "
            f"(best degree {result.best:.2f})"
        ]
        for claimant, item in held.items():
            degree = self._degree(description, item.percept)
            parts.append(
                f"a percept matching {degree:.2f} at {symbol}'s expected "
                f"place was left out: {claimant}'s anchor holds it (it may be "
                f"{symbol}, and {claimant}'s anchor on it)"
            )
        for item in left:
            if item.claimant in held:
                continue
            degree = self._degree(description, item.percept)
            if degree >= params.min_degree:
                parts.append(
                    f"a percept matching {degree:.2f} was left out: "
                    f"{item.claimant}'s anchor places its object there and "
                    f"{item.claimant}'s description fits it as well"
                )
        if searched:
            parts.append(searched)
        empty = self.absences.of(symbol)
        if expected is not None and empty >= GONE_LOOKS:
            parts.append(
                f"{empty} images in a row showed {symbol}'s expected place and "
                f"nothing that may be {symbol} {GONE}"
            )
        if kin and (vacant := vacancy(self.vacant, kin)) >= GONE_LOOKS:
            parts.append(vacant_clause(description.object_type, kin, vacant))
        return "; ".join(parts)
