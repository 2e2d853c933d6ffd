"""Candidates the comparison does not tell apart, sensed again until it does.

The comparison of candidates' mean log-odds
(:func:`executor.verification.comparison.compare`) decides nothing while no
mean beats the others' by the grounding's margin: a unit with a bias of its
own reads both cups alike, or an approach stood off a cup, where the odour is
faint and most readings measure nothing. The margin was set on means of the
readings of one placement of the nose each; means of more readings of the
same two objects spread less, so two objects of one odour exceed the margin
no more often, and two of different odours stand further apart.
:func:`compare_again` senses the candidates once more, each after an approach
to where its anchor places it now, and compares every reading, round after
round, until the comparison decides or :data:`COMPARE_ROUNDS` rounds are
spent: the readings' own number is the budget, never a smaller margin.

Readings are evidence of a candidate only where its anchor places it: a
candidate whose anchor no longer lies where it was sensed (it went onto a
look-alike), when the caller says where that was, is not sensed again, and
readings taken away from where the anchor placed it (the nose stood by
another object) are dropped. Either ends the rounds, as does a round that adds
no evidence.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from executor.core.phases import PhasePort
from executor.resolution.places import SAME_PLACE, near
from executor.verification.approach import approach_and_sense
from executor.verification.comparison import Comparison, ReadingLog, compare
from executor.verification.sensors import Sensor

#: Rounds of sensing every candidate compared once more, at most, while the
#: comparison of their readings decides nothing.
COMPARE_ROUNDS = 3


def compare_again(
    port: PhasePort,
    atoms: Mapping[str, str],
    places: Mapping[str, np.ndarray | None],
    sensing: Sensor,
    log: ReadingLog,
    margin: float,
    wanted: str | None = None,
    rounds: int = COMPARE_ROUNDS,
) -> Comparison:
    """Return the comparison of the candidates' readings, sensed again while undecided.

    Args:
        port: The phase's port to the world.
        atoms: Candidate -> the atom sensed on it, in the order they are
            sensed in a round (the robot ends near the last one).
        places: Candidate -> where it was sensed (planar, believed world
            frame): it is sensed again only while its anchor lies there. None,
            or none given: wherever its anchor places it when it is sensed.
        sensing: The sensor that reads the atoms.
        log: Every reading taken so far; the new ones are added.
        margin: The grounding's comparison margin.
        wanted: The candidate the comparison must choose for the rounds to
            end early (None: any choice ends them). A candidate sensed to hold
            that another one beats is sensed again as one left undecided is.
        rounds: Rounds at most.
    """
    result = _compared(atoms, log, margin)
    for _ in range(rounds):
        if result.chosen is not None and wanted in (None, result.chosen):
            break
        if not all(
            _sensed_again(port, c, a, places.get(c), sensing, log)
            for c, a in atoms.items()
        ):
            return _compared(atoms, log, margin)
        result = _compared(atoms, log, margin)
    return result


def _compared(atoms: Mapping[str, str], log: ReadingLog, margin: float) -> Comparison:
    """Return the comparison of every reading of ``atoms``."""
    return compare({c: log.degrees.get(a, []) for c, a in atoms.items()}, margin)


def _sensed_again(
    port: PhasePort,
    candidate: str,
    atom: str,
    place: np.ndarray | None,
    sensing: Sensor,
    log: ReadingLog,
) -> bool:
    """Sense ``atom`` once more after an approach; True if it added evidence there.

    Not sensed when the candidate's anchor no longer lies at ``place`` (None:
    wherever the anchor is). The readings are dropped (and the atom's verdict
    put back) when the sensor read away from where the anchor placed the
    candidate as it was sensed.
    """
    anchor = port.resolver.manager.anchors.get(candidate)
    if anchor is None or anchor.percept is None:
        return False
    if place is not None and not near(anchor.percept, place):
        return False
    kept = log.kept(atom)
    verdict = port.state.observations.get(atom)
    approach_and_sense(port, candidate, atom, sensing, log)
    at, there = log.at.get(atom), log.places.get(atom)
    if at is not None and there is not None and _apart(at, there):
        log.restore(atom, kept)
        port.state.observations.pop(atom, None)
        if verdict is not None:
            port.state.observations[atom] = verdict
        return False
    return log.evidence(atom) > kept.evidence(atom)


def _apart(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Return True if two planar places are not one object's (SAME_PLACE or more)."""
    return float(np.hypot(a[0] - b[0], a[1] - b[1])) >= SAME_PLACE
