"""Run a disambiguation: the executor's side of :mod:`executor.verification.subproblem`.

When Find answers Ambiguous for a definite description, :func:`disambiguate`
anchors each candidate to a symbol of its own, states the contingent
sub-problem "get near the candidate for which the predicate holds", plans it and
walks the plan. Its sensing steps decide only on agreeing readings
(:func:`executor.verification.readings.agreeing`, the rule of partial-match
verification): one reading of a noisy nose can pick the chocolate. A candidate singled out by
elimination (every other one sensed false) is then sensed itself before the
symbol is anchored to it: the readings that excluded the others may share one
bias (the same nose, the same drift), and the ``oneof`` that turned them into
an inference is an assumption about the world. Sensed false too, no candidate
holds and the symbol cannot be anchored; not measurable, the predicate stays
*inferred* (so reported). Two or more candidates sensed true (a biased unit can
read the chocolate "coffee" as well as the coffee) contradict the ``oneof``: the
candidates are compared (:mod:`executor.verification.comparison`), and the symbol is anchored
only when one beats every other by the margin, *inferred by comparison*.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

import anchoring
from executor.core.outcome import StepFailure
from executor.core.phases import Found, PhasePort
from executor.plans import plan_text
from executor.resolution import IdentityLost, ResolutionError
from executor.verification.approach import (
    approach_and_sense,
    confirm,
    walk_agreeing,
)
from executor.verification.candidates import (
    candidate_ids,
    go_back,
    others_searched,
    release,
    seen_since_sensed,
    seen_where,
    sensed_again,
)
from executor.verification.comparison import (
    Comparison,
    ReadingLog,
    compare,
    decide_by_comparison,
    margin_of,
)
from executor.verification.resense import compare_again
from executor.verification.sensors import (
    Sensor,
    concrete_plan,
    distinct_sensors,
    sensors,
)
from executor.verification.smelled import sensed_object
from executor.verification.subproblem import SubProblem, identify_problem, witness

T = TypeVar("T")


def disambiguate(port: PhasePort, symbol: str, found: Found) -> Found:
    """Return the anchor of ``symbol`` once a sub-plan has told its candidates apart.

    A grounding phase: an anchor is left as it is; a symbol anchored so counts
    as verified.

    Raises:
        ResolutionError: If sub-planning is off, no skill senses what tells the
            candidates apart, or neither the readings nor their comparison
            single out one candidate (naming why).
    """
    if not isinstance(found, anchoring.Ambiguous):
        return found
    ambiguous = found
    port.trace.emit(
        "ambiguity",
        port.time,
        symbol=symbol,
        candidates=len(ambiguous.candidates),
        distinguishing=ambiguous.distinguishing,
    )
    if port.solver is None:
        raise ResolutionError(f"{symbol} is ambiguous and sub-planning is off")
    sub, sensing = _sub_problem(port, symbol, ambiguous)
    plan = concrete_plan(port.solver(sub.domain, sub.problem), sensing)
    port.trace.emit(
        "plan",
        port.time,
        purpose=f"disambiguate {symbol}",
        plan=plan_text(plan),
    )
    port.check(plan)
    log = ReadingLog()
    margin = margin_of(port.table, sub.predicate, port.table.types[symbol])
    try:
        walk_agreeing(port, plan, sensing, log)
    except StepFailure as error:
        # Its candidates' anchors stay (each claims its object's place), so
        # Find could not find the symbol again in this plan: the cause is kept
        # until a replan, which finds it anew.
        cause = f"{symbol}: not told apart: {error}"
        vacant = any(log.vacant(f"{sub.predicate} {c}") for c in sub.candidates)
        if margin is None and not vacant:
            port.state.verification.failed[symbol] = cause
            raise ResolutionError(cause) from None
        chosen = _kept(
            port,
            symbol,
            lambda: _settle(
                port, symbol, sub, ambiguous, sensing[0], log, margin, cause
            ),
        )
        percept = port.resolver.manager[chosen].percept
    else:
        # The percept the sub-plan chose by: sensing it again re-anchors it, and
        # a fresher position would only move the plan's next approach by
        # centimetres. A comparison's choice, and a candidate the sub-plan
        # singled out without sensing it (sensed after it, from where it
        # stands), take the latest one: the percept it was sensed on.
        walked = {c: port.resolver.manager[c].percept for c in sub.candidates}
        unsensed = {
            c
            for c in sub.candidates
            if port.state.observations.get(f"{sub.predicate} {c}") is None
        }
        chosen = _kept(
            port,
            symbol,
            lambda: _walked(port, symbol, sub, ambiguous, sensing[0], log, margin),
        )
        latest = (
            f"{sub.predicate} {symbol}" in port.state.verification.compared
            or chosen in unsensed
        )
        if latest or chosen not in walked:
            percept = port.resolver.manager[chosen].percept
        else:
            percept = walked[chosen]
    if percept is None:
        raise ResolutionError(f"{symbol}: the chosen candidate has no percept")
    percept = _kept(
        port,
        symbol,
        lambda: sensed_object(
            port, symbol, sub, ambiguous, (chosen, percept), sensing[0], log
        ),
    )
    port.trace.emit(
        "anchoring",
        port.time,
        operation="disambiguated",
        symbol=symbol,
        candidate=chosen,
    )
    port.resolver.places.pin(symbol, percept)
    anchor = port.resolver.bind(symbol, percept)
    port.state.observations[f"{sub.predicate} {symbol}"] = True
    port.state.verification.verified.add(symbol)
    return anchor


def _kept(port: PhasePort, symbol: str, decide: Callable[[], T]) -> T:
    """Return what ``decide`` chose; its failure is kept as the symbol's cause.

    Kept until a replan, which finds the symbol anew (its candidates claim no
    place then: which object each was may no longer be known). Not when the
    candidates are to be found anew (:class:`IdentityLost`): the replan tries
    again.
    """
    try:
        return decide()
    except IdentityLost:
        raise
    except ResolutionError as error:
        port.state.verification.failed[symbol] = str(error)
        raise


def _walked(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    ambiguous: anchoring.Ambiguous,
    sensing: Sensor,
    log: ReadingLog,
    margin: float | None,
) -> str:
    """Return the candidate a sub-plan walked to the end singled out.

    Singled out by the ``oneof`` (the others sensed false), not sensed, it is
    sensed itself, and sensed true it must be told apart from the others
    (:func:`_told_apart`; one that may have been moved since it was sensed is
    first looked for again where it was, :func:`seen_since_sensed`); smelling
    of nothing there, it is sensed once more after an approach to where the
    camera sees it now, and smelling of nothing again it is not shown to hold.
    Sensed false too, the candidates are compared (when the grounding has a
    margin), or the symbol cannot be anchored.

    Raises:
        ResolutionError: If none can be singled out.
    """
    chosen = witness(sub, port.state.observations)
    if chosen is None:
        raise ResolutionError(f"{symbol}: the observations did not single it out")
    atom = f"{sub.predicate} {chosen}"
    if port.state.observations.get(atom):
        return _unique(port, symbol, sub, ambiguous, chosen, sensing, log, margin)
    confirmed = confirm(port, atom, sensing, log)
    if confirmed is None and log.vacant(atom):
        # Clean air where the others' readings put the referent: the nose
        # stood off the cup (an estimate from far), or no cup is there. Only
        # sensed again from its place in a fresh image may it hold.
        if (
            seen_where(
                port, chosen, ambiguous, candidate_ids(sub, ambiguous)[chosen], {}
            )
            is None
        ):
            release(port, sub)
            raise IdentityLost(
                symbol,
                f"{symbol}: {chosen}, singled out by the others' readings, smelled "
                "of nothing there and is not seen there any more: the candidates "
                "are found anew",
            )
        confirmed = approach_and_sense(port, chosen, atom, sensing, log)
        if confirmed is None:
            raise ResolutionError(
                f"{symbol}: {chosen}, singled out by the others' readings, smelled "
                f"of nothing there twice: it is not shown to be {sub.predicate}"
            )
    if confirmed is None:
        port.state.verification.inferred.add(f"{sub.predicate} {symbol}")
        return chosen
    if confirmed:
        others = [c for c in sub.candidates if c != chosen]
        seen_since_sensed(port, symbol, sub, chosen, others, log)
        _told_apart(port, symbol, sub.predicate, chosen, others, sensing, log, margin)
        return chosen
    reason = (
        f"{symbol}: no candidate was sensed {sub.predicate}: every one of the "
        f"{len(sub.candidates)} read false ({sensing.skill})"
    )
    if sensed_again(port, sub.predicate, sub.candidates, sensing, log):
        return _settle(port, symbol, sub, ambiguous, sensing, log, margin, reason)
    if margin is None:
        raise ResolutionError(reason)
    return _settle(port, symbol, sub, ambiguous, sensing, log, margin, reason)


def _unique(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    ambiguous: anchoring.Ambiguous,
    chosen: str,
    sensing: Sensor,
    log: ReadingLog,
    margin: float | None,
) -> str:
    """Return the one candidate that holds: a definite description denotes one.

    Every candidate the sub-plan did not sense is sensed (verification's steps).
    One sensed true as well contradicts the ``oneof``: the candidates are then
    compared (when the grounding has a margin), and the one whose mean beats
    every other's is *inferred by comparison* (a biased unit can read the
    chocolate "coffee" as well as the coffee). One sensed false, or left
    undecided, must trail the chosen one's mean by the margin, else the two are
    not told apart (:func:`_told_apart`). One that smells of nothing while the
    camera still sees it there is sensed once more; smelling of nothing again,
    it is not ruled out, so the chosen one is not shown to be the only one.
    One that smells of nothing where the camera sees nothing either is taken
    for a spurious percept, and the chosen one's predicate is then *inferred*
    (unique only if that percept was spurious), never sensed. One read false
    before it was out of sight, and may have been moved, is looked for again
    where it was sensed (:func:`seen_since_sensed`).

    Raises:
        ResolutionError: If another candidate holds too and the comparison
            does not single one out, or one is not told apart.
        IdentityLost: If one that may have been moved is not seen where it
            was sensed (the candidates are found anew).
    """
    predicate = sub.predicate
    others = [c for c in sub.candidates if c != chosen]
    away = unseen = False
    seen: dict[str, str | None] = {}
    ids = candidate_ids(sub, ambiguous)
    for other in others:
        atom = f"{predicate} {other}"
        if port.state.observations.get(atom) is None and not log.readings(atom):
            approach_and_sense(port, other, atom, sensing, log)
            away = True
        if not log.vacant(atom):
            continue
        where = seen_where(port, other, ambiguous, ids[other], seen)
        if where is None:
            # Taken for a spurious percept: nothing smelled there, nothing seen
            # there. A cup the camera missed from here (placed far off from
            # afar) is not ruled out so: the chosen one is unique only if it
            # was spurious, which is inferred, not sensed.
            unseen = True
            continue
        approach_and_sense(port, other, atom, sensing, log)
        if port.state.observations.get(atom) is None:
            raise ResolutionError(
                f"{symbol}: {other}, which the camera still sees, smelled of "
                f"nothing twice: {chosen}, read {predicate}, is not shown to be "
                "the only one"
            )
    both = [o for o in others if port.state.observations.get(f"{predicate} {o}")]
    if both:
        port.state.verification.contradicted.add(f"{predicate} {symbol}")
        cause = (
            f"{symbol}: {chosen} and {both[0]} both read {predicate}, but a "
            "definite description denotes one: the readings contradict the oneof"
        )
        if sensed_again(port, predicate, [chosen, *both], sensing, log):
            chosen = _settle(port, symbol, sub, ambiguous, sensing, log, margin, cause)
        elif margin is None:
            raise ResolutionError(cause)
        else:
            left = [c for c in sub.candidates if not log.vacant(f"{predicate} {c}")]
            chosen = _by_comparison(
                port, symbol, predicate, left, sensing, log, margin, cause
            )
    else:
        seen_since_sensed(port, symbol, sub, chosen, others, log)
        _told_apart(port, symbol, predicate, chosen, others, sensing, log, margin)
        if unseen:
            chosen = others_searched(
                port, symbol, sub, ambiguous, chosen, sensing, log, margin
            )
            port.state.verification.inferred.add(f"{predicate} {symbol}")
    if away or both:
        go_back(port, chosen)
    return chosen


def _told_apart(
    port: PhasePort,
    symbol: str,
    predicate: str,
    chosen: str,
    others: Sequence[str],
    sensing: Sensor,
    log: ReadingLog,
    margin: float | None,
) -> None:
    """Check that the comparison puts ``chosen`` ahead of every other candidate.

    ``chosen`` was sensed to hold. Another one is ruled out only when its
    readings and ``chosen``'s, same nose, differ by the margin the
    grounding's training set for two different odours
    (:func:`executor.verification.comparison.compare`): a reading left
    undecided rules out nothing, and a unit with a bias of its own can read
    both cups alike, one a little above the verdict's threshold, the other a
    little below. When they are not told apart, both are smelled again, each
    after an approach to where the camera sees it now (the first approach may
    have stood off the cup, where the odour is faint), ``chosen`` last, and
    compared on every reading, round after round until the comparison puts
    ``chosen`` ahead or the rounds are spent
    (:func:`executor.verification.resense.compare_again`). One that smells of
    nothing there is
    left to the caller. Without a margin (a grounding that cannot be compared)
    the verdicts stand.

    Raises:
        ResolutionError: If one is not told from ``chosen``.
    """
    if margin is None:
        return
    mine = f"{predicate} {chosen}"
    for other in others:
        atom = f"{predicate} {other}"
        if port.state.observations.get(atom) is True or log.vacant(atom):
            continue
        result = _compared(chosen, other, mine, atom, log, margin)
        if result.chosen == chosen:
            continue
        result = compare_again(
            port, {other: atom, chosen: mine}, {}, sensing, log, margin, chosen
        )
        if result.chosen != chosen or not port.state.observations.get(mine):
            raise ResolutionError(
                f"{symbol}: {other} is not told from {chosen}, sensed "
                f"{predicate}, smelled again from close by ({result.text()})"
            )


def _compared(
    chosen: str, other: str, mine: str, atom: str, log: ReadingLog, margin: float
) -> Comparison:
    """Return the comparison of two candidates' readings (atoms ``mine``, ``atom``)."""
    degrees = {chosen: log.degrees.get(mine, []), other: log.degrees.get(atom, [])}
    return compare(degrees, margin)


def _settle(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    ambiguous: anchoring.Ambiguous,
    sensing: Sensor,
    log: ReadingLog,
    margin: float | None,
    cause: str,
) -> str:
    """Return the candidate every candidate's readings single out, compared if need be.

    Candidates whose readings smell nothing there are pruned (no object there)
    when the camera no longer sees them; one it still sees is smelled once
    more from there, and clean air again fails the identification (it is not
    ruled out).
    Every other one not yet smelled is smelled. Then: one sensed true is the
    referent once told apart from the others (:func:`_told_apart`; two or more
    sensed true contradict the ``oneof`` and are compared, below); one left
    open with every other
    sensed false, none pruned, is singled out by elimination (*inferred*);
    otherwise the one whose mean log-odds beats every other's by the margin is
    *inferred by comparison*.

    Raises:
        ResolutionError: If no candidate can be singled out, naming ``cause``
            and what the comparison found.
    """
    predicate = sub.predicate
    seen: dict[str, str | None] = {}
    left = _pruned(port, symbol, sub, ambiguous, log, seen)
    for candidate in left:
        atom = f"{predicate} {candidate}"
        if not log.readings(atom) and port.state.observations.get(atom) is None:
            approach_and_sense(port, candidate, atom, sensing, log)
    left = _pruned(port, symbol, sub, ambiguous, log, seen)
    for candidate in left:
        atom = f"{predicate} {candidate}"
        if log.vacant(atom) and port.state.observations.get(atom) is None:
            # Clean air where the camera still sees it: once more from there.
            approach_and_sense(port, candidate, atom, sensing, log)
            if port.state.observations.get(atom) is None:
                raise ResolutionError(
                    f"{cause}; {candidate}, which the camera still sees, smelled "
                    "of nothing twice: it is not ruled out"
                )
    values = {c: port.state.observations.get(f"{predicate} {c}") for c in left}
    true = [c for c, v in values.items() if v is True]
    if len(true) > 1:
        cause = (
            f"{symbol}: {len(true)} candidates read {predicate}, but a definite "
            "description denotes one: the readings contradict the oneof"
        )
        if margin is None:
            raise ResolutionError(cause)
        return _by_comparison(
            port, symbol, predicate, left, sensing, log, margin, cause
        )
    if true:
        others = [c for c in left if c != true[0]]
        _told_apart(port, symbol, predicate, true[0], others, sensing, log, margin)
        if len(left) < len(sub.candidates):
            # Unique only if the pruned ones were spurious percepts: inferred.
            chosen = others_searched(
                port, symbol, sub, ambiguous, true[0], sensing, log, margin
            )
            port.state.verification.inferred.add(f"{predicate} {symbol}")
            return chosen
        return true[0]
    open_ = [c for c, v in values.items() if v is None]
    others_false = len(left) - 1 == sum(v is False for v in values.values())
    if len(open_) == 1 and others_false and len(left) == len(sub.candidates):
        # By the oneof, as a sub-plan would; not after a pruning: a candidate
        # with nothing there says the candidates came from a faulty image.
        port.state.verification.inferred.add(f"{predicate} {symbol}")
        return open_[0]
    if not left:
        raise ResolutionError(f"{cause}; nothing to sense at any candidate")
    if margin is None or len(left) < 2:
        raise ResolutionError(cause)
    return _by_comparison(port, symbol, predicate, left, sensing, log, margin, cause)


def _by_comparison(
    port: PhasePort,
    symbol: str,
    predicate: str,
    candidates: list[str],
    sensing: Sensor,
    log: ReadingLog,
    margin: float,
    cause: str,
) -> str:
    """Return the candidate whose mean beats every other's by ``margin`` (inferred).

    While no mean does, every candidate is smelled again, each after an
    approach to where its anchor places it now, round after round until one
    does or the rounds are spent
    (:func:`executor.verification.resense.compare_again`).

    Raises:
        ResolutionError: If there are fewer than two to compare or none beats
            the others by the margin, naming ``cause`` and what was found.
    """
    if len(candidates) < 2:
        raise ResolutionError(cause)
    atoms = {c: f"{predicate} {c}" for c in candidates}
    compare_again(port, atoms, {}, sensing, log, margin)
    degrees = {c: log.degrees.get(a, []) for c, a in atoms.items()}
    chosen = decide_by_comparison(port, symbol, predicate, degrees, margin, cause)
    port.state.verification.inferred.add(f"{predicate} {symbol}")
    return chosen


def _pruned(
    port: PhasePort,
    symbol: str,
    sub: SubProblem,
    ambiguous: anchoring.Ambiguous,
    log: ReadingLog,
    seen: dict[str, str | None],
) -> list[str]:
    """Return the candidates left once those smelling of nothing are pruned.

    A candidate whose readings smell of nothing is pruned only when the camera
    no longer sees an object at its place, where it was found or where its
    latest estimate puts it (:func:`seen_where`; ``seen`` keeps what was looked
    at): clean air where the camera sees a cup is a reading that failed, not a
    cup that is not there.
    """
    floor = min(c.match.possibility for c in ambiguous.candidates)
    held = anchoring.Hypotheses.of(
        symbol,
        port.table.description(symbol),
        [(c.percept, c.match) for c in ambiguous.candidates],
        min_degree=max(floor, 1e-9),
    )
    ids = (c.percept.id for c in ambiguous.candidates)
    names = dict(zip(ids, sub.candidates, strict=True))
    attribute = port.table.grounding.lookup(
        sub.predicate, port.table.types[symbol]
    ).attribute
    vacant = [
        anchoring.Vacant(pid, attribute)
        for pid, name in names.items()
        if log.vacant(f"{sub.predicate} {name}")
        and seen_where(port, name, ambiguous, pid, seen) is None
    ]
    if vacant:
        port.trace.emit(
            "hypothesis",
            port.time,
            symbol=symbol,
            pruned=sorted(names[v.percept_id] for v in vacant),
            why=f"nothing to sense there ({attribute})",
        )
    kept = set(held.updated(*vacant).ids)
    return [name for pid, name in names.items() if pid in kept]


def _sub_problem(
    port: PhasePort, symbol: str, ambiguous: anchoring.Ambiguous
) -> tuple[SubProblem, list[Sensor]]:
    """Anchor the candidates to symbols of their own; the sub-problem and its sensors.

    The sub-problem's sensing actions are named as the sensors' actions are
    (the problem's own, or a skill's), one parameter each: the candidate.

    Raises:
        ResolutionError: If no registered skill senses a distinguishing predicate.
    """
    object_type = port.table.types[symbol]
    predicate, found = None, []
    for name in sorted(ambiguous.distinguishing):
        found = distinct_sensors(sensors(port, name, object_type))
        if found:
            predicate = name
            break
    if predicate is None:
        raise ResolutionError(
            f"{symbol} is ambiguous ({len(ambiguous.candidates)} candidates) and "
            f"no registered skill senses {sorted(ambiguous.distinguishing)}"
        )
    number = port.state.subproblem()
    description = port.table.description(symbol)
    observed = description.predicates - {predicate}
    candidates = []
    for i, candidate in enumerate(ambiguous.candidates):
        name = f"{symbol}-k{number}-{i}"
        port.describe_candidate(name, symbol, observed or description.predicates)
        port.resolver.bind(name, candidate.percept)
        candidates.append(name)
    move = "gonear" if "gonear" in port.skills else None
    names = [s.name for s in found]
    return identify_problem(predicate, candidates, names, move), found
