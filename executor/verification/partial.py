"""A partial match is a hypothesis: verify it before the symbol is grounded.

Find grounds a definite description on its best candidate even when a predicate
of the description is unobserved on it (necessity < possibility: "coffee" before
smelling). Seed 001, Sec. 5.2: such a match is only partial. One visible cup of
two is not "the cup of coffee" until smelled. :func:`verify_partial` is what the
executor does with it, the first time the symbol is anchored (so before any action
on it):

* If a registered skill senses the missing predicate's attribute (the nose:
  smell), the candidates are sensed one by one, best first (go near the
  candidate, read until
  :func:`~executor.verification.readings.sequential_verdict` decides, at most
  :data:`~executor.verification.readings.MAX_READINGS` readings). The first
  one the readings say satisfies the predicate is the anchor, once told apart
  from the others (:mod:`executor.verification.referent`); any other is
  excluded. A candidate is sensed the way the plan would sense the symbol, by
  the problem's own sensing action bound to that skill
  (:mod:`executor.verification.sensors`). When every candidate in view was
  excluded, the robot searches for
  more.
* Otherwise it searches for further candidates: it looks again, then turns toward
  where the other objects of the class are expected. A single candidate left is
  grounded with the predicate *assumed* (reported as such); several are ambiguous.

Searching never asserts anything: it adds candidates. When neither sensing nor
searching finds one that holds, the symbol cannot be anchored, and the run fails
honestly with that cause. The head-camera images taken while verifying are counted
apart (``Verification.acquisitions``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

import anchoring
import planner
from executor.core.outcome import StepFailure
from executor.core.phases import Found, PhasePort
from executor.resolution import ResolutionError
from executor.resolution.claims import LeftOut
from executor.resolution.places import LOOKS
from executor.skills.contract import Skill
from executor.verification.comparison import (
    ReadingLog,
    band_of,
    mean_agrees,
)
from executor.verification.readings import (
    MAX_READINGS,
    may_hold,
    recording,
    sequential_verdict,
)
from executor.verification.referent import (
    Smelled,
    bind_chosen,
    ground_unique,
    single_out,
)
from executor.verification.search import (
    SEARCH_ROUNDS,
    at_any,
    consistent,
    known_objects,
    others_in_view,
    percept_at,
    rivals,
    search,
    xy,
)
from executor.verification.sensors import Sensor, sensors
from executor.verification.transient import seen_again


def needs_verification(port: PhasePort, symbol: str, anchor: anchoring.Anchor) -> bool:
    """Return True if ``anchor`` is a partial match of a definite description."""
    if symbol in port.state.verification.verified:
        return False
    description = port.table.description(symbol)
    return description.definite and bool(anchoring.missing_predicates(anchor))


def verify_partial(port: PhasePort, symbol: str, found: Found) -> Found:
    """Return the anchor of ``symbol`` once its partial match is verified.

    A grounding phase: an ambiguity, a full match and a symbol verified before
    are left as they are.

    Raises:
        ResolutionError: If no candidate can be shown to satisfy the description.
    """
    if not isinstance(found, anchoring.Anchor) or not needs_verification(
        port, symbol, found
    ):
        return found
    anchor = found
    verifier = port.state.verification
    if symbol in verifier.failed:
        raise ResolutionError(verifier.failed[symbol])
    before, steps = port.resolver.images, port.state.steps
    try:
        result = _verify(port, symbol, anchor)
    except ResolutionError as error:
        verifier.failed[symbol] = str(error)
        raise
    finally:
        verifier.spent(
            acquisitions=port.resolver.images - before, steps=port.state.steps - steps
        )
    verifier.verified.add(symbol)
    return result


def _verify(port: PhasePort, symbol: str, anchor: anchoring.Anchor) -> anchoring.Anchor:
    missing = sorted(anchoring.missing_predicates(anchor))
    object_type = port.table.types[symbol]
    predicate, sensing = _sensable(port, missing, object_type)
    port.trace.emit(
        "hypothesis",
        port.time,
        symbol=symbol,
        missing=missing,
        sensing=sorted({s.skill for s in sensing}),
    )
    if anchor.percept is None:
        raise ResolutionError(f"{symbol}: a partial match without a percept")
    if predicate is None:
        return _search_only(port, symbol, anchor, missing)
    tried: list[np.ndarray] = []  # one place per candidate sensed
    covered: list[np.ndarray] = []  # where the camera placed them from close by
    left: list[LeftOut] = []  # percepts of its images other anchors claim
    candidates = [
        anchor.percept,
        *others_in_view(port, symbol, [anchor.percept], left),
    ]
    searched = seen_twice_searched = False
    log = ReadingLog()
    smelled: list[Smelled] = []
    held: list[tuple[str, anchoring.Percept]] = []  # candidates sensed to hold
    known = len(known_objects(port, symbol))
    category = port.resolver.category_of(symbol)
    first = max(
        1, port.resolver.camera.images_of(category)
    )  # the image of the candidates
    while True:
        for percept in candidates:
            if at_any(percept, tried + covered):
                continue
            tried.append(xy(percept))
            chosen = sense_candidate(port, symbol, percept, predicate, sensing[0], log)
            name = f"{symbol}-h{port.state.verification.sensed}"
            covered += _placed(port, name, tried[-1])
            if isinstance(chosen, Smelled):
                smelled.append(chosen)
            elif chosen is not None:
                held.append((f"{symbol}-h{port.state.verification.sensed}", chosen))
        if held and (searched or len(tried) >= known):
            if not seen_twice_searched and (
                objects := _held_once(predicate, held, smelled, log, known)
            ):
                # The ones sensed to hold may be one object seen twice: the
                # others of its class are looked for before they are compared.
                seen_twice_searched = True
                candidates = search(
                    port, symbol, objects, SEARCH_ROUNDS, tried + covered, left
                )
                continue
            return ground_unique(
                port,
                symbol,
                predicate,
                held,
                smelled,
                sensing[0],
                log,
                len(tried) >= known
                and objects_apart(predicate, held, smelled, log) >= known,
            )
        if searched:
            reason = (
                f"{symbol}: none of the {len(tried)} candidate(s) found was sensed "
                f"{predicate} (by {sensing[0].skill})"
            )
            if len(tried) < known:
                stray = [o for o in left if not at_any(o.percept, tried + covered)]
                reason += "; " + _not_found(
                    known - len(tried),
                    known,
                    category,
                    (first, port.resolver.camera.images_of(category)),
                    stray,
                )
            chosen = single_out(port, symbol, predicate, smelled, log, reason)
            port.resolver.places.pin(symbol, chosen)
            bound = bind_chosen(port, symbol, chosen)
            port.state.observations[f"{predicate} {symbol}"] = True
            return bound
        # A definite description holds of one object: the others of its class
        # are looked for (and sensed) before one sensed true is taken for it.
        candidates = search(port, symbol, tried, SEARCH_ROUNDS, covered, left)
        searched = True


def _not_found(
    missing: int,
    known: int,
    category: str,
    images: tuple[int, int],
    stray: Sequence[LeftOut] = (),
) -> str:
    """Return the clause saying why ``missing`` objects of the class were not found.

    ``images`` are the first and last of the run's images of ``category`` the
    candidates were looked for in (the run numbers its images of a class 1,
    2, ...). With no ``stray`` percept (one another anchor claimed, away from
    the candidates tried) none of their percepts may have been one of the
    ``missing`` objects: they were not detected, which a run's truth can check
    against what the detector gave. Otherwise they may be among the stray
    percepts, not told from the claimants' objects, and the clause says so.

    >>> print(_not_found(1, 2, "cup", (3, 9)))  # doctest: +NORMALIZE_WHITESPACE
    1 of the 2 objects of class cup the world model has were not found where
    they were expected, nor in any of the run's cup images 3 to 9: not detected
    (gone, moved out of view, or missed by the detector)
    >>> print(_not_found(1, 2, "cup", (3, 9), [LeftOut(None, "c-h1")] * 2))
    ... # doctest: +NORMALIZE_WHITESPACE
    1 of the 2 objects of class cup the world model has were not found where
    they were expected, nor in any of the run's cup images 3 to 9 but as 2
    percept(s) lying where c-h1's anchor places its object: not told apart
    from that object
    """
    head = (
        f"{missing} of the {known} objects of class {category} the world model has "
        "were not found where they were expected, nor in any of the run's "
        f"{category} images {images[0]} to {images[1]}"
    )
    if not stray:
        return (
            f"{head}: not detected (gone, moved out of view, or missed by the detector)"
        )
    claimants = sorted({o.claimant for o in stray})
    where = (
        f"{claimants[0]}'s anchor places its object: not told apart from that object"
        if len(claimants) == 1
        else f"the anchors of {', '.join(claimants)} place their objects: not told "
        "apart from those objects"
    )
    return f"{head} but as {len(stray)} percept(s) lying where {where}"


def _held_once(
    predicate: str,
    held: Sequence[tuple[str, anchoring.Percept]],
    smelled: Sequence[Smelled],
    log: ReadingLog,
    known: int,
) -> list[np.ndarray]:
    """Return one place per object tried, if those sensed to hold may be one object.

    Two or more candidates sensed to hold, each within the others' places'
    uncertainty (:func:`~executor.verification.search.consistent`: a noisy
    camera places one cup apart from two viewpoints), are counted one object,
    and each candidate sensed otherwise beyond them (not smelling of nothing)
    one more. [] when they may not be one object, or the objects so counted
    are as many as the world model has of the class (``known``).
    """
    percepts = [p for _, p in held]
    if len(percepts) < 2 or not all(
        consistent(a, b) for i, a in enumerate(percepts) for b in percepts[i + 1 :]
    ):
        return []
    others = [
        s.place
        for s in smelled
        if not log.vacant(f"{predicate} {s.name}")
        and not any(consistent(s.seen, p) for p in percepts)
    ]
    return [xy(percepts[0]), *others] if 1 + len(others) < known else []


def objects_apart(
    predicate: str,
    held: Sequence[tuple[str, anchoring.Percept]],
    smelled: Sequence[Smelled],
    log: ReadingLog,
) -> int:
    """Return how many objects the candidates sensed are, told apart by place.

    A candidate within the uncertainty of one counted before
    (:func:`~executor.verification.search.consistent`) may be that object
    seen again: a noisy camera places one cup 0.2 m apart from two viewpoints,
    and the two readings are then of one object, whatever they read. Those
    sensed to hold are counted first; one that smelled of nothing is no
    object sensed (no odour there: a spurious percept, or the nose off the
    cup). Every object of the class is sensed only when this count reaches
    the world model's.
    """
    counted: list[anchoring.Percept] = []
    sensed = [s.seen for s in smelled if not log.vacant(f"{predicate} {s.name}")]
    for percept in [p for _, p in held] + sensed:
        if not any(consistent(percept, c) for c in counted):
            counted.append(percept)
    return len(counted)


def _placed(port: PhasePort, name: str, found: np.ndarray) -> list[np.ndarray]:
    """Return where candidate ``name``'s anchor placed its object from close by.

    Seen from close by while it was sensed, a cup is placed better than from
    afar: a search's percept there is the same cup, not another candidate.
    Only a place within :data:`~executor.resolution.places.SAME_PLACE` of
    where it was ``found`` counts; [] for none. An anchor that went further
    (Reacquire or Track took the look-alike beside it while its own cup was
    missed) is no longer the candidate's: it is made obsolete (no image tracks
    it on) and released (it claims no place), so that the cup it went onto,
    never sensed, is a candidate for the search like any other.
    """
    anchor = port.resolver.manager.anchors.get(name)
    if anchor is None or anchor.percept is None:
        return []
    if not at_any(anchor.percept, [found]):
        port.resolver.invalidate(
            name, "it went onto another object than the one sensed"
        )
        port.resolver.release(name)
        return []
    place = xy(anchor.percept)
    return [place] if np.all(np.isfinite(place)) else []


def _sensable(
    port: PhasePort, missing: Sequence[str], object_type: str
) -> tuple[str | None, list[Sensor]]:
    """Return the first missing predicate something senses, and its sensors."""
    for name in missing:
        found = sensors(port, name, object_type)
        if found:
            return name, found
    return None, []


def sense_candidate(
    port: PhasePort,
    symbol: str,
    percept: anchoring.Percept,
    predicate: str,
    sensing: Sensor,
    log: ReadingLog,
) -> anchoring.Percept | Smelled | None:
    """Go near one candidate and sense ``predicate`` on it; its percept if it holds.

    Every reading goes to ``log``; a candidate sensed that did not show to hold
    is returned as :class:`Smelled` (None: it could not be sensed).

    It holds only when the readings decide so
    (:func:`~executor.verification.readings.sequential_verdict`: true readings
    ahead of false ones by ``READINGS``, unknown ones ignored, at most
    ``MAX_READINGS``): one reading of a noisy sensor is not evidence
    enough to ground a definite description (a noisy nose reads chocolate as
    coffee now and then). Readings that decide false, or never decide, leave the
    candidate unverified; the next is tried. The percept returned lies where
    the robot went to sense (:func:`~executor.verification.search.percept_at`),
    not where the candidate's anchor may have gone since: with its object
    missed in an image, Reacquire can take the look-alike beside it. A place
    that another percept of the image may be at too
    (:func:`~executor.verification.search.rivals`: look-alikes side by side
    under a noisy camera) does not say which of the two was sensed: the
    candidate is then not shown to hold.
    """
    number = port.state.verification.sense()
    description = port.table.description(symbol)
    observed = description.predicates - {predicate}
    name = f"{symbol}-h{number}"
    port.describe_candidate(name, symbol, observed or description.predicates)
    port.resolver.bind(name, percept)
    atom = f"{predicate} {name}"
    sense = planner.SenseNode(
        sensing.step(name), (atom,), (((True,), None), ((False,), None))
    )
    votes: list[bool | None] = []
    try:
        if "gonear" in port.skills:
            approach = planner.ActionNode(f"gonear {name}", None)
            port.check(approach)
            port.walk(approach)
        port.check(sense)
        recorded = {sensing.skill: recording(port.skills[sensing.skill], log)}
        _read(port, symbol, atom, sense, votes, log, recorded)
    except (StepFailure, ResolutionError) as error:
        port.trace.emit("hypothesis", port.time, symbol=symbol, unverified=str(error))
        return None
    verdict = _decided(port, atom, votes, log)
    where = log.at.get(atom)
    there = xy(percept) if where is None else np.asarray(where, dtype=float)
    chosen = None
    if verdict is True:
        chosen = _sensed_there(port, symbol, name, percept, there)
    holds = chosen is not None
    port.state.observations[atom] = holds
    port.trace.emit("hypothesis", port.time, symbol=symbol, candidate=name, votes=votes)
    return chosen if holds else Smelled(name, there, verdict, percept)


def _sensed_there(
    port: PhasePort,
    symbol: str,
    name: str,
    place: anchoring.Percept,
    there: np.ndarray,
) -> anchoring.Percept | None:
    """Return the percept of the object candidate ``name`` was sensed at, or None.

    ``place`` is the candidate's percept, ``there`` where the readings were
    taken. None (and why, in the trace) when the sensor stood away from the
    candidate (what it read is not the candidate's), when nothing is seen
    there, or when another percept may be at the place as well.
    """
    chosen = None
    if not at_any(place, [there]):
        unverified = "the sensor read away from it"
    elif (chosen := percept_at(port, name, there)) is None:
        unverified = "nothing seen where it was sensed"
    elif rivals(port, name, chosen, place):
        unverified = (
            "another object seen may be the one sensed (a look-alike beside it)"
        )
        chosen = None
    else:
        return chosen
    port.trace.emit(
        "hypothesis", port.time, symbol=symbol, candidate=name, unverified=unverified
    )
    return None


def _read(
    port: PhasePort,
    symbol: str,
    atom: str,
    sense: planner.SenseNode,
    votes: list[bool | None],
    log: ReadingLog,
    skills: Mapping[str, Skill],
) -> None:
    """Sense ``atom`` until the readings decide, or cannot decide that it holds.

    The sensing step runs with ``skills`` (its skill recording into ``log``).
    """
    while len(votes) < MAX_READINGS and may_hold(votes):
        port.state.observations.pop(atom, None)
        try:
            port.walk(sense, skills)
        except StepFailure as error:
            port.trace.emit(
                "hypothesis",
                port.time,
                symbol=symbol,
                unmeasured=str(error),
            )
        votes.append(port.state.observations.get(atom))
        if _decided(port, atom, votes, log) is not None:
            break


def _decided(
    port: PhasePort, atom: str, votes: Sequence[bool | None], log: ReadingLog
) -> bool | None:
    """Return the verdict of ``votes`` if their mean degree agrees, else None."""
    verdict = sequential_verdict(votes)
    if not isinstance(verdict, bool):
        return None
    band = band_of(port.table, atom)
    return verdict if mean_agrees(log.degrees.get(atom, []), verdict, band) else None


def _search_only(
    port: PhasePort,
    symbol: str,
    anchor: anchoring.Anchor,
    missing: Sequence[str],
) -> anchoring.Anchor:
    """Ground on the only candidate a search finds, the predicates assumed.

    Several candidates are looked at again first
    (:func:`executor.verification.transient.seen_again`): one that is not there in fresh
    images at its place was a spurious percept, not a second object, and does
    not make the description ambiguous.
    """
    assert anchor.percept is not None
    seen = [anchor.percept, *others_in_view(port, symbol, [anchor.percept])]
    if len(seen) == 1:
        seen += search(port, symbol, [xy(anchor.percept)])
    if len(seen) == 1:
        port.state.verification.assumed.update(f"{p} {symbol}" for p in missing)
        return port.resolver.bind(symbol, anchor.percept)
    kept = [again for _, again in seen_again(port, symbol, seen)]
    if not kept:
        raise ResolutionError(
            f"{symbol}: none of the {len(seen)} candidates matching partially was "
            f"seen again at its place in {LOOKS} fresh images"
        )
    if len(kept) > 1:
        raise ResolutionError(
            f"{symbol}: {len(kept)} candidates match partially (each seen again at "
            f"its place) and no registered skill senses {list(missing)}"
        )
    port.state.verification.assumed.update(f"{p} {symbol}" for p in missing)
    return port.resolver.bind(symbol, kept[0])
