"""Find: ground a symbol on a percept of a fresh or current image.

The first time a symbol is anchored, and in mode ``none`` every time it is used,
the resolver finds it in an image. With an expected position (the world model's
prior) only the percepts near it are candidates, nearest first, so of two
look-alikes each symbol takes its own; percepts where another symbol's anchor
places its object are left out (:mod:`executor.resolution.claims`). Not in view,
the robot turns toward where it is expected and looks again.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import anchoring
from executor.resolution import ResolutionError
from executor.resolution.camera import Acquisition
from executor.resolution.priors import distance2, expected_prior, near_prior

#: Fresh images Find takes (the first after turning toward the expected place)
#: when the object is not in the current one.
FIND_LOOKS = 2


class Looks(Protocol):
    """What Find needs of the resolver: images, unclaimed percepts, a turn."""

    def acquire(self, category: str, fresh: bool = False) -> Acquisition:
        """Return the current image of ``category`` (a new one if ``fresh``)."""

    def unclaimed(
        self, symbol: str, percepts: Sequence[anchoring.Percept]
    ) -> tuple[anchoring.Percept, ...]:
        """Return the percepts no other symbol's anchor claims."""

    def turn_toward(self, point: object) -> None:
        """Turn the robot toward ``point`` (None: stay)."""


@dataclass(frozen=True, slots=True)
class Finder:
    """Finds symbols in images for one run's resolver.

    Attributes:
        manager: The anchoring manager (Find's parameters, the anchors).
        expected: Prior (x, y) per symbol.
        looks: The resolver's images, claims and turns.
    """

    manager: anchoring.Anchoring
    expected: Mapping[str, tuple[float, float]]
    looks: Looks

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
        acquisition = self.looks.acquire(category, fresh=True)
        result = self._near_priors(symbol, description, acquisition.percepts, priors)
        if isinstance(result, anchoring.NotFound) and prior is not None:
            self.looks.turn_toward(prior.mean)
            acquisition = self.looks.acquire(category, fresh=True)
            result = self._near_priors(
                symbol, description, acquisition.percepts, priors
            )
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
        """Find ``symbol`` in the current image, else toward its expected position.

        With an expected position only the percepts near it are candidates (the
        nearest first), so of two look-alikes each symbol takes its own; percepts
        where another symbol's anchor places its object are left out either way.
        """
        expected = self.expected.get(symbol)
        prior = None if expected is None else expected_prior(expected)
        acquisition = self.looks.acquire(category)
        result = self.manager.find(
            symbol,
            description,
            self.looks.unclaimed(symbol, acquisition.percepts),
            exclude_anchored=True,
            prior=prior,
        )
        # Toward the expected place, then fresh looks (misses happen): an image
        # that missed the object is not looked at again, on a replan neither.
        for look in range(FIND_LOOKS):
            if not isinstance(result, anchoring.NotFound):
                break
            if look == 0:
                self.looks.turn_toward(expected)
            acquisition = self.looks.acquire(category, fresh=True)
            result = self.manager.find(
                symbol,
                description,
                self.looks.unclaimed(symbol, acquisition.percepts),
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
