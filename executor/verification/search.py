"""Candidates of a description in view, and a search for more.

A verification needs every candidate of a definite description, not only the
one Find grounded: :func:`others_in_view` lists the other candidates of the
current image, :func:`search` looks again and then toward where the other
objects of the class are expected, and :func:`percept_at` finds the object at
the place a candidate was sensed. Candidates are one object when they lie
within :data:`executor.resolution.places.SAME_PLACE` of each other (:func:`at_any`).
:func:`rivals` are the other percepts a sensed place cannot be told from.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

import anchoring
from anchoring.kalman import gate_threshold, mahalanobis2
from executor.core.phases import PhasePort
from executor.resolution.claims import LeftOut
from executor.resolution.places import near

#: The probability with which the object at a place lies within its gate
#: (:func:`consistent`: chi-square, 2 degrees of freedom, 9.21).
GATE = 0.99

#: Rounds of fresh looks a verification's search takes while it finds nothing
#: new and has seen fewer objects than the world model has of the class.
SEARCH_ROUNDS = 3


def others_in_view(
    port: PhasePort,
    symbol: str,
    known: Sequence[anchoring.Percept],
    left_out: list[LeftOut] | None = None,
) -> list[anchoring.Percept]:
    """Return the candidates in the current image other than ``known``, best first.

    Percepts another anchor claims (:meth:`~executor.resolution.resolver.Resolver.partition`)
    are no candidates; they are added to ``left_out`` if given.
    """
    resolver = port.resolver
    category = resolver.category_of(symbol)
    percepts, left = resolver.partition(symbol, resolver.acquire(category).percepts)
    if left_out is not None:
        left_out.extend(left)
    held = anchoring.find_hypotheses(
        symbol,
        port.table.description(symbol),
        percepts,
        port.table.grounding,
        resolver.manager.find_params,
    )
    places = [xy(p) for p in known]
    return [c.percept for c in held.candidates if not at_any(c.percept, places)]


def known_objects(port: PhasePort, symbol: str) -> list[str]:
    """Return the objects of ``symbol``'s class the world model knows of."""
    category = port.resolver.category_of(symbol)
    return [
        o
        for o in port.resolver.expected
        if o != symbol and port.table.types.get(o) == category
    ]


def search(
    port: PhasePort,
    symbol: str,
    tried: Sequence[np.ndarray],
    rounds: int = 1,
    covered: Sequence[np.ndarray] = (),
    left_out: list[LeftOut] | None = None,
) -> list[anchoring.Percept]:
    """Look again, then toward where the other objects of the class are expected.

    Up to ``rounds`` times, while a round finds nothing new and fewer places
    were seen than the world model has objects of the class (each image may
    miss an object).

    Args:
        port: The phases' port.
        symbol: The symbol whose candidates are searched for.
        tried: One place per object tried (they count the objects seen).
        rounds: Rounds at most.
        covered: Further places of the objects tried (where the camera placed
            them from close by): a percept there is no new candidate either.
        left_out: Where the percepts another anchor claims are added (see
            :func:`others_in_view`).

    Returns:
        The new candidates (not where a tried one was), best first per image.
    """
    resolver = port.resolver
    category = resolver.category_of(symbol)
    port.trace.emit("hypothesis", port.time, symbol=symbol, search=True)
    found: list[anchoring.Percept] = []
    places = list(tried)
    elsewhere = list(covered)
    targets = [None] + [
        where.mean
        for other, where in sorted(resolver.expected.items())
        if other != symbol and port.table.types.get(other) == category
    ]
    for _ in range(rounds):
        for target in targets:
            if target is not None:
                resolver.turn_toward(target)
            resolver.acquire(category, fresh=True)
            for percept in others_in_view(port, symbol, [], left_out):
                if not at_any(percept, places + elsewhere):
                    found.append(percept)
                    places.append(xy(percept))
        if found or len(places) >= len(targets) - 1:
            break
    return found


def percept_at(
    port: PhasePort, name: str, place: np.ndarray
) -> anchoring.Percept | None:
    """Return a percept of the object at ``place``: ``name``'s, or in fresh images.

    ``name``'s anchor may have gone onto another percept while the robot stood
    at the candidate (a look-alike taken while its own object was missed);
    what was sensed there is the object at ``place``, so that is looked for,
    from where the robot faces, then turned toward the place (the robot went
    on to sense another candidate since, and faces that one).
    """
    anchor = port.resolver.manager.anchors.get(name)
    if anchor is not None and anchor.percept is not None:
        if at_any(anchor.percept, [place]):
            return anchor.percept
    resolver = port.resolver
    category = resolver.category_of(name)
    seen = resolver.look_at(category, place)
    if seen is None:
        resolver.turn_toward(place)
        seen = resolver.look_at(category, place)
    return seen


def rivals(
    port: PhasePort,
    name: str,
    chosen: anchoring.Percept,
    place: anchoring.Percept,
) -> list[anchoring.Percept]:
    """Return the other percepts of the current image that may be at ``place``.

    A percept other than ``chosen`` (and not where it is) that lies within the
    two positions' uncertainty of ``place`` (:func:`consistent`) may be the
    object sensed there just as well: with one, nothing tells which of the two
    was sensed. When ``chosen`` is of an older image and nothing of the current
    one lies where it is, one such percept is ``chosen``'s object seen again;
    two are rivals.
    """
    category = port.resolver.category_of(name)
    current = port.resolver.acquire(category).percepts
    here = [xy(chosen)]
    seen = any(p is chosen or at_any(p, here) for p in current)
    others = [
        p
        for p in current
        if p is not chosen and not at_any(p, here) and consistent(p, place)
    ]
    return others if seen or len(others) > 1 else []


def consistent(percept: anchoring.Percept, place: anchoring.Percept) -> bool:
    """Return True if ``percept`` may be of the object seen at ``place``.

    Their planar squared Mahalanobis distance under the sum of both position
    covariances is within the :data:`GATE` quantile of chi-square; without
    covariances, within :data:`executor.resolution.places.SAME_PLACE`.

    >>> def cup(pid, x, var):
    ...     cov = np.eye(3) * var
    ...     return anchoring.Percept(
    ...         pid, "camera", 0.0, {"position": (x, 0.0, 0.8)}, {"position": cov}
    ...     )
    >>> consistent(cup("camera:1", 0.3, 0.016), cup("camera:2", 0.0, 0.008))
    True
    >>> consistent(cup("camera:1", 0.3, 0.001), cup("camera:2", 0.0, 0.001))
    False
    """
    a, b = percept.covariances.get("position"), place.covariances.get("position")
    if a is None or b is None:
        return at_any(percept, [xy(place)])
    delta = xy(percept) - xy(place)
    if not np.all(np.isfinite(delta)):
        return False
    cov = np.asarray(a)[:2, :2] + np.asarray(b)[:2, :2]
    return float(mahalanobis2(delta, cov)) <= gate_threshold(GATE, 2)


def xy(percept: anchoring.Percept) -> np.ndarray:
    """Return the percept's planar position (NaN where it has none).

    >>> xy(anchoring.Percept("camera:1", "camera", 0.0, {"position": (1, 2, 0)}))
    array([1., 2.])
    """
    position = percept.position()
    if position is None:
        return np.full(2, np.nan)
    return np.asarray(position[:2], dtype=float)


def at_any(percept: anchoring.Percept, places: Sequence[np.ndarray]) -> bool:
    """Return True if ``percept`` lies where one of ``places`` is (one object)."""
    return any(near(percept, p) for p in places)
