"""The object a disambiguation chose, bound only where its readings single it out.

The nose reads the air where it stands, whatever a candidate's anchor says
(``ReadingLog.at``: where the sensor stood). The readings that chose a
candidate are therefore evidence of the object at that place, and the symbol
may be bound to a percept only when that percept is the one object the camera
places there: under a noisy camera (a cup placed 0.15 to 0.25 m off from one
image to the next at noise x3, the robot's heading belief off by 0.2 rad after
a few moves) the look-alike beside it can lie as close to the place as the
cup itself, and a percept taken "near the place" is then a guess. A percept is
at the place when it lies within the uncertainty of both positions
(:func:`executor.verification.search.consistent`: squared Mahalanobis distance
within the chi-square gate); the chosen percept's own covariance stands for the
place's, since the nose was driven to that estimate. When the sensor stood
:data:`~executor.resolution.places.SAME_PLACE` or more from where the
candidate's anchor placed it as the readings were taken, and still within the
uncertainty of that place, the anchor may have gone onto the look-alike after
the approach: what was read is the object at the sensor, whichever it is. A
candidate singled out by the others' readings whose own readings decided
nothing was not chosen by what the nose read where it stood (off the cup,
between the two, it reads a mixture): its place is where its anchor placed it
as it was sensed.

:func:`smelled_object` takes no image when nothing is in doubt (every
look-alike is known to stand beyond that uncertainty of the place, and the
candidate's anchor either placed it where the nose stood or went beyond that
uncertainty too); else it looks at the current image, then,
turned toward the place read, at up to
:data:`~executor.resolution.places.LOOKS` fresh ones (verification's looks):
the first in which exactly one percept lies within that uncertainty, and
within :data:`~executor.resolution.places.SAME_PLACE` of the place itself,
gives the object (alone in an image only because the look-alike was missed
there, a percept 0.3 m off is the look-alike as likely as not). In none, which
cup was smelled is not known: the candidates' anchors claim no place any more
and the replan finds and smells them anew (within the run's replans), rather
than grasping one of two cups the readings do not tell apart.
:func:`sensed_object` runs the checks of a chosen candidate in order (its
percept at the place sensed, an object seen there, then :func:`smelled_object`).
"""

from __future__ import annotations

import numpy as np

import anchoring
from executor.core.phases import PhasePort
from executor.resolution import ResolutionError
from executor.resolution.places import LOOKS, SAME_PLACE, near
from executor.verification.candidates import (
    _looking,
    at_smelled_place,
    release,
    seen_at_place,
)
from executor.verification.comparison import ReadingLog
from executor.verification.search import consistent, known_objects
from executor.verification.sensors import Sensor
from executor.verification.subproblem import SubProblem


def place_read(log: ReadingLog, atom: str) -> tuple[float, float] | None:
    """Return where ``atom`` was read: where the sensor stood, else where its object was.

    >>> log = ReadingLog(places={"coffee k0": (1.0, 0.1)})
    >>> place_read(log, "coffee k0"), place_read(log, "coffee k1")
    ((1.0, 0.1), None)
    >>> log.at["coffee k0"] = (1.0, 0.3)
    >>> place_read(log, "coffee k0")
    (1.0, 0.3)
    """
    return log.at.get(atom, log.places.get(atom))


def near_place(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Return True if two planar places lie within ``SAME_PLACE`` (one object there).

    >>> near_place((1.0, 0.1), (1.05, 0.0)), near_place((1.0, 0.1), (1.05, -0.1))
    (True, False)
    """
    return float(np.hypot(a[0] - b[0], a[1] - b[1])) < SAME_PLACE


def at_place(
    percepts: tuple[anchoring.Percept, ...], place: anchoring.Percept
) -> list[anchoring.Percept]:
    """Return the percepts that lie within the uncertainty of ``place``.

    >>> def cup(pid, x, var=0.002):
    ...     return anchoring.Percept(pid, "camera", 0.0, {"position": (x, 0.0, 0.8)},
    ...                              {"position": np.eye(3) * var})
    >>> [p.id for p in at_place((cup("camera:1", 0.05), cup("camera:2", 0.4)),
    ...                         cup("place", 0.0))]
    ['camera:1']
    >>> len(at_place((cup("camera:1", 0.05), cup("camera:2", 0.3)),
    ...              cup("place", 0.0, 0.009)))
    2
    """
    return [p for p in percepts if consistent(p, place)]


def smelled_object(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    chosen: str,
    percept: anchoring.Percept,
    log: ReadingLog,
) -> anchoring.Percept:
    """Return the percept of the object ``chosen``'s readings were taken at.

    ``percept`` is kept, without an image, when every other candidate's last
    percept lies beyond the two positions' uncertainty of the place read, no
    object of the class is unaccounted for, and the sensor stood where the
    candidate's anchor placed it as the readings were taken (within
    :data:`~executor.resolution.places.SAME_PLACE`), or so far from it that
    the anchor's percept is beyond that uncertainty too. Otherwise the one percept at
    the place read in the current image (when it is still current: no image is
    taken for it), or in a fresh one taken turned toward the place, stands for
    the object.

    Args:
        port: The phase port.
        symbol: The symbol being bound (for the message).
        sub: The disambiguation's sub-problem (its predicate, its candidates).
        chosen: The chosen candidate.
        percept: The percept the disambiguation chose by.
        log: Every reading the disambiguation took.

    Raises:
        ResolutionError: If no image shows exactly one object at the place
            read: which cup was smelled is not known. The candidates' anchors
            then claim no place, so that the replan finds them anew and smells
            them again.
    """
    atom = f"{sub.predicate} {chosen}"
    anchored = log.places.get(atom)
    where = place_read(log, atom) if _readings_chose(port, symbol, atom) else anchored
    if where is None:
        return percept
    # The anchor went elsewhere after the approach, and the place read is within
    # the uncertainty of where it went: it may be on the object read, or on the
    # look-alike beside it.
    moved = anchored is not None and not near_place(where, anchored)
    place = anchoring.Percept(
        f"{chosen}:read",
        "nose",
        percept.timestamp,
        {"position": np.array([where[0], where[1], 0.0], dtype=float)},
        dict(percept.covariances),
    )
    doubt = moved and consistent(percept, place)
    if not doubt and not _look_alike_may_be_there(port, symbol, sub, chosen, place):
        return percept
    resolver = port.resolver
    category = port.table.types[chosen]
    current = resolver.camera.current(category, port.pose(), port.time)
    if current is not None:
        there = at_place(current.percepts, place)
        if len(there) == 1 and near(there[0], np.asarray(where, dtype=float)):
            return percept if _same(percept, there[0]) else there[0]
    with _looking(port):
        resolver.turn_toward(where)
        for _ in range(LOOKS):
            there = at_place(resolver.acquire(category, fresh=True).percepts, place)
            if len(there) == 1 and near(there[0], np.asarray(where, dtype=float)):
                return there[0]
    release(port, sub)
    raise ResolutionError(
        f"{symbol}: {chosen} was sensed at ({where[0]:.2f}, {where[1]:.2f}), and "
        f"{len(there)} objects lie within the uncertainty of that place in "
        f"{LOOKS} images turned toward it: which one was sensed is not known"
    )


def _readings_chose(port: PhasePort, symbol: str, atom: str) -> bool:
    """Return True if ``atom``'s own readings chose its candidate.

    They did when they sensed it to hold, or when the candidates' readings
    were compared. A candidate singled out by the others' readings (the
    ``oneof``) whose own readings decided nothing was not chosen by what the
    nose read where it stood: standing off the cup, between the two, the nose
    reads a mixture, and the object nearest that place may be the look-alike
    the others' readings excluded. Its place is then where its anchor placed
    it as it was sensed.
    """
    verification = port.state.verification
    predicate = atom.split(" ", 1)[0]
    return (
        port.state.observations.get(atom) is True
        or f"{predicate} {symbol}" in verification.compared
    )


def _look_alike_may_be_there(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    chosen: str,
    place: anchoring.Percept,
) -> bool:
    """Return True unless every look-alike is known to stand away from ``place``.

    Each other candidate's last percept lies beyond the two positions'
    uncertainty of the place read, and there are as many candidates as the
    world model has objects of the class (none unaccounted for). Then no
    image is needed: no other object can be the one read there.
    """
    if len(sub.candidates) < len(known_objects(port, symbol)):
        return True
    for other in sub.candidates:
        if other == chosen:
            continue
        anchor = port.resolver.manager.anchors.get(other)
        seen = None if anchor is None else anchor.percept
        if seen is None or consistent(seen, place):
            return True
    return False


def _same(percept: anchoring.Percept, seen: anchoring.Percept) -> bool:
    """Return True if ``seen`` is ``percept`` or where it is (one object)."""
    if seen is percept or seen.id == percept.id:
        return True
    here = percept.position()
    return here is not None and near(seen, np.asarray(here[:2], dtype=float))


def sensed_object(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    ambiguous: anchoring.Ambiguous,
    choice: tuple[str, anchoring.Percept],
    sensing: Sensor,
    log: ReadingLog,
) -> anchoring.Percept:
    """Return the percept of the object sensed as the chosen candidate.

    ``choice`` is the candidate chosen and its percept; the object is the one
    at the place it was sensed
    (:func:`~executor.verification.candidates.at_smelled_place`,
    :func:`~executor.verification.candidates.seen_at_place`,
    :func:`smelled_object`).

    Raises:
        ResolutionError: If which object was sensed is not known.
    """
    chosen, percept = choice
    percept = at_smelled_place(port, symbol, sub, chosen, percept, log)
    percept = seen_at_place(port, symbol, sub, ambiguous, chosen, percept, sensing, log)
    return smelled_object(port, symbol, sub, chosen, percept, log)
