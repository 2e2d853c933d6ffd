"""A partial match is a hypothesis: verify it before the symbol is grounded.

Find grounds a definite description on its best candidate even when a predicate
of the description is unobserved on it (necessity < possibility: "coffee" before
smelling). Seed 001, Sec. 5.2: such a match is only partial. One visible cup of
two is not "the cup of coffee" until smelled. :func:`verify_partial` is what the
executor does with it, the first time the symbol is anchored (so before any action
on it):

* If a registered skill senses the missing predicate's attribute (the nose:
  smell), the candidates are sensed one by one, best first (go near the
  candidate, read until :func:`sequential_verdict` decides, at most
  :data:`MAX_READINGS` readings). The first one the readings say satisfies the
  predicate is the anchor; any other is excluded. When every candidate in view
  was excluded, the robot searches for more.
* Otherwise it searches for further candidates: it looks again, then turns toward
  where the other objects of the class are expected. A single candidate left is
  grounded with the predicate *assumed* (reported as such); several are ambiguous.

Searching never asserts anything: it adds candidates. When neither sensing nor
searching finds one that holds, the symbol cannot be anchored, and the run fails
honestly with that cause. The head-camera images taken while verifying are counted
apart (``Verifier.acquisitions``).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

import anchoring
import planner
from executor.comparison import (
    ReadingLog,
    band_of,
    decide_by_comparison,
    margin_of,
    mean_agrees,
)
from executor.core.outcome import StepFailure
from executor.core.phases import Found, PhasePort
from executor.places import LOOKS, look_at, near
from executor.resolve import ResolutionError
from executor.skills import Skill, SkillCall, SkillContext, SkillResult
from executor.transient import seen_again

#: The lead a verdict's readings must have over the other verdict's (a
#: sequential probability-ratio test under a symmetric error rate e: a wrong
#: verdict has odds (e / (1 - e))^READINGS, the bound of three agreeing
#: readings in a row; readings the sensor cannot judge count for neither).
READINGS = 3

#: Readings a sensing step takes at most before it gives up undecided.
MAX_READINGS = 3 * READINGS

#: Rounds of fresh looks a verification's search takes while it finds nothing
#: new and has seen fewer objects than the world model has of the class.
SEARCH_ROUNDS = 3


def sequential_verdict(
    readings: Sequence[Hashable | None], lead: int = READINGS
) -> Hashable | None:
    """Return the verdict the readings decide, or None while they do not.

    Unknown readings (None) are ignored; a verdict is decided once its count
    exceeds every other verdict's by ``lead``.

    >>> sequential_verdict([None, True, True, None, True, True, None, None, True])
    True
    >>> sequential_verdict([True, False, True, True]) is None
    True
    >>> sequential_verdict([False, None, False, False])
    False
    """
    counts = Counter(r for r in readings if r is not None)
    if not counts:
        return None
    (best, n), *rest = counts.most_common()
    return best if n - (rest[0][1] if rest else 0) >= lead else None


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
        sensing=sensing,
    )
    if anchor.percept is None:
        raise ResolutionError(f"{symbol}: a partial match without a percept")
    if predicate is None:
        return _search_only(port, symbol, anchor, missing)
    tried: list[np.ndarray] = []
    candidates = [anchor.percept, *_others(port, symbol, [anchor.percept])]
    searched = False
    log = ReadingLog()
    smelled: list[Smelled] = []
    while True:
        for percept in candidates:
            if _seen(percept, tried):
                continue
            tried.append(_xy(percept))
            chosen = _sense(port, symbol, percept, predicate, sensing[0], log)
            if isinstance(chosen, Smelled):
                smelled.append(chosen)
                continue
            if chosen is not None:
                port.state.observations[f"{predicate} {symbol}"] = True
                port.resolver.places.pin(symbol, chosen)
                return port.resolver.bind(symbol, chosen)
        if searched:
            reason = (
                f"{symbol}: none of the {len(tried)} candidate(s) found is "
                f"{predicate} (sensed by {sensing[0]})"
            )
            chosen = _inferred(port, symbol, predicate, smelled, log, reason)
            port.state.observations[f"{predicate} {symbol}"] = True
            port.resolver.places.pin(symbol, chosen)
            return port.resolver.bind(symbol, chosen)
        candidates = _search(port, symbol, tried, SEARCH_ROUNDS)
        searched = True


@dataclass(frozen=True, slots=True)
class Smelled:
    """A candidate sensed while verifying that its readings did not show to hold.

    Attributes:
        name: Its candidate symbol.
        place: Where it was sensed (x, y).
        verdict: What the readings decided (None: undecided).
    """

    name: str
    place: np.ndarray
    verdict: bool | None


def _inferred(
    port: PhasePort,
    symbol: str,
    predicate: str,
    smelled: Sequence[Smelled],
    log: ReadingLog,
    reason: str,
) -> anchoring.Percept:
    """Return the candidate that elimination or comparison singles out.

    Only when every object of the class the world model knows was found and
    sensed (so the definite description denotes one of them) and none smells
    of nothing there: one left undecided with every other sensed false is
    inferred by elimination, else the one whose mean degree beats every other's
    by the grounding's margin is inferred by comparison.

    Raises:
        ResolutionError: ``reason``, and what the comparison found, if neither.
    """
    resolver = port.resolver
    category = resolver.category_of(symbol)
    known = [
        o
        for o in resolver.expected
        if o != symbol and port.table.types.get(o) == category
    ]
    atoms = {s.name: f"{predicate} {s.name}" for s in smelled}
    if len(smelled) < 2 or len(smelled) != len(known):
        raise ResolutionError(reason)
    if any(log.vacant(a) for a in atoms.values()):
        raise ResolutionError(f"{reason}; one smells of nothing there")
    open_ = [s for s in smelled if s.verdict is None]
    margin = margin_of(port.table, predicate, category)
    if len(open_) == 1 and all(s.verdict is False for s in smelled if s not in open_):
        chosen = open_[0]
    elif margin is not None:
        degrees = {n: log.degrees.get(a, []) for n, a in atoms.items()}
        name = decide_by_comparison(port, symbol, predicate, degrees, margin, reason)
        chosen = next(s for s in smelled if s.name == name)
    else:
        raise ResolutionError(reason)
    percept = _percept_at(port, chosen.name, chosen.place)
    if percept is None:
        raise ResolutionError(f"{reason}; nothing seen where {chosen.name} was sensed")
    port.state.verification.inferred.add(f"{predicate} {symbol}")
    return percept


def _sensable(
    port: PhasePort, missing: Sequence[str], object_type: str
) -> tuple[str | None, list[str]]:
    """Return the first missing predicate a registered skill senses, and those skills."""
    for name in missing:
        attribute = port.table.grounding.lookup(name, object_type).attribute
        skills = sorted(n for n, s in port.skills.items() if attribute in s.senses)
        if skills:
            return name, skills
    return None, []


def _sense(
    port: PhasePort,
    symbol: str,
    percept: anchoring.Percept,
    predicate: str,
    sensing: str,
    log: ReadingLog,
) -> anchoring.Percept | Smelled | None:
    """Go near one candidate and sense ``predicate`` on it; its percept if it holds.

    Every reading goes to ``log``; a candidate sensed that did not show to hold
    is returned as :class:`Smelled` (None: it could not be sensed).

    It holds only when the readings decide so (:func:`sequential_verdict`: true
    readings ahead of false ones by :data:`READINGS`, unknown ones ignored, at
    most :data:`MAX_READINGS`): one reading of a noisy sensor is not evidence
    enough to ground a definite description (a noisy nose reads chocolate as
    coffee now and then). Readings that decide false, or never decide, leave the
    candidate unverified; the next is tried. The percept returned lies where
    the robot went to sense (:func:`_percept_at`), not where the candidate's
    anchor may have gone since: with its object missed in an image, Reacquire
    can take the look-alike beside it.
    """
    number = port.state.verification.sense()
    description = port.table.description(symbol)
    observed = description.predicates - {predicate}
    name = f"{symbol}-h{number}"
    port.describe_candidate(name, symbol, observed or description.predicates)
    port.resolver.bind(name, percept)
    atom = f"{predicate} {name}"
    sense = planner.SenseNode(
        f"{sensing} {name}", (atom,), (((True,), None), ((False,), None))
    )
    votes: list[bool | None] = []
    try:
        if "gonear" in port.skills:
            approach = planner.ActionNode(f"gonear {name}", None)
            port.check(approach)
            port.walk(approach)
        smelled_at = _xy(percept)
        port.check(sense)
        recorded = {sensing: recording(port.skills[sensing], log)}
        _read(port, symbol, atom, sense, votes, log, recorded)
    except (StepFailure, ResolutionError) as error:
        port.trace.emit("hypothesis", port.time, symbol=symbol, unverified=str(error))
        return None
    verdict = _decided(port, atom, votes, log)
    holds = verdict is True
    chosen = _percept_at(port, name, smelled_at) if holds else None
    if holds and chosen is None:
        port.trace.emit(
            "hypothesis",
            port.time,
            symbol=symbol,
            candidate=name,
            unverified="nothing seen where it was sensed",
        )
        holds = False
    port.state.observations[atom] = holds
    port.trace.emit("hypothesis", port.time, symbol=symbol, candidate=name, votes=votes)
    return chosen if holds else Smelled(name, smelled_at, verdict)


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
    while len(votes) < MAX_READINGS and _may_hold(votes):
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


def recording(skill: Skill, log: ReadingLog) -> Skill:
    """Return ``skill`` with every reading it takes also written to ``log``."""

    def run(ctx: SkillContext, call: SkillCall) -> SkillResult:
        result = skill.run(ctx, call)
        log.add(call.observes, result)
        return result

    return replace(skill, run=run)


def _may_hold(votes: Sequence[bool | None]) -> bool:
    """Return True if the readings left could still decide that the predicate holds.

    >>> _may_hold([False, False]), _may_hold([False, False, False, False, None])
    (True, False)
    """
    left = MAX_READINGS - len(votes)
    return votes.count(True) + left - votes.count(False) >= READINGS


def agreeing(skill: Skill, log: ReadingLog | None = None) -> Skill:
    """Return ``skill`` deciding only when :func:`sequential_verdict` decides.

    For the sensing steps of a disambiguation sub-plan: one reading of a noisy
    sensor is not evidence enough to single out the referent of a definite
    description (one smell picked the chocolate at noise x2), and neither is it
    enough to exclude a candidate (which singles out the other). The wrapped
    skill reads until one verdict leads the other by :data:`READINGS` readings,
    readings it cannot judge ignored, and the mean degree of the readings agrees
    (:func:`executor.comparison.mean_agrees`), at most :data:`MAX_READINGS`
    times; readings
    that never decide fail the step, naming them. So do readings that smell
    nothing there (clean air) outnumbering the others by :data:`READINGS`: the
    result then says so (``nothing``). Every reading goes to ``log``, if given.
    """

    def run(ctx: SkillContext, call: SkillCall) -> SkillResult:
        readings: list[Mapping[str, bool] | None] = []
        unmeasured = ""
        local = ReadingLog()
        while len(readings) < MAX_READINGS:
            result = skill.run(ctx, call)
            if result.moved or result.manipulated or result.replaced:
                return result  # not a reading that can be repeated in place
            for record in (local, log):
                if record is not None:
                    record.add(call.observes, result)
            if not result.success:
                unmeasured = result.message
            readings.append(dict(result.observations) if result.success else None)
            verdict = sequential_verdict(
                [None if r is None else tuple(sorted(r.items())) for r in readings]
            )
            if isinstance(verdict, tuple) and all(
                mean_agrees(local.degrees.get(a, []), v, band_of(ctx.table, a))
                for a, v in verdict
            ):
                return replace(result, observations=dict(verdict))
            if call.observes and all(local.vacant(a) for a in call.observes):
                return SkillResult(
                    False,
                    f"{call.name} {' '.join(call.args)}: nothing to sense there in "
                    f"{len(readings)} readings ({_seen_text(readings)})",
                    nothing=True,
                )
        why = f"; {unmeasured}" if unmeasured else ""
        return SkillResult(
            False,
            f"{call.name} {' '.join(call.args)}: no verdict ahead by {READINGS} "
            f"in {len(readings)} readings ({_seen_text(readings)}){why}",
        )

    return replace(skill, run=run)


def _seen_text(readings: Sequence[Mapping[str, bool] | None]) -> str:
    """Return readings as ``?, T, F`` (one letter per atom, ``?``: unknown).

    >>> _seen_text([None, {"coffee k0": True}, {"coffee k0": False}])
    '?, T, F'
    """
    return ", ".join(
        "?" if r is None else "/".join("T" if v else "F" for v in r.values())
        for r in readings
    )


def _search_only(
    port: PhasePort,
    symbol: str,
    anchor: anchoring.Anchor,
    missing: Sequence[str],
) -> anchoring.Anchor:
    """Ground on the only candidate a search finds, the predicates assumed.

    Several candidates are looked at again first
    (:func:`executor.transient.seen_again`): one that is not there in fresh
    images at its place was a spurious percept, not a second object, and does
    not make the description ambiguous.
    """
    assert anchor.percept is not None
    seen = [anchor.percept, *_others(port, symbol, [anchor.percept])]
    if len(seen) == 1:
        seen += _search(port, symbol, [_xy(anchor.percept)])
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


def _others(
    port: PhasePort, symbol: str, known: Sequence[anchoring.Percept]
) -> list[anchoring.Percept]:
    """Return the candidates in the current image other than ``known``, best first."""
    resolver = port.resolver
    category = resolver.category_of(symbol)
    percepts = resolver.unclaimed(symbol, resolver.acquire(category).percepts)
    held = anchoring.find_hypotheses(
        symbol,
        port.table.description(symbol),
        percepts,
        port.table.grounding,
        resolver.manager.find_params,
    )
    places = [_xy(p) for p in known]
    return [c.percept for c in held.candidates if not _seen(c.percept, places)]


def _search(
    port: PhasePort, symbol: str, tried: Sequence[np.ndarray], rounds: int = 1
) -> list[anchoring.Percept]:
    """Look again, then toward where the other objects of the class are expected.

    Up to ``rounds`` times, while a round finds nothing new and fewer places
    were seen than the world model has objects of the class (each image may
    miss an object).

    Returns:
        The new candidates (not where a tried one was), best first per image.
    """
    resolver = port.resolver
    category = resolver.category_of(symbol)
    port.trace.emit("hypothesis", port.time, symbol=symbol, search=True)
    found: list[anchoring.Percept] = []
    places = list(tried)
    targets = [None] + [
        xy
        for other, xy in sorted(resolver.expected.items())
        if other != symbol and port.table.types.get(other) == category
    ]
    for _ in range(rounds):
        for target in targets:
            if target is not None:
                resolver.turn_toward(target)
            resolver.acquire(category, fresh=True)
            for percept in _others(port, symbol, []):
                if not _seen(percept, places):
                    found.append(percept)
                    places.append(_xy(percept))
        if found or len(places) >= len(targets) - 1:
            break
    return found


def _percept_at(
    port: PhasePort, name: str, place: np.ndarray
) -> anchoring.Percept | None:
    """Return a percept of the object at ``place``: ``name``'s, or in fresh images.

    ``name``'s anchor may have gone onto another percept while the robot stood
    at the candidate (a look-alike taken while its own object was missed);
    what was sensed there is the object at ``place``, so that is looked for.
    """
    anchor = port.resolver.manager.anchors.get(name)
    if anchor is not None and anchor.percept is not None:
        if _seen(anchor.percept, [place]):
            return anchor.percept
    resolver = port.resolver
    return look_at(resolver, resolver.category_of(name), place)


def _xy(percept: anchoring.Percept) -> np.ndarray:
    position = percept.position()
    if position is None:
        return np.full(2, np.nan)
    return np.asarray(position[:2], dtype=float)


def _seen(percept: anchoring.Percept, places: Sequence[np.ndarray]) -> bool:
    """Return True if ``percept`` lies where one of ``places`` is (one object)."""
    return any(near(percept, p) for p in places)
