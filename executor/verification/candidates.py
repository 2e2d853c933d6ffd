"""A disambiguation's candidates looked at again and sensed: where each one stands.

:mod:`executor.verification.identify` tells the candidates of an ambiguous
definite description apart (sensing one of them:
:mod:`executor.verification.approach`); what it needs of where they stand is
here:

* whether the camera still sees a candidate that smelled of clean air, where it
  was found or where its latest estimate puts it (:func:`seen_where`);
* the percept of the object the nose smelled, when the chosen candidate's
  anchor has gone elsewhere since (:func:`at_smelled_place`), and the chosen
  cup seen again at its place before it is bound, when a candidate was seen
  away from where it was found (:func:`seen_at_place`);
* the candidates' anchors made to claim no place when their objects may have
  moved (:func:`release`), so that a replan finds them anew;
* a candidate whose reading is older than a possible move of it looked for
  again where it was sensed (:func:`seen_since_sensed`);
* the objects of the class no candidate stood for, searched for and sensed
  when a candidate was taken for a spurious percept (:func:`others_searched`),
  and the robot sent back to the one chosen (:func:`go_back`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

import numpy as np

import anchoring
import planner
from executor.core.outcome import StepFailure
from executor.core.phases import PhasePort
from executor.resolution import IdentityLost, ResolutionError
from executor.resolution.places import LOOKS, SAME_PLACE, near, planar
from executor.resolution.viewpoints import around, bearing
from executor.verification.approach import approach_and_sense
from executor.verification.comparison import ReadingLog, decide_by_comparison
from executor.verification.partial import sense_candidate
from executor.verification.search import (
    SEARCH_ROUNDS,
    consistent,
    known_objects,
    search,
    xy,
)
from executor.verification.sensors import Sensor
from executor.verification.subproblem import SubProblem


def seen_at_place(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    ambiguous: anchoring.Ambiguous,
    chosen: str,
    percept: anchoring.Percept,
    sensing: Sensor,
    log: ReadingLog,
) -> anchoring.Percept:
    """Return the chosen candidate's percept once it is seen where it was sensed.

    In doubt when its percept is of an image from before the robot last moved
    (the sub-plan went on to the other candidates, then came back) and a
    candidate was seen since :data:`~executor.resolution.places.SAME_PLACE`
    or more from where it was found (:func:`_strayed`): that object was moved,
    or its first estimate was off, and either way the place sensed may now
    hold its look-alike (a person moves what the robot does not see). The
    object must then be in an image of now at the percept's place (looked for
    in up to :data:`~executor.resolution.places.LOOKS` fresh ones,
    verification's looks); bound as it is, the percept keeps the approach the
    sub-plan made. Not there, an object the camera sees within the two
    positions' uncertainty of it (:func:`executor.verification.search.consistent`:
    the same cup placed off by a noisy camera, or a look-alike put there) is
    smelled again, and taken only if it reads the predicate again, and only
    when no look-alike read it in this run: once two candidates read it (a
    biased unit reads the chocolate "coffee" too), or the choice was a
    comparison of close readings, reading it again does not tell the object
    from its look-alike.

    Raises:
        ResolutionError: If nothing is seen there, or what is seen does not
            read the predicate again. The candidates' anchors then claim no
            place (any of their objects may have been moved), so that the
            replan finds them anew.
    """
    anchor = port.resolver.manager.anchors.get(chosen)
    place = planar(percept)
    if anchor is None or place is None or percept.timestamp >= anchor.time:
        return percept
    if not _strayed(port, sub, ambiguous):
        return percept
    resolver = port.resolver
    category = port.table.types[chosen]
    with _looking(port):
        seen = resolver.acquire(category).percepts
        if any(near(p, place) for p in seen):
            return percept
        if resolver.look_at(category, place) is not None:
            return percept
        seen = resolver.acquire(category).percepts
        nearby = sorted(
            (p for p in seen if consistent(p, percept)),
            key=lambda p: float(np.hypot(*(xy(p) - place))),
        )
    described = f"{sub.predicate} {symbol}"
    verification = port.state.verification
    alike = described in verification.contradicted or described in verification.compared
    if nearby and not alike:
        atom = f"{sub.predicate} {chosen}"
        resolver.bind(chosen, nearby[0])
        if approach_and_sense(port, chosen, atom, sensing, log):
            again = resolver.manager[chosen].percept
            if again is not None:
                return again
    release(port, sub)
    raise ResolutionError(
        f"{symbol}: {chosen}, chosen, is no longer seen where it was sensed "
        f"({place[0]:.2f}, {place[1]:.2f})"
        + (
            ""
            if not nearby
            else f", and the cup seen nearest it may be its look-alike: two "
            f"candidates read {sub.predicate} in this run"
            if alike
            else ", and the cup seen nearest it does not read so"
        )
    )


def at_smelled_place(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    chosen: str,
    percept: anchoring.Percept,
    log: ReadingLog,
) -> anchoring.Percept:
    """Return the percept of the object the nose smelled as the chosen candidate.

    The readings are of what stood where the candidate's anchor sent the nose
    (``ReadingLog.places``); an anchor tracked since onto a percept
    :data:`~executor.resolution.places.SAME_PLACE` or more from there (the
    look-alike beside it, under a noisy camera) is not the object smelled.
    Then the object is looked for at the smelled place in fresh images
    (verification's looks): one percept there is it.

    Raises:
        ResolutionError: If none or two percepts lie there: which cup was
            smelled is not known.
    """
    place = log.places.get(f"{sub.predicate} {chosen}")
    if place is None or near(percept, np.asarray(place)):
        return percept
    category = port.table.types[chosen]
    there: list[anchoring.Percept] = []
    with _looking(port):
        for _ in range(LOOKS):
            seen = port.resolver.acquire(category, fresh=True).percepts
            there = [p for p in seen if near(p, np.asarray(place))]
            if there:
                break
    if len(there) == 1:
        return there[0]
    raise ResolutionError(
        f"{symbol}: {chosen} was smelled at ({place[0]:.2f}, {place[1]:.2f}), its "
        f"anchor has gone to another percept since, and {len(there)} percepts "
        "lie there now: which cup was smelled is not known"
    )


def _strayed(port: PhasePort, sub: SubProblem, ambiguous: anchoring.Ambiguous) -> bool:
    """Return True if a candidate was last seen away from where it was found.

    Its anchor's last percept lies :data:`~executor.resolution.places.SAME_PLACE`
    or more from the percept it was found on (the same object stands within
    it, look-alikes further apart).
    """
    for name, candidate in zip(sub.candidates, ambiguous.candidates, strict=True):
        last = port.resolver.manager[name].percept
        found = planar(candidate.percept)
        if last is None or found is None or near(last, found):
            continue
        if planar(last) is not None:
            return True
    return False


def release(port: PhasePort, sub: SubProblem) -> None:
    """Let the candidates' anchors claim no place: their objects may have moved.

    So that the replan's Find sees every object in view as a candidate anew.
    """
    for candidate in sub.candidates:
        port.resolver.release(candidate)


def seen_since_sensed(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    chosen: str,
    others: Sequence[str],
    log: ReadingLog,
) -> None:
    """Look again for each other candidate that may have moved beside ``chosen``.

    A candidate's reading rules it out of being ``symbol`` at the place where
    it was taken. One that was out of the robot's sight since, and may have been
    moved (:meth:`executor.resolution.unseen.Unseen.place_unsure_since`), can
    stand anywhere now: when a fresh image from where the robot stands shows
    an object of its class other than the percept ``chosen``'s anchor is on
    (:func:`_beside`; right after ``chosen``'s reading, the view it was read
    from), that one may be it, within the nose's reach when ``chosen`` was
    read, or the cup ``chosen``'s anchor went onto. The robot then turns
    toward where the other's anchor places it and looks in fresh images (a
    re-check, ``verification.rechecks``; the images are verification's
    looks): seen there, its reading stands and it is anchored to what is seen.

    Raises:
        IdentityLost: If one is not seen there: the readings no longer say which
            object is which, and the candidates are found anew.
    """
    for other in others:
        since = log.times.get(f"{sub.predicate} {other}")
        # A reading takes no world time: a boundary at its own time is the
        # approach that brought the nose there, before it.
        if since is None or not port.unseen.place_unsure_since(
            other, math.nextafter(since, math.inf)
        ):
            continue
        category = port.table.types[other]
        if not _beside(port, chosen, category):
            continue
        place = _estimate(port, other)
        why = f"{other} was out of sight, and may have been moved, since it was sensed"
        port.trace.emit("recheck", port.time, symbol=other, why=why)
        port.state.verification.recheck()
        there = None
        if place is not None:
            with _looking(port):
                port.resolver.turn_toward(place)
                there = port.resolver.look_at(category, place)
        if there is not None:
            port.resolver.bind(other, there)
            continue
        release(port, sub)
        raise IdentityLost(
            symbol,
            f"{symbol}: {other}, sensed not {sub.predicate}, is not seen where it "
            "was sensed and may be the look-alike seen beside "
            f"{chosen}: the candidates are found anew",
        )


def _beside(port: PhasePort, chosen: str, category: str) -> bool:
    """Return True if a fresh image shows an object of ``category`` besides ``chosen``'s."""
    anchor = port.resolver.manager.anchors.get(chosen)
    mine = None if anchor is None or anchor.percept is None else anchor.percept.id
    with _looking(port):
        percepts = port.resolver.acquire(category).percepts
    return any(p.id != mine for p in percepts)


def candidate_ids(sub: SubProblem, ambiguous: anchoring.Ambiguous) -> dict[str, str]:
    """Return candidate symbol -> the id of the percept it was found on."""
    return {
        n: c.percept.id
        for n, c in zip(sub.candidates, ambiguous.candidates, strict=True)
    }


#: Where :func:`seen_where` saw a candidate: where it was found...
FOUND = "found"
#: ...or only where its anchor's latest estimate places it.
LATEST = "latest"


def seen_where(
    port: PhasePort,
    name: str,
    ambiguous: anchoring.Ambiguous,
    percept_id: str,
    seen: dict[str, str | None],
) -> str | None:
    """Return where the camera sees an object of candidate ``name`` now, or None.

    :data:`FOUND`: at the place it was found; else :data:`LATEST`: where its
    anchor's latest estimate puts it once the robot looked (an image from close
    by can place a cup better than the far one it was found in), when that is
    :data:`~executor.resolution.places.SAME_PLACE` or more away. The robot turns
    toward each place and looks in fresh images (counted as verification's
    looks); the candidate is anchored to what it sees there, so that an
    approach goes where the object stands (after a move its anchor can have
    taken a spurious percept elsewhere). Not seen from where the robot stands,
    it is looked for from further back (:func:`_from_afar`). Once per
    candidate; ``seen`` keeps the answer.
    """
    if name not in seen:
        percept = next(
            c.percept for c in ambiguous.candidates if c.percept.id == percept_id
        )
        category = port.table.types[name]
        where = None
        found = planar(percept)
        with _looking(port, acquisitions=False):
            for label in (FOUND, LATEST):
                place = found if label == FOUND else _estimate(port, name)
                if place is None:
                    continue
                if label == LATEST and found is not None:
                    if float(np.hypot(*(place - found))) < SAME_PLACE:
                        continue
                port.resolver.turn_toward(place)
                began = port.time
                there = port.resolver.look_at(category, place)
                if there is not None:
                    port.resolver.bind(name, there)
                    where = label
                    break
                if _tracked_since(port, name, began):
                    where = LATEST  # the looks' images fed its anchor, off the place
                    break
            if where is None and found is not None:
                where = FOUND if _from_afar(port, name, category, found) else None
        seen[name] = where
        if where is not None:
            port.trace.emit(
                "hypothesis",
                port.time,
                candidate=name,
                kept="nothing to smell there, but the camera still sees it",
                where=where,
            )
    return seen[name]


#: How far (m) from a candidate's place the robot stands for a last look at it
#: before taking it for a spurious percept: about where the first image saw it.
FAR_LOOK = 1.0


def _from_afar(port: PhasePort, name: str, category: str, place: np.ndarray) -> bool:
    """Return True if the camera sees candidate ``name`` at ``place`` from further back.

    From close by the camera can miss an object it saw from afar: a pose
    believed a few centimetres wrong puts the object under the image's lower
    edge, where no look turned toward its place shows it, and the nose,
    beyond its reach, smells nothing there. Standing nearer the place than
    :data:`FAR_LOOK`, the robot backs away to that distance on its bearing,
    facing the place, and looks in fresh images; seen there, the candidate
    is anchored to what is seen.
    """
    pose = port.pose()
    if float(np.hypot(place[0] - pose.x, place[1] - pose.y)) >= FAR_LOOK:
        return False
    target = (float(place[0]), float(place[1]))
    port.move(around(target, FAR_LOOK, bearing(target, pose)), viewpoint=name)
    there = port.resolver.look_at(category, place)
    if there is None:
        return False
    port.resolver.bind(name, there)
    return True


@contextmanager
def _looking(port: PhasePort, acquisitions: bool = True) -> Iterator[None]:
    """Count the images taken inside as verification's looks (and acquisitions).

    Counted even when the block returns or raises early.
    """
    before = port.resolver.images
    try:
        yield
    finally:
        taken = port.resolver.images - before
        port.state.verification.spent(
            acquisitions=taken if acquisitions else 0, looks=taken
        )


def _tracked_since(port: PhasePort, name: str, began: float) -> bool:
    """Return True if an image from ``began`` on updated candidate ``name``'s anchor.

    Track associates a percept to the anchor within the anchor's own
    uncertainty, wider than a look's fixed radius: a noisy image can place the
    cup beyond :data:`~executor.resolution.places.SAME_PLACE` of where it was
    found and still be the cup.
    """
    anchor = port.resolver.manager.anchors.get(name)
    return (
        anchor is not None
        and anchor.percept is not None
        and anchor.time_grounded >= began
    )


def _estimate(port: PhasePort, name: str) -> np.ndarray | None:
    """Return the planar position of candidate ``name``'s anchor now, or None."""
    anchor = port.resolver.manager.anchors.get(name)
    if anchor is None or anchor.position is None:
        return None
    return np.asarray(anchor.position[:2], dtype=float)


#: How many times the candidates whose readings may be of another object are
#: gone over before the readings are taken as they are (:func:`sensed_again`).
RECHECK_ROUNDS = 3


def sensed_again(
    port: PhasePort,
    predicate: str,
    candidates: Sequence[str],
    sensing: Sensor,
    log: ReadingLog,
) -> bool:
    """Sense again each candidate whose readings may be of another object now.

    Called when the readings contradict the ``oneof`` (two read the predicate,
    or none does). A candidate that, since it was sensed, was out of the
    robot's sight together with a look-alike
    (:meth:`executor.resolution.unseen.Unseen.identity_unsure_since`) may have
    been exchanged with it: its readings may be of the object that stands
    elsewhere now. They are dropped, and it is sensed again after an approach
    to where it is seen now, so that what decides is evidence of the objects
    as they stand. Each is a re-check (``verification.rechecks``); a candidate
    seen throughout keeps its readings.

    Going to one candidate can leave the others out of sight in turn: the
    candidates are gone over again while any is unsure, at most
    :data:`RECHECK_ROUNDS` times (a person who keeps exchanging them leaves the
    readings to contradict each other, and the caller fails).

    Returns:
        True if any candidate was sensed again.
    """
    again = False
    for _ in range(RECHECK_ROUNDS):
        unsure = [
            c
            for c in candidates
            if (since := log.times.get(f"{predicate} {c}")) is not None
            and port.unseen.identity_unsure_since(c, since)
        ]
        for candidate in unsure:
            atom = f"{predicate} {candidate}"
            why = (
                f"{candidate} and a look-alike were out of sight together since "
                f"it was sensed {predicate}"
            )
            port.trace.emit("recheck", port.time, symbol=candidate, why=why)
            port.state.verification.recheck()
            log.forget(atom)
            port.state.observations.pop(atom, None)
            approach_and_sense(port, candidate, atom, sensing, log)
        again = again or bool(unsure)
    return again


def others_searched(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    ambiguous: anchoring.Ambiguous,
    chosen: str,
    sensing: Sensor,
    log: ReadingLog,
    margin: float | None,
) -> str:
    """Return the candidate that holds once the objects no candidate stood for are sensed.

    For ``chosen``, sensed to hold, whose uniqueness rests on a candidate taken
    for a spurious percept (nothing smelled there, nothing seen there): the
    candidates were then fewer objects than they seemed, and a look-alike the
    first image did not show (missed, or placed far off) may be the referent
    as well (a biased nose can read the chocolate "coffee" three times in a
    row). The robot looks for the objects of the class the world model has
    (:func:`executor.verification.search.search`) and senses each one it finds
    where no candidate was (:func:`executor.verification.partial.sense_candidate`,
    a candidate of its own); one that smells of nothing there is no object.
    The readings of every other one are compared with ``chosen``'s (the
    grounding's margin): one trailing it is ruled out; one sensed to hold,
    placed, whose readings beat ``chosen``'s by the margin is the referent
    instead (*inferred by comparison*). Without a margin, every other one must
    be sensed not to hold. The robot then goes back to the one returned. None
    found, ``chosen`` stands (the caller reports it inferred).

    Raises:
        ResolutionError: If a candidate found cannot be sensed, or the
            comparison tells it and ``chosen`` apart neither way.
    """
    if len(known_objects(port, symbol)) < 2:
        return chosen
    found = [xy(c.percept) for c in ambiguous.candidates]
    latest = [
        xy(percept)
        for c in sub.candidates
        if (percept := port.resolver.manager[c].percept) is not None
    ]
    predicate = sub.predicate
    best = chosen
    sensed = False
    for percept in search(port, symbol, found + latest, SEARCH_ROUNDS):
        held = sense_candidate(port, symbol, percept, predicate, sensing, log)
        sensed = True
        name = f"{symbol}-h{port.state.verification.sensed}"
        atom = f"{predicate} {name}"
        if held is None:
            raise ResolutionError(
                f"{symbol}: {name}, a cup found by the search, could not be "
                f"sensed: {best}, read {predicate}, is not shown to be the only one"
            )
        if log.vacant(atom):
            continue
        if margin is None:
            if port.state.observations.get(atom) is False:
                continue
            raise ResolutionError(
                f"{symbol}: {name}, a cup found by the search, is not sensed not "
                f"{predicate}: {best} is not shown to be the only one"
            )
        degrees = {
            best: log.degrees.get(f"{predicate} {best}", []),
            name: log.degrees.get(atom, []),
        }
        cause = (
            f"{symbol}: {name}, a cup found by the search, is not told from "
            f"{best}, sensed {predicate}"
        )
        try:
            winner = decide_by_comparison(
                port, symbol, predicate, degrees, margin, cause
            )
        except ResolutionError:
            # Two objects apart by place the readings do not tell apart: an
            # object not sensed later in the run may be the referent too.
            port.state.verification.contradicted.add(f"{predicate} {symbol}")
            raise
        if winner == name:
            if not isinstance(held, anchoring.Percept):
                raise ResolutionError(
                    f"{cause}: its readings beat {best}'s, but it was not sensed "
                    f"{predicate} where it was seen"
                )
            best = name
    if sensed:
        go_back(port, best)
    return best


def go_back(port: PhasePort, candidate: str) -> None:
    """Go near ``candidate`` again, where the sub-plan's goal had left the robot.

    Its steps and images are verification's, so the plan's own count is the one
    it would have been without the check.
    """
    if "gonear" not in port.skills:
        return
    steps, images = port.state.steps, port.resolver.images
    try:
        port.walk(planner.ActionNode(f"gonear {candidate}", None))
    except StepFailure as error:
        raise ResolutionError(f"going back to {candidate} failed: {error}") from None
    finally:
        port.state.verification.spent(
            acquisitions=port.resolver.images - images, steps=port.state.steps - steps
        )
