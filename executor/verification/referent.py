"""Which candidate sensed while verifying a partial match is the referent.

:func:`executor.verification.partial.verify_partial` senses the candidates
of a definite description one by one; what the readings single out is
decided here: the one sensed to hold, told apart from the others
(:func:`ground_unique`: compared when two hold, or when the ones that hold
are one object seen twice), or, none sensed to hold, the one elimination
or comparison singles out (:func:`single_out`, inferred). The symbol is
then anchored to it (:func:`bind_chosen`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

import anchoring
from executor.core.phases import PhasePort
from executor.resolution import ResolutionError
from executor.verification.comparison import (
    ReadingLog,
    compare,
    decide_by_comparison,
    margin_of,
    mean_log_odds,
)
from executor.verification.resense import compare_again
from executor.verification.search import (
    consistent,
    known_objects,
    percept_at,
    rivals,
    xy,
)
from executor.verification.sensors import Sensor


def bind_chosen(
    port: PhasePort, symbol: str, percept: anchoring.Percept
) -> anchoring.Anchor:
    """Anchor ``symbol`` to the candidate chosen, turned toward it if need be.

    The percept chosen can be of an image from before the robot went on to
    sense the other candidates: the object is then looked for at its place
    (:meth:`~executor.resolution.resolver.Resolver.bind`), from where the
    robot faces, and once more turned toward the place.

    Raises:
        ResolutionError: If it is not seen there either.
    """
    try:
        return port.resolver.bind(symbol, percept)
    except ResolutionError:
        place = xy(percept)
        if not np.all(np.isfinite(place)):
            raise
        port.resolver.turn_toward(place)
        return port.resolver.bind(symbol, percept)


def ground_unique(
    port: PhasePort,
    symbol: str,
    predicate: str,
    held: Sequence[tuple[str, anchoring.Percept]],
    smelled: Sequence[Smelled],
    sensing: Sensor,
    log: ReadingLog,
    every_one: bool,
) -> anchoring.Anchor:
    """Ground ``symbol`` on the one candidate sensed to hold.

    Sensed only when every object of its class the world model knows was found
    and the others were sensed not to hold (``every_one``, none left
    undecided); otherwise the atom is *inferred*, so reported: an object never
    sensed could be the referent too. Two sensed to hold are compared (the
    grounding's margin), as a disambiguation's are; so is one whose readings
    held but whose place was not sure (a look-alike beside it): it may be the
    referent as well, and the comparison must choose one of those placed.

    Two that hold and are not told apart may be one object seen twice
    (:func:`_one_object`), or, with more candidates than the world model has
    objects of the class, every object seen once or more (:func:`_pooled`:
    the objects' pooled readings compared).

    One left undecided must trail the one that holds by the margin (a unit
    with a bias of its own reads both cups alike), smelled again if need be
    (:func:`_undecided_trail`), else the two are not told apart.

    Two objects told apart by place that both read the predicate, or whose
    readings the comparison did not tell apart (here, or earlier in the run:
    ``verification.contradicted``), show that its verdicts do not single the
    referent out: an object of the class not sensed now may
    hold it too, so one sensed to hold, the others not all sensed, is then
    not the referent, nor are ones taken for one object seen twice.

    Raises:
        ResolutionError: If two hold and their readings are not told apart,
            the comparison chooses one whose place is not sure, one left
            undecided is not told from the one that holds, or the predicate's
            verdicts were contradicted and not every object was sensed.
    """
    atom = f"{predicate} {symbol}"
    name, chosen = held[0]
    unplaced = [s for s in smelled if s.verdict is True]
    _verdicts_single_out(port, symbol, predicate, held, every_one)
    if len(held) > 1 or unplaced:
        cause = (
            f"{symbol}: {len(held) + len(unplaced)} candidates read {predicate}, "
            "but a definite description denotes one"
        )
        category = port.resolver.category_of(symbol)
        margin = margin_of(port.table, predicate, category)
        if margin is None:
            raise ResolutionError(cause)
        names = [n for n, _ in held] + [s.name for s in smelled]
        degrees = {n: log.degrees.get(f"{predicate} {n}", []) for n in names}
        try:
            name = decide_by_comparison(port, symbol, predicate, degrees, margin, cause)
        except ResolutionError:
            one = _one_object(port, symbol, predicate, held, smelled, log, margin)
            if one is None:
                seen = [Smelled(n, xy(p), True, p) for n, p in held] + list(smelled)
                placed = {n for n, _ in held}
                one = _pooled(port, symbol, predicate, seen, placed, log, margin)
            if one is None:
                raise
            name = one
        if name not in {n for n, _ in held}:
            raise ResolutionError(
                f"{cause}; {name}, whose readings beat the others', was not "
                "placed: another object seen may be the one sensed"
            )
        chosen = next((p for n, p in held if n == name), chosen)
        port.state.verification.inferred.add(atom)
    elif not every_one or any(s.verdict is None for s in smelled):
        _no_clean_air_beside(symbol, predicate, name, chosen, smelled, log)
        try:
            _undecided_trail(
                port, symbol, predicate, name, xy(chosen), smelled, sensing, log
            )
        except ResolutionError:
            if not _undecided_alike(
                port, symbol, predicate, name, chosen, smelled, log
            ):
                raise
        port.state.verification.inferred.add(atom)
    port.resolver.places.pin(symbol, chosen)
    bound = bind_chosen(port, symbol, chosen)
    port.state.observations[atom] = True
    return bound


def _verdicts_single_out(
    port: PhasePort,
    symbol: str,
    predicate: str,
    held: Sequence[tuple[str, anchoring.Percept]],
    every_one: bool,
) -> None:
    """Raise ResolutionError if the verdicts were contradicted and not ``every_one`` sensed.

    Two candidates that hold, told apart by place, contradict them (the atom
    is kept in ``verification.contradicted`` for the run).
    """
    atom = f"{predicate} {symbol}"
    contradicted = port.state.verification.contradicted
    if any(
        not consistent(a, b) for i, (_, a) in enumerate(held) for _, b in held[i + 1 :]
    ):
        contradicted.add(atom)
    if atom in contradicted and not every_one:
        raise ResolutionError(
            f"{symbol}: {predicate} did not tell two objects of its class apart "
            f"in this run (both read it, or their readings were not told apart), "
            f"and {len(held)} candidate(s) read it now with the others not all "
            "sensed: the readings do not single out the one it denotes"
        )


def _no_clean_air_beside(
    symbol: str,
    predicate: str,
    name: str,
    chosen: anchoring.Percept,
    smelled: Sequence[Smelled],
    log: ReadingLog,
) -> None:
    """Check that no candidate smelling of nothing lies where ``name``'s object may be.

    ``name`` was sensed to hold at ``chosen``. A candidate that smelled of
    nothing there (clean air: the nose stood off the cup) within the
    uncertainty of that place (:func:`~executor.verification.search.consistent`)
    is that object seen again from another viewpoint, or another object beside
    it: if the first, the objects found are one fewer than the candidates and
    another of the class was never smelled; if the second, that object was
    never measured. Either way the readings do not show ``name`` to be the
    only one (a biased unit reads the chocolate "coffee"), and nothing the
    robot sensed rules the other out.

    Raises:
        ResolutionError: If such a candidate was sensed.
    """
    for other in smelled:
        if log.vacant(f"{predicate} {other.name}") and consistent(other.seen, chosen):
            raise ResolutionError(
                f"{symbol}: {name} read {predicate}, and {other.name}, which smelled "
                "of nothing, lies within its place's uncertainty: that object seen "
                "again, maybe, with another of its class never smelled, or an "
                "object beside it not ruled out"
            )


def _one_object(
    port: PhasePort,
    symbol: str,
    predicate: str,
    held: Sequence[tuple[str, anchoring.Percept]],
    smelled: Sequence[Smelled],
    log: ReadingLog,
    margin: float,
) -> str | None:
    """Return the candidate sensed to hold when all those that read so are one object.

    One cup seen from two viewpoints can be placed 0.15 to 0.27 m apart by a
    noisy camera, and is then two candidates that read alike: the comparison
    cannot tell them apart, and need not. They are taken for one object only
    when each two of the candidates that read ``predicate`` lie within their
    positions' uncertainty of each other
    (:func:`~executor.verification.search.consistent`), another candidate
    (sensed, not smelling of nothing) lies beyond that uncertainty of each of
    them (a second object, sensed), and every candidate that did not read so
    trails each of them by the grounding's margin. The one returned is the
    best-reading one placed where it was sensed (``held``); the atom is
    counted compared, so reported inferred. None when the readings do not
    allow it.
    """
    seen = {n: p for n, p in held} | {s.name: s.seen for s in smelled}
    group = [n for n, _ in held] + [s.name for s in smelled if s.verdict is True]
    others = [
        s.name
        for s in smelled
        if s.verdict is not True and not log.vacant(f"{predicate} {s.name}")
    ]
    pairs = [(a, b) for i, a in enumerate(group) for b in group[i + 1 :]]
    if not others or not all(consistent(seen[a], seen[b]) for a, b in pairs):
        return None
    if not any(all(not consistent(seen[o], seen[g]) for g in group) for o in others):
        return None
    degrees = {n: log.degrees.get(f"{predicate} {n}", []) for n in group + others}
    for other in others:
        for one in group:
            pair = {one: degrees[one], other: degrees[other]}
            if compare(pair, margin).chosen != one:
                return None
    means = {n: mean_log_odds(degrees[n]) for n, _ in held}
    chosen = max(means, key=lambda n: (means[n], n))
    port.trace.emit(
        "hypothesis",
        port.time,
        symbol=symbol,
        one_object=group,
        ahead_of=others,
        chosen=chosen,
    )
    port.state.verification.compared.add(f"{predicate} {symbol}")
    return chosen


def _pooled(
    port: PhasePort,
    symbol: str,
    predicate: str,
    everyone: Sequence[Smelled],
    placed: set[str],
    log: ReadingLog,
    margin: float,
) -> str | None:
    """Return the candidate sensed to hold whose object's pooled readings beat the others'.

    More candidates than the world model has objects of the class, none
    smelling of nothing there, are those objects seen twice or more only when
    they fall into as many groups apart (:func:`_seen_twice`). Each group is
    then one object, its readings pooled; the group whose mean log-odds beats
    every other's by the margin is the referent, and the best-reading
    candidate of it placed where it was sensed (in ``placed``) is returned, the
    atom counted compared, so reported inferred. None when the readings do
    not allow it.
    """
    known = known_objects(port, symbol)
    atoms = {s.name: f"{predicate} {s.name}" for s in everyone}
    if len(everyone) <= len(known) or any(log.vacant(a) for a in atoms.values()):
        return None
    groups = _seen_twice(everyone, len(known))
    if groups is None:
        return None
    named = {"+".join(s.name for s in g): g for g in groups}
    result = compare(_pooled_degrees(named, atoms, log), margin)
    group = [] if result.chosen is None else named[result.chosen]
    means = {
        s.name: mean_log_odds(log.degrees.get(atoms[s.name], []))
        for s in group
        if s.name in placed
    }
    port.trace.emit(
        "hypothesis",
        port.time,
        symbol=symbol,
        one_object=list(named),
        compared={c: round(m, 4) for c, m in result.means.items()},
        chosen=result.chosen,
    )
    if not means:
        return None
    port.state.verification.compared.add(f"{predicate} {symbol}")
    return max(means, key=lambda n: (means[n], n))


def _undecided_trail(
    port: PhasePort,
    symbol: str,
    predicate: str,
    name: str,
    place: np.ndarray,
    smelled: Sequence[Smelled],
    sensing: Sensor,
    log: ReadingLog,
) -> None:
    """Check that every candidate left undecided trails ``name`` by the margin.

    ``name`` was sensed to hold at ``place``. One left undecided that it does
    not beat by the margin is smelled again, and ``name`` after it, each where
    it was sensed, round after round until the comparison of every reading
    puts ``name`` ahead or the rounds are spent
    (:func:`executor.verification.resense.compare_again`; an undecided cup
    most of whose readings measured nothing stood where the odour is faint).
    One smelling of nothing there is left to the rules of the caller; without
    a margin (a grounding that cannot be compared) nothing is checked.

    Raises:
        ResolutionError: If one is not told from ``name``.
    """
    category = port.resolver.category_of(symbol)
    margin = margin_of(port.table, predicate, category)
    if margin is None:
        return
    mine = f"{predicate} {name}"
    for other in smelled:
        atom = f"{predicate} {other.name}"
        if other.verdict is not None or log.vacant(atom):
            continue
        atoms = {other.name: atom, name: mine}
        verdicts = {a: port.state.observations.get(a) for a in atoms.values()}
        result = compare_again(
            port,
            atoms,
            {other.name: other.place, name: place},
            sensing,
            log,
            margin,
            name,
        )
        for a, verdict in verdicts.items():
            # What the first readings decided stands: the new ones only compare.
            port.state.observations.pop(a, None)
            if verdict is not None:
                port.state.observations[a] = verdict
        if result.chosen != name:
            raise ResolutionError(
                f"{symbol}: {other.name}, left undecided, is not told from "
                f"{name}, sensed {predicate} ({result.text()})"
            )


def _undecided_alike(
    port: PhasePort,
    symbol: str,
    predicate: str,
    name: str,
    chosen: anchoring.Percept,
    smelled: Sequence[Smelled],
    log: ReadingLog,
) -> bool:
    """Return True if the candidates left undecided are ``name``'s object seen again.

    ``name`` was sensed to hold at ``chosen``, and a candidate left undecided
    is not told from it: one cup seen from two viewpoints is placed apart by
    a noisy camera, and smelled from where its second estimate puts it the
    odour is faint (most readings measure nothing). The comparison cannot
    tell a cup from itself, and need not when the candidates fall into as many
    objects as the world model has of the class (:func:`_seen_twice`), the
    undecided ones in ``name``'s group, every other group sensed not to hold
    and trailing ``name`` by the grounding's margin (a second object, sensed).
    The atom is counted compared, so reported inferred. False when the
    readings do not allow it (a candidate smelling of nothing there among
    them).
    """
    margin = margin_of(port.table, predicate, port.resolver.category_of(symbol))
    atoms = {s.name: f"{predicate} {s.name}" for s in smelled}
    if margin is None or any(log.vacant(a) for a in atoms.values()):
        return False
    held = Smelled(name, xy(chosen), True, chosen)
    groups = _seen_twice([held, *smelled], len(known_objects(port, symbol)))
    if groups is None:
        return False
    mine = next(g for g in groups if any(s is held for s in g))
    if any(s.verdict is False for s in mine):
        return False
    mine_degrees = log.degrees.get(f"{predicate} {name}", [])
    for group in groups:
        if group is mine:
            continue
        for other in group:
            degrees = {
                name: mine_degrees,
                other.name: log.degrees.get(atoms[other.name], []),
            }
            if other.verdict is not False or compare(degrees, margin).chosen != name:
                return False
    port.trace.emit(
        "hypothesis",
        port.time,
        symbol=symbol,
        one_object=[s.name for s in mine],
        ahead_of=[s.name for g in groups if g is not mine for s in g],
        chosen=name,
    )
    port.state.verification.compared.add(f"{predicate} {symbol}")
    return True


def _read_apart(
    a: Smelled,
    b: Smelled,
    atoms: Mapping[str, str],
    log: ReadingLog,
    margin: float | None,
) -> bool:
    """Return True if the readings of ``a`` and ``b`` tell them apart by the margin.

    A cup is not told from itself: one mean log-odds beating the other's by
    the grounding's margin says that the two were two objects, however near
    the camera placed them.
    """
    if margin is None:
        return False
    degrees = {s.name: log.degrees.get(atoms[s.name], []) for s in (a, b)}
    return compare(degrees, margin).chosen is not None


@dataclass(frozen=True, slots=True)
class Smelled:
    """A candidate sensed while verifying that its readings did not show to hold.

    Attributes:
        name: Its candidate symbol.
        place: Where it was sensed (x, y).
        verdict: What the readings decided (None: undecided).
        seen: The candidate's percept where it was sensed.
    """

    name: str
    place: np.ndarray
    verdict: bool | None
    seen: anchoring.Percept


def single_out(
    port: PhasePort,
    symbol: str,
    predicate: str,
    smelled: Sequence[Smelled],
    log: ReadingLog,
    reason: str,
) -> anchoring.Percept:
    """Return the candidate that elimination or comparison singles out.

    Only when every object of the class the world model knows was found and
    sensed (so the definite description denotes one of them), none smells
    of nothing there, and no two lie within their places' uncertainty of each
    other (:func:`~executor.verification.search.consistent`: one cup seen
    from two viewpoints is two candidates, and the other cup is then not
    among them): one left undecided with every other sensed false is
    inferred by elimination, else the one whose mean degree beats every other's
    by the grounding's margin is inferred by comparison.

    More candidates than the world model has objects of the class are those
    objects seen twice or more (a noisy camera places one cup 0.15 to 0.27 m
    apart from two viewpoints) only when they fall into exactly as many
    groups, the candidates of a group each within the others' places'
    uncertainty and every two of different groups beyond it
    (:func:`_seen_twice`): each group is then one object, its readings
    pooled, and elimination or comparison singles out a group; it is bound
    to a percept where one of its candidates was sensed (the latest first).

    Raises:
        ResolutionError: ``reason``, and what the comparison found, if neither.
    """
    category = port.resolver.category_of(symbol)
    known = known_objects(port, symbol)
    atoms = {s.name: f"{predicate} {s.name}" for s in smelled}
    if len(smelled) < 2 or len(smelled) < len(known):
        raise ResolutionError(reason)
    if any(log.vacant(a) for a in atoms.values()):
        raise ResolutionError(f"{reason}; one smells of nothing there")
    margin = margin_of(port.table, predicate, category)
    if len(smelled) == len(known):
        if any(
            consistent(a.seen, b.seen) and not _read_apart(a, b, atoms, log, margin)
            for i, a in enumerate(smelled)
            for b in smelled[i + 1 :]
        ):
            raise ResolutionError(
                f"{reason}; two of them lie within their places' uncertainty of "
                "each other: one object seen twice, maybe, and another not found"
            )
        groups = {s.name: [s] for s in smelled}
    else:
        seen_twice = _seen_twice(smelled, len(known))
        if seen_twice is None:
            raise ResolutionError(reason)
        groups = {"+".join(s.name for s in g): g for g in seen_twice}
        port.trace.emit("hypothesis", port.time, symbol=symbol, one_object=list(groups))
    verdicts = {n: {s.verdict for s in g} for n, g in groups.items()}
    open_ = [n for n, v in verdicts.items() if v == {None}]
    if len(open_) == 1 and all(
        v == {False} for n, v in verdicts.items() if n != open_[0]
    ):
        chosen = open_[0]
    elif margin is not None:
        degrees = _pooled_degrees(groups, atoms, log)
        chosen = decide_by_comparison(port, symbol, predicate, degrees, margin, reason)
    else:
        raise ResolutionError(reason)
    percept = _placed_percept(port, groups[chosen], reason)
    port.state.verification.inferred.add(f"{predicate} {symbol}")
    return percept


def _pooled_degrees(
    groups: Mapping[str, Sequence[Smelled]], atoms: Mapping[str, str], log: ReadingLog
) -> dict[str, list[float]]:
    """Return each group's evidence degrees: those of all its candidates' readings."""
    return {
        n: [d for s in g for d in log.degrees.get(atoms[s.name], [])]
        for n, g in groups.items()
    }


def _seen_twice(smelled: Sequence[Smelled], count: int) -> list[list[Smelled]] | None:
    """Return the candidates as ``count`` objects, each seen once or more; None if not.

    Two candidates are of one object when each lies within the other's
    place's uncertainty (:func:`~executor.verification.search.consistent`).
    The groups are the candidates linked so; they stand for objects only
    when there are ``count`` of them, every two candidates of a group are so
    linked, and none of another group is.
    """
    groups: list[list[Smelled]] = []
    for one in smelled:
        linked = [g for g in groups if any(consistent(one.seen, s.seen) for s in g)]
        merged = [one] + [s for g in linked for s in g]
        groups = [g for g in groups if not any(g is h for h in linked)] + [merged]
    if len(groups) != count:
        return None
    for group in groups:
        if not all(
            consistent(a.seen, b.seen) for a in group for b in group if a is not b
        ):
            return None
    return groups


def _placed_percept(
    port: PhasePort, group: Sequence[Smelled], reason: str
) -> anchoring.Percept:
    """Return the percept of the object where one of ``group`` was sensed, latest first.

    Raises:
        ResolutionError: If nothing is seen where any was sensed, or another
            object seen may be the one there (a look-alike beside it).
    """
    why = ""
    for chosen in reversed(group):
        percept = percept_at(port, chosen.name, chosen.place)
        if percept is None:
            why = f"{reason}; nothing seen where {chosen.name} was sensed"
        elif rivals(port, chosen.name, percept, chosen.seen):
            why = (
                f"{reason}; another object seen may be the one where {chosen.name} "
                "was sensed (a look-alike beside it)"
            )
        else:
            return percept
    raise ResolutionError(why)
