"""A partial match is a hypothesis: verify it before the symbol is grounded.

Find grounds a definite description on its best candidate even when a predicate
of the description is unobserved on it (necessity < possibility: "coffee" before
smelling). Seed 001, Sec. 5.2: such a match is only partial. One visible cup of
two is not "the cup of coffee" until smelled. :func:`verify_partial` is what the
executor does with it, the first time the symbol is anchored (so before any action
on it):

* If a registered skill senses the missing predicate's attribute (the nose:
  smell), the candidates are sensed one by one, best first (go near the
  candidate, sense it :data:`READINGS` times). The first one that every reading
  says satisfies the predicate is the anchor; any other is excluded. When every
  candidate in view was excluded, the robot searches for more.
* Otherwise it searches for further candidates: it looks again, then turns toward
  where the other objects of the class are expected. A single candidate left is
  grounded with the predicate *assumed* (reported as such); several are ambiguous.

Searching never asserts anything: it adds candidates. When neither sensing nor
searching finds one that holds, the symbol cannot be anchored, and the run fails
honestly with that cause. The head-camera images taken while verifying are counted
apart (``Verifier.acquisitions``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

import anchoring
import planner
from executor.places import LOOKS, look_at, near
from executor.resolve import ResolutionError
from executor.skills import Skill, SkillCall, SkillContext, SkillResult
from executor.transient import seen_again

if TYPE_CHECKING:
    from executor.execute import Executor

#: Readings in a row that must all say that a candidate satisfies the predicate.
READINGS = 3

#: Readings a disambiguation's sensing step may take to find :data:`READINGS`
#: agreeing ones in a row before it gives up.
MAX_READINGS = 3 * READINGS


@dataclass(slots=True)
class Verifier:
    """What verification learned in one run (the executor holds one).

    Attributes:
        verified: Symbols whose partial match was verified (or searched).
        assumed: Atoms a symbol was grounded with, unobserved (no sensor for them).
        inferred: Atoms of a symbol singled out by elimination (a disambiguation
            whose chosen candidate was not itself sensed).
        failed: Symbol -> why it could not be verified or disambiguated (not
            tried again on a replan).
        acquisitions: Head-camera images taken to verify (counted apart).
        sensed: Candidates sensed to verify partial matches.
        steps: Plan steps run to verify (counted apart from the plan's).
        looks: Of ``acquisitions``, the fresh images taken to see candidates
            again at their places before declaring a description ambiguous.
        transient: Candidates ruled out so (not seen again: spurious percepts).
    """

    verified: set[str] = field(default_factory=set)
    assumed: set[str] = field(default_factory=set)
    inferred: set[str] = field(default_factory=set)
    failed: dict[str, str] = field(default_factory=dict)
    acquisitions: int = 0
    sensed: int = 0
    steps: int = 0
    looks: int = 0
    transient: int = 0


def needs_verification(
    executor: Executor, symbol: str, anchor: anchoring.Anchor
) -> bool:
    """Return True if ``anchor`` is a partial match of a definite description."""
    if symbol in executor.verifier.verified:
        return False
    description = executor.table.description(symbol)
    return description.definite and bool(anchoring.missing_predicates(anchor))


def verify_partial(
    executor: Executor, symbol: str, anchor: anchoring.Anchor
) -> anchoring.Anchor:
    """Return the anchor of ``symbol`` once its partial match is verified.

    Raises:
        ResolutionError: If no candidate can be shown to satisfy the description.
    """
    verifier = executor.verifier
    if symbol in verifier.failed:
        raise ResolutionError(verifier.failed[symbol])
    before, steps = executor.resolver.images, executor.steps
    try:
        result = _verify(executor, symbol, anchor)
    except ResolutionError as error:
        verifier.failed[symbol] = str(error)
        raise
    finally:
        verifier.acquisitions += executor.resolver.images - before
        verifier.steps += executor.steps - steps
    verifier.verified.add(symbol)
    return result


def _verify(
    executor: Executor, symbol: str, anchor: anchoring.Anchor
) -> anchoring.Anchor:
    missing = sorted(anchoring.missing_predicates(anchor))
    object_type = executor.table.types[symbol]
    predicate, sensing = _sensable(executor, missing, object_type)
    executor.trace.emit(
        "hypothesis",
        executor.world.time,
        symbol=symbol,
        missing=missing,
        sensing=sensing,
    )
    if anchor.percept is None:
        raise ResolutionError(f"{symbol}: a partial match without a percept")
    if predicate is None:
        return _search_only(executor, symbol, anchor, missing)
    tried: list[np.ndarray] = []
    candidates = [anchor.percept, *_others(executor, symbol, [anchor.percept])]
    searched = False
    while True:
        for percept in candidates:
            if _seen(percept, tried):
                continue
            tried.append(_xy(percept))
            chosen = _sense(executor, symbol, percept, predicate, sensing[0])
            if chosen is not None:
                executor.observations[f"{predicate} {symbol}"] = True
                executor.resolver.places.pin(symbol, chosen)
                return executor.resolver.bind(symbol, chosen)
        if searched:
            raise ResolutionError(
                f"{symbol}: none of the {len(tried)} candidate(s) found is "
                f"{predicate} (sensed by {sensing[0]})"
            )
        candidates = _search(executor, symbol, tried)
        searched = True


def _sensable(
    executor: Executor, missing: Sequence[str], object_type: str
) -> tuple[str | None, list[str]]:
    """Return the first missing predicate a registered skill senses, and those skills."""
    for name in missing:
        attribute = executor.table.grounding.lookup(name, object_type).attribute
        skills = sorted(n for n, s in executor.skills.items() if attribute in s.senses)
        if skills:
            return name, skills
    return None, []


def _sense(
    executor: Executor,
    symbol: str,
    percept: anchoring.Percept,
    predicate: str,
    sensing: str,
) -> anchoring.Percept | None:
    """Go near one candidate and sense ``predicate`` on it; its percept if it holds.

    It holds only when :data:`READINGS` readings in a row all say so: one
    reading of a noisy sensor is not evidence enough to ground a definite
    description (a noisy nose reads chocolate as coffee now and then). A reading
    the skill could not measure (the nose's unknown) or a disagreement leaves the
    candidate unverified; the next is tried. The percept returned lies where
    the robot went to sense (:func:`_percept_at`), not where the candidate's
    anchor may have gone since: with its object missed in an image, Reacquire
    can take the look-alike beside it.
    """
    from executor.execute import StepFailure

    executor.verifier.sensed += 1
    description = executor.table.description(symbol)
    observed = description.predicates - {predicate}
    name = f"{symbol}-h{executor.verifier.sensed}"
    executor.describe_candidate(name, symbol, observed or description.predicates)
    executor.resolver.bind(name, percept)
    atom = f"{predicate} {name}"
    sense = planner.SenseNode(
        f"{sensing} {name}", (atom,), (((True,), None), ((False,), None))
    )
    votes: list[bool | None] = []
    try:
        if "gonear" in executor.skills:
            approach = planner.ActionNode(f"gonear {name}", None)
            executor.check(approach)
            executor.walk(approach)
        smelled_at = _xy(percept)
        executor.check(sense)
        for _ in range(READINGS):
            executor.observations.pop(atom, None)
            try:
                executor.walk(sense)
            except StepFailure as error:
                executor.trace.emit(
                    "hypothesis",
                    executor.world.time,
                    symbol=symbol,
                    unmeasured=str(error),
                )
            votes.append(executor.observations.get(atom))
            if votes[-1] is not True:
                break
    except (StepFailure, ResolutionError) as error:
        executor.trace.emit(
            "hypothesis", executor.world.time, symbol=symbol, unverified=str(error)
        )
        return None
    holds = len(votes) == READINGS and all(v is True for v in votes)
    chosen = _percept_at(executor, name, smelled_at) if holds else None
    if holds and chosen is None:
        executor.trace.emit(
            "hypothesis",
            executor.world.time,
            symbol=symbol,
            candidate=name,
            unverified="nothing seen where it was sensed",
        )
        holds = False
    executor.observations[atom] = holds
    executor.trace.emit(
        "hypothesis", executor.world.time, symbol=symbol, candidate=name, votes=votes
    )
    return chosen


def agreeing(skill: Skill) -> Skill:
    """Return ``skill`` deciding only on :data:`READINGS` agreeing readings in a row.

    For the sensing steps of a disambiguation sub-plan: one reading of a noisy
    sensor is not evidence enough to single out the referent of a definite
    description (one smell picked the chocolate at noise x2), and neither is it
    enough to exclude a candidate (which singles out the other). The wrapped
    skill reads until the last :data:`READINGS` readings agree, at most
    :data:`MAX_READINGS` times; readings that never settle, or one the sensor
    cannot measure, fail the step, naming the readings.
    """

    def run(ctx: SkillContext, call: SkillCall) -> SkillResult:
        readings: list[Mapping[str, bool] | None] = []
        unmeasured = ""
        while len(readings) < MAX_READINGS:
            result = skill.run(ctx, call)
            if result.moved or result.manipulated or result.replaced:
                return result  # not a reading that can be repeated in place
            if not result.success:
                unmeasured = result.message  # no value: the run of agreement breaks
            readings.append(dict(result.observations) if result.success else None)
            last = readings[-READINGS:]
            first = last[0]
            if len(last) == READINGS and first is not None and all(
                r == first for r in last
            ):
                return replace(result, observations=first)
        seen = ", ".join(
            "?" if r is None else "/".join("T" if v else "F" for v in r.values())
            for r in readings
        )
        why = f"; {unmeasured}" if unmeasured else ""
        return SkillResult(
            False,
            f"{call.name} {' '.join(call.args)}: no {READINGS} agreeing readings "
            f"in {len(readings)} ({seen}){why}",
        )

    return replace(skill, run=run)


def _search_only(
    executor: Executor,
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
    seen = [anchor.percept, *_others(executor, symbol, [anchor.percept])]
    if len(seen) == 1:
        seen += _search(executor, symbol, [_xy(anchor.percept)])
    if len(seen) == 1:
        executor.verifier.assumed.update(f"{p} {symbol}" for p in missing)
        return executor.resolver.bind(symbol, anchor.percept)
    kept = [again for _, again in seen_again(executor, symbol, seen)]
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
    executor.verifier.assumed.update(f"{p} {symbol}" for p in missing)
    return executor.resolver.bind(symbol, kept[0])


def _others(
    executor: Executor, symbol: str, known: Sequence[anchoring.Percept]
) -> list[anchoring.Percept]:
    """Return the candidates in the current image other than ``known``, best first."""
    resolver = executor.resolver
    category = resolver.category_of(symbol)
    percepts = resolver.unclaimed(symbol, resolver.acquire(category).percepts)
    held = anchoring.find_hypotheses(
        symbol,
        executor.table.description(symbol),
        percepts,
        executor.table.grounding,
        resolver.manager.find_params,
    )
    places = [_xy(p) for p in known]
    return [c.percept for c in held.candidates if not _seen(c.percept, places)]


def _search(
    executor: Executor, symbol: str, tried: Sequence[np.ndarray]
) -> list[anchoring.Percept]:
    """Look again, then toward where the other objects of the class are expected.

    Returns:
        The new candidates (not where a tried one was), best first per image.
    """
    resolver = executor.resolver
    category = resolver.category_of(symbol)
    executor.trace.emit("hypothesis", executor.world.time, symbol=symbol, search=True)
    found: list[anchoring.Percept] = []
    places = list(tried)
    resolver.acquire(category, fresh=True)
    targets = [None] + [
        xy
        for other, xy in sorted(resolver.expected.items())
        if other != symbol and executor.table.types.get(other) == category
    ]
    for target in targets:
        if target is not None:
            resolver.turn_toward(target)
            resolver.acquire(category, fresh=True)
        for percept in _others(executor, symbol, []):
            if not _seen(percept, places):
                found.append(percept)
                places.append(_xy(percept))
    return found


def _percept_at(
    executor: Executor, name: str, place: np.ndarray
) -> anchoring.Percept | None:
    """Return a percept of the object at ``place``: ``name``'s, or in fresh images.

    ``name``'s anchor may have gone onto another percept while the robot stood
    at the candidate (a look-alike taken while its own object was missed);
    what was sensed there is the object at ``place``, so that is looked for.
    """
    anchor = executor.resolver.manager.anchors.get(name)
    if anchor is not None and anchor.percept is not None:
        if _seen(anchor.percept, [place]):
            return anchor.percept
    resolver = executor.resolver
    return look_at(resolver, resolver.category_of(name), place)


def _xy(percept: anchoring.Percept) -> np.ndarray:
    position = percept.position()
    if position is None:
        return np.full(2, np.nan)
    return np.asarray(position[:2], dtype=float)


def _seen(percept: anchoring.Percept, places: Sequence[np.ndarray]) -> bool:
    """Return True if ``percept`` lies where one of ``places`` is (one object)."""
    return any(near(percept, p) for p in places)
