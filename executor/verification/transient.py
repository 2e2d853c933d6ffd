"""Candidates seen again: a spurious percept is not a second object.

A detector's false positive (a spurious percept of the requested class, with
plausible attributes) is not there in a fresh image at its place; an object is,
unless missed in that image too. So before a definite description is declared
ambiguous between candidates that nothing can tell apart (no registered skill
senses what differs, or nothing differs), or between more candidates than the
world model has objects of that class, each candidate is looked at again at its
place (:meth:`~executor.resolution.resolver.Resolver.look_at`, the robot turned
toward it): those not
seen again are ruled out, and a single one left is the referent.

These looks happen only where the candidates cannot all be objects, or the run
would otherwise fail on the ambiguity, so a run without false positives takes
none of them. They are verification's
images, counted apart from the MV operations (``Verification.acquisitions``) and
among them as ``Verification.looks``; the candidates ruled out as
``Verification.transient``.
"""

from __future__ import annotations

from collections.abc import Sequence

import anchoring
from executor.core.phases import Found, PhasePort
from executor.resolution import ResolutionError
from executor.resolution.places import planar


def seen_again(
    port: PhasePort, symbol: str, candidates: Sequence[anchoring.Percept]
) -> list[tuple[int, anchoring.Percept]]:
    """Return (index, fresh percept) of every candidate seen again at its place.

    Each candidate gets up to :data:`executor.resolution.places.LOOKS` fresh images, the
    robot turned toward it first (a search may have found it at another
    heading). The images are counted in ``Verification.looks`` (the caller counts
    them among verification's acquisitions), the candidates not seen again in
    ``Verification.transient``.
    """
    resolver, verifier = port.resolver, port.state.verification
    category = resolver.category_of(symbol)
    before = resolver.images
    kept = []
    try:
        for i, candidate in enumerate(candidates):
            place = planar(candidate)
            if place is None:
                kept.append((i, candidate))  # no place to look at: not ruled out
                continue
            resolver.turn_toward(place)
            again = resolver.look_at(category, place)
            if again is None:
                verifier.rule_out()
                port.trace.emit(
                    "hypothesis",
                    port.time,
                    symbol=symbol,
                    transient=(round(float(place[0]), 3), round(float(place[1]), 3)),
                )
            else:
                kept.append((i, again))
    finally:
        verifier.spent(looks=resolver.images - before)
    return kept


def unsensable(port: PhasePort, symbol: str, predicates: frozenset[str]) -> bool:
    """Return True if no registered skill senses any of ``predicates``."""
    object_type = port.table.types[symbol]
    for name in predicates:
        attribute = port.table.grounding.lookup(name, object_type).attribute
        if any(attribute in skill.senses for skill in port.skills.values()):
            return False
    return True


def expected_objects(port: PhasePort, symbol: str) -> int:
    """Return how many objects of ``symbol``'s class the world model places (>= 1).

    The symbols of that class with an expected position: the coffee world's
    two cups. More candidates than that cannot all be objects.
    """
    category = port.table.types[symbol]
    return max(
        1,
        sum(
            port.table.types.get(other) == category for other in port.resolver.expected
        ),
    )


def rule_out(port: PhasePort, symbol: str, found: Found) -> Found:
    """Rule out the transient candidates of an ambiguity sensing cannot resolve.

    A grounding phase: an anchor is left as it is.

    The candidates are looked at again when no registered skill senses what
    differs between them, or when they outnumber the objects of the class the
    world model expects (:func:`expected_objects`). Otherwise the ambiguity is
    returned as it is: the disambiguation senses its candidates, as without
    false positives. One candidate left is anchored (to its fresh percept),
    several are still ambiguous (only those).

    Raises:
        ResolutionError: If none of the candidates is seen again.
    """
    if not isinstance(found, anchoring.Ambiguous):
        return found
    ambiguous = found
    if not unsensable(port, symbol, ambiguous.distinguishing) and len(
        ambiguous.candidates
    ) <= expected_objects(port, symbol):
        return ambiguous
    percepts = [c.percept for c in ambiguous.candidates]
    before = port.resolver.images
    try:
        kept = seen_again(port, symbol, percepts)
    finally:
        port.state.verification.spent(acquisitions=port.resolver.images - before)
    if not kept:
        raise ResolutionError(
            f"{symbol}: none of its {len(percepts)} candidates was seen again at "
            "its place in fresh images (spurious percepts)"
        )
    if len(kept) == 1:
        return port.resolver.bind(symbol, kept[0][1])
    if len(kept) == len(percepts):
        return ambiguous
    return anchoring.Ambiguous(
        symbol,
        tuple(ambiguous.candidates[i] for i, _ in kept),
        ambiguous.distinguishing,
    )
