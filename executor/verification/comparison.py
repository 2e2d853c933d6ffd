"""Tell candidates apart by comparing their readings when no reading decides alone.

A noisy sensor unit carries a bias of its own (the nose's per-unit offset and
gain, drawn once per run): a coffee cup can read "not coffee" as reliably as the
chocolate does, and then every candidate is sensed false, which contradicts the
definite description's ``oneof``; or every reading of a cup hovers in the
model's undecided band. The bias is common to every object the same unit
smells, so a **comparison** of the candidates' mean log-odds (``ln(p / (1 - p))`` of each
degree, clipped: :func:`anchoring.smell.log_odds`) cancels much of it: the
candidate whose mean beats every other's by the grounding's margin (set from
training readings so that two objects of one odour almost never differ by more,
``anchoring.smell_training.comparison_margin``) is the referent, *inferred by
comparison*, never reported as sensed. Log-odds, not probabilities: a biased
unit's readings sit where the calibrated probability saturates (0.13 against
0.00 is a small gap of probabilities and a large one of log-odds).

:class:`ReadingLog` is the runtime record of every reading a disambiguation took
(per observed atom: the evidence degrees, and how many readings smelled nothing
there); :func:`compare` is the pure decision, and :func:`decide_by_comparison`
takes it for a symbol during a run (traced, and a failure to decide raised).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from anchoring.smell import log_odds
from executor.core.phases import PhasePort
from executor.resolution import ResolutionError
from executor.skills.binding import split_atom
from executor.skills.contract import SkillResult
from executor.symbols import SymbolTable

#: Evidence readings (a degree, not NaN) a candidate needs for its mean to count.
MIN_EVIDENCE = 3

#: Readings of nothing there (clean air) must outnumber the others by this for
#: a candidate to be taken for no object at all (the lead of a verdict,
#: ``executor.verification.readings.READINGS``).
VACANT_LEAD = 3


@dataclass(slots=True)
class ReadingLog:
    """Every reading of the atoms a disambiguation sensed (runtime state).

    Attributes:
        degrees: Atom -> the degree of each reading that was evidence.
        nothing: Atom -> readings that sensed nothing there (clean air).
        unknown: Atom -> readings that were neither (novel, unmeasured).
        places: Atom -> the planar place (believed world frame) its object's
            anchor gave when the atom was last sensed: where the nose was
            sent to smell it.
        at: Atom -> where the sensor stood when it last read the atom, when
            the reading says so (``SkillResult.at``; believed world frame): the
            nose reads the air where it is, whatever the object's anchor says.
        times: Atom -> the world time (s) it was last sensed at.
    """

    degrees: dict[str, list[float]] = field(default_factory=dict)
    nothing: dict[str, int] = field(default_factory=dict)
    unknown: dict[str, int] = field(default_factory=dict)
    places: dict[str, tuple[float, float]] = field(default_factory=dict)
    times: dict[str, float] = field(default_factory=dict)
    at: dict[str, tuple[float, float]] = field(default_factory=dict)

    def add(self, atoms: Sequence[str], result: SkillResult) -> None:
        """Record one reading of ``atoms`` (a sensing skill's result), and where."""
        for atom in atoms:
            if result.at is not None:
                self.at[atom] = (float(result.at[0]), float(result.at[1]))
            degree = result.degrees.get(atom, math.nan)
            if not math.isnan(degree):
                self.degrees.setdefault(atom, []).append(degree)
            elif result.nothing:
                self.nothing[atom] = self.nothing.get(atom, 0) + 1
            else:
                self.unknown[atom] = self.unknown.get(atom, 0) + 1

    def sensed_at(
        self, atom: str, place: Sequence[float] | np.ndarray | None, time: float
    ) -> None:
        """Note where ``atom``'s object was believed to be when it was sensed, and when."""
        self.times[atom] = time
        if place is not None:
            self.places[atom] = (float(place[0]), float(place[1]))

    def forget(self, atom: str) -> None:
        """Drop every reading of ``atom``: they are evidence of an object that may be gone.

        >>> log = ReadingLog(degrees={"coffee k0": [0.9], "coffee k1": [0.1]})
        >>> log.forget("coffee k0")
        >>> log.readings("coffee k0"), log.readings("coffee k1")
        (0, 1)
        """
        for record in (
            self.degrees,
            self.nothing,
            self.unknown,
            self.places,
            self.times,
            self.at,
        ):
            record.pop(atom, None)

    def kept(self, atom: str) -> ReadingLog:
        """Return a copy of what the log holds of ``atom`` (for :meth:`restore`)."""
        kept = ReadingLog()
        kept.merge(self, atom)
        return kept

    def restore(self, atom: str, kept: ReadingLog) -> None:
        """Put back what the log held of ``atom`` when ``kept`` was taken.

        >>> log = ReadingLog(degrees={"coffee k0": [0.9]})
        >>> kept = log.kept("coffee k0")
        >>> log.degrees["coffee k0"].append(0.1)
        >>> log.nothing["coffee k0"] = 1
        >>> log.restore("coffee k0", kept)
        >>> log.degrees, log.nothing
        ({'coffee k0': [0.9]}, {})
        """
        self.forget(atom)
        self.merge(kept, atom)

    def merge(self, other: ReadingLog, atom: str) -> None:
        """Set what this log holds of ``atom`` to what ``other`` holds (copied)."""
        if atom in other.degrees:
            self.degrees[atom] = list(other.degrees[atom])
        for count, counts in (
            (self.nothing, other.nothing),
            (self.unknown, other.unknown),
        ):
            if atom in counts:
                count[atom] = counts[atom]
        if atom in other.times:
            self.times[atom] = other.times[atom]
        for place, others in ((self.places, other.places), (self.at, other.at)):
            if atom in others:
                place[atom] = others[atom]

    def evidence(self, atom: str) -> int:
        """Return how many readings of ``atom`` were evidence."""
        return len(self.degrees.get(atom, ()))

    def readings(self, atom: str) -> int:
        """Return how many readings of ``atom`` were taken."""
        return (
            self.evidence(atom) + self.nothing.get(atom, 0) + self.unknown.get(atom, 0)
        )

    def vacant(self, atom: str, lead: int = VACANT_LEAD) -> bool:
        """Return True if readings of nothing there outnumber the others by ``lead``.

        >>> log = ReadingLog(nothing={"coffee k0": 4}, unknown={"coffee k0": 1})
        >>> log.vacant("coffee k0"), log.vacant("coffee k1")
        (True, False)
        """
        others = self.evidence(atom) + self.unknown.get(atom, 0)
        return self.nothing.get(atom, 0) - others >= lead

    def mean(self, atom: str) -> float:
        """Return the mean evidence degree of ``atom`` (NaN: none)."""
        values = self.degrees.get(atom, ())
        return math.fsum(values) / len(values) if values else math.nan


@dataclass(frozen=True, slots=True)
class Comparison:
    """What comparing the candidates' mean log-odds decided.

    Attributes:
        chosen: The candidate whose mean beats every other's by the margin, or
            None.
        means: Candidate -> mean log-odds of its evidence degrees (NaN: too few
            readings).
        margin: The margin it had to beat them by.
        why: Why none was chosen ("" when one was).
    """

    chosen: str | None
    means: Mapping[str, float]
    margin: float
    why: str = ""

    def text(self) -> str:
        """Return the means and the margin, for a message.

        >>> Comparison(None, {"a": 0.4, "b": -2.25}, 3.5).text()
        'mean log-odds a 0.40, b -2.25; margin 3.50'
        """
        means = ", ".join(f"{c} {m:.2f}" for c, m in self.means.items())
        return f"mean log-odds {means}; margin {self.margin:.2f}"


def compare(
    degrees: Mapping[str, Sequence[float]],
    margin: float,
    min_evidence: int = MIN_EVIDENCE,
) -> Comparison:
    """Return the candidate whose mean log-odds beats every other's by ``margin``.

    Args:
        degrees: Candidate -> the evidence degrees of its readings (two or more
            candidates, all smelled by the same sensor unit).
        margin: How much the best mean log-odds must exceed every other (> 0).
        min_evidence: Readings each candidate's mean needs.

    Raises:
        ValueError: On fewer than two candidates or a margin not > 0.

    >>> compare({"a": [0.13, 0.2, 0.1], "b": [0.0, 0.001, 0.0]}, 4.0).chosen
    'a'
    >>> compare({"a": [0.45, 0.5, 0.4], "b": [0.3, 0.3, 0.3]}, 4.0).chosen is None
    True
    >>> compare({"a": [0.9, 0.9, 0.9], "b": [0.1]}, 0.3).why
    'b has 1 evidence reading(s), fewer than 3'
    """
    if len(degrees) < 2:
        raise ValueError(f"need two or more candidates to compare, got {len(degrees)}")
    if not margin > 0.0:
        raise ValueError(f"the margin must be > 0, got {margin}")
    means = {
        c: mean_log_odds(v) if len(v) >= min_evidence else math.nan
        for c, v in degrees.items()
    }
    short = [c for c, v in degrees.items() if len(v) < min_evidence]
    if short:
        n = len(degrees[short[0]])
        return Comparison(
            None,
            means,
            margin,
            f"{short[0]} has {n} evidence reading(s), fewer than {min_evidence}",
        )
    best = max(means, key=lambda c: (means[c], c))
    runner_up = max(m for c, m in means.items() if c != best)
    if means[best] - runner_up <= margin:
        return Comparison(None, means, margin, "no mean beats the others by the margin")
    return Comparison(best, means, margin)


def mean_log_odds(degrees: Sequence[float]) -> float:
    """Return the mean log-odds of evidence degrees (NaN for none).

    >>> round(mean_log_odds([0.5, 0.5]), 3), math.isnan(mean_log_odds([]))
    (0.0, True)
    """
    if not degrees:
        return math.nan
    return math.fsum(log_odds(np.array(degrees)).tolist()) / len(degrees)


def decide_by_comparison(
    port: PhasePort,
    symbol: str,
    predicate: str,
    degrees: Mapping[str, Sequence[float]],
    margin: float,
    cause: str,
) -> str:
    """Return the candidate of ``symbol`` the comparison of ``degrees`` chooses.

    The comparison is traced (a ``hypothesis`` record with every mean) and the
    atom ``predicate symbol`` counted as compared (``Verification.compared``); the
    caller says what it infers from the choice.

    Raises:
        ResolutionError: If no candidate beats the others by ``margin``: ``cause``
            and what the comparison found.
    """
    result = compare(degrees, margin)
    port.trace.emit(
        "hypothesis",
        port.time,
        symbol=symbol,
        compared={c: round(m, 4) for c, m in result.means.items()},
        margin=margin,
        chosen=result.chosen,
    )
    if result.chosen is None:
        raise ResolutionError(f"{cause}; compared: {result.why} ({result.text()})")
    port.state.verification.compared.add(f"{predicate} {symbol}")
    return result.chosen


def margin_of(table: SymbolTable, predicate: str, object_type: str) -> float | None:
    """Return the comparison margin of ``predicate``'s grounding (None: it has none).

    A learned smell's model carries the margin it was trained with; a grounding
    without one cannot be compared, only sensed.
    """
    grounding = table.grounding.lookup(predicate, object_type)
    margin = getattr(grounding.membership, "margin", None)
    return None if margin is None else float(margin)


def band_of(table: SymbolTable, atom: str) -> float:
    """Return the undecided band of a unary ``atom``'s grounding (0: none)."""
    predicate, (symbol,) = split_atom(atom)
    grounding = table.grounding.lookup(predicate, table.types.get(symbol))
    return float(getattr(grounding.membership, "undecided", 0.0))


def mean_agrees(degrees: Sequence[float], verdict: bool, band: float) -> bool:
    """Return True unless the mean degree of the readings contradicts ``verdict``.

    A verdict of readings is only as good as their mean: a biased unit can read
    the wrong object decidedly now and then and undecided in between (0.34,
    0.50, 0.83, 0.59, 0.80, 0.83: three decided true, none false). The mean of
    every evidence degree must itself be decided the same way, outside the
    grounding's undecided band; no degrees (a sensor that gives none) agree.

    >>> mean_agrees([0.34, 0.50, 0.83, 0.59, 0.80, 0.83], True, 0.2)
    False
    >>> mean_agrees([0.9, 0.6, 0.85], True, 0.2), mean_agrees([], False, 0.2)
    (True, True)
    """
    if not degrees:
        return True
    mean = math.fsum(degrees) / len(degrees)
    return mean >= 0.5 + band if verdict else mean <= 0.5 - band
