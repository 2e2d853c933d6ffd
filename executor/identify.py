"""Run a disambiguation: the executor's side of :mod:`executor.disambiguate`.

When Find answers Ambiguous for a definite description, :func:`disambiguate`
anchors each candidate to a symbol of its own, states the contingent
sub-problem "get near the candidate for which the predicate holds", plans it and
walks the plan. Its sensing steps decide only on agreeing readings
(:func:`executor.verify.agreeing`, the rule of partial-match verification): one
reading of a noisy nose once picked the chocolate. A candidate singled out by
elimination (every other one sensed false) is then sensed itself before the
symbol is anchored to it: the readings that excluded the others may share one
bias (the same nose, the same drift), and the ``oneof`` that turned them into
an inference is an assumption about the world. Sensed false too, no candidate
holds and the symbol cannot be anchored; not measurable, the predicate stays
*inferred* (so reported).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import anchoring
import planner
from executor.disambiguate import SubProblem, identify_problem, witness
from executor.plans import plan_text
from executor.resolve import ResolutionError
from executor.verify import agreeing

if TYPE_CHECKING:
    from executor.execute import Executor


def disambiguate(
    executor: Executor, symbol: str, ambiguous: anchoring.Ambiguous
) -> anchoring.Anchor:
    """Return the anchor of ``symbol`` once a sub-plan has told its candidates apart.

    Raises:
        ResolutionError: If sub-planning is off, no skill senses what tells the
            candidates apart, a step of the sub-plan fails (readings that never
            agree) or the observations single out none of them.
    """
    executor.trace.emit(
        "ambiguity",
        executor.world.time,
        symbol=symbol,
        candidates=len(ambiguous.candidates),
        distinguishing=ambiguous.distinguishing,
    )
    if executor.solver is None:
        raise ResolutionError(f"{symbol} is ambiguous and sub-planning is off")
    sub, sensing = _sub_problem(executor, symbol, ambiguous)
    plan = executor.solver(sub.domain, sub.problem)
    executor.trace.emit(
        "plan",
        executor.world.time,
        purpose=f"disambiguate {symbol}",
        plan=plan_text(plan),
    )
    executor.check(plan)
    from executor.execute import StepFailure

    try:
        _walk_agreeing(executor, plan, sensing)
    except StepFailure as error:
        # Its candidates' anchors stay (each claims its object's place), so a
        # replan could not find the symbol again: the cause is kept instead.
        executor.verifier.failed[symbol] = f"{symbol}: not told apart: {error}"
        raise ResolutionError(executor.verifier.failed[symbol]) from None
    chosen = witness(sub, executor.observations)
    if chosen is None:
        raise ResolutionError(f"{symbol}: the observations did not single it out")
    atom = f"{sub.predicate} {chosen}"
    # The percept the sub-plan chose by: sensing it again re-anchors it, and a
    # fresher position would only move the plan's next approach by centimetres.
    percept = executor.resolver.manager[chosen].percept
    if not executor.observations.get(atom):
        # Singled out by the oneof (the others sensed false), not sensed: sense it.
        if _confirm(executor, atom, sensing[0]) is False:
            reason = (
                f"{symbol}: no candidate is {sub.predicate}: every one of the "
                f"{len(sub.candidates)} was sensed false ({sensing[0]})"
            )
            executor.verifier.failed[symbol] = reason
            raise ResolutionError(reason)
        if not executor.observations.get(atom):
            executor.verifier.inferred.add(f"{sub.predicate} {symbol}")
    executor.observations[f"{sub.predicate} {symbol}"] = True
    if percept is None:
        raise ResolutionError(f"{symbol}: the chosen candidate has no percept")
    executor.trace.emit(
        "anchoring",
        executor.world.time,
        operation="disambiguated",
        symbol=symbol,
        candidate=chosen,
    )
    executor.resolver.places.pin(symbol, percept)
    return executor.resolver.bind(symbol, percept)


def _sub_problem(
    executor: Executor, symbol: str, ambiguous: anchoring.Ambiguous
) -> tuple[SubProblem, list[str]]:
    """Anchor the candidates to symbols of their own; the sub-problem and its sensors.

    Raises:
        ResolutionError: If no registered skill senses a distinguishing predicate.
    """
    object_type = executor.table.types[symbol]
    predicate, sensing = None, []
    for name in sorted(ambiguous.distinguishing):
        attribute = executor.table.grounding.lookup(name, object_type).attribute
        sensing = sorted(n for n, s in executor.skills.items() if attribute in s.senses)
        if sensing:
            predicate = name
            break
    if predicate is None:
        raise ResolutionError(
            f"{symbol} is ambiguous ({len(ambiguous.candidates)} candidates) and "
            f"no registered skill senses {sorted(ambiguous.distinguishing)}"
        )
    executor.subproblems += 1
    description = executor.table.description(symbol)
    observed = description.predicates - {predicate}
    candidates = []
    for i, candidate in enumerate(ambiguous.candidates):
        name = f"{symbol}-k{executor.subproblems}-{i}"
        executor.describe_candidate(name, symbol, observed or description.predicates)
        executor.resolver.bind(name, candidate.percept)
        candidates.append(name)
    move = "gonear" if "gonear" in executor.skills else None
    return identify_problem(predicate, candidates, sensing, move), sensing


def _walk_agreeing(
    executor: Executor, plan: planner.Plan, sensing: list[str]
) -> None:
    """Walk ``plan`` with its sensing skills deciding on agreeing readings only."""
    skills = executor.skills
    executor.skills = {**skills, **{n: agreeing(skills[n]) for n in sensing}}
    try:
        executor.walk(plan)
    finally:
        executor.skills = skills


def _confirm(executor: Executor, atom: str, sensing: str) -> bool | None:
    """Sense ``atom`` on its candidate, from where it is; None if it cannot be measured.

    Its steps are verification's, counted apart from the plan's.
    """
    from executor.execute import StepFailure

    _, candidate = atom.split(" ", 1)
    sense = planner.SenseNode(
        f"{sensing} {candidate}", (atom,), (((True,), None), ((False,), None))
    )
    # The sub-plan's goal left the robot near the candidate: it senses from
    # there (another approach would move the robot, and the plan's own later
    # steps with it).
    plan: planner.Node = sense
    steps, images = executor.steps, executor.resolver.images
    executor.verifier.sensed += 1
    try:
        executor.check(plan)
        _walk_agreeing(executor, plan, [sensing])
    except (StepFailure, ResolutionError) as error:
        executor.trace.emit(
            "hypothesis", executor.world.time, candidate=candidate, unverified=str(error)
        )
        return None
    finally:
        executor.verifier.steps += executor.steps - steps
        executor.verifier.acquisitions += executor.resolver.images - images
    value = executor.observations.get(atom)
    executor.trace.emit(
        "hypothesis", executor.world.time, candidate=candidate, confirmed=value
    )
    return value
