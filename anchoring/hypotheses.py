"""Several candidate percepts for one symbol, pruned and reweighed by later evidence.

Seed 001 leaves open what an anchor should do when more than one percept may be
its object. A :class:`Hypotheses` value keeps them all: each candidate percept with
the degree interval (necessity, possibility) of the symbol's description on it
(:class:`~anchoring.matching.MatchResult`). Evidence returns a new value:

* :class:`Observed` - a predicate's degree measured on one candidate (the nose's
  "coffee" degree, the label reader's flag);
* :class:`Reacquired` - a Reacquire matched the candidate again: the predicates
  that match observed take its degrees;
* :class:`Excluded` - the candidate is refused (a track constraint's veto, or it
  was found to be something else);
* :class:`Vacant` - a sensor found nothing where the candidate is (the nose
  smells clean air at a "cup"): no object with that attribute is there, so the
  candidate is no referent at all (a spurious percept).

A candidate whose possibility falls below ``min_degree`` is pruned; evidence never
adds a candidate (:meth:`Hypotheses.extended` does, explicitly, for percepts a
search finds later). :func:`rank_sensing` says which predicate to observe on which
candidate to split the hypotheses best (expected entropy reduction).

The referent's probability is taken as proportional to the midpoint of its degree
interval, ½ (N + Π): a fully observed match counts its degree, a partial one
half its possibility (an unobserved predicate is as likely true as false). This
is a ranking heuristic, not a calibrated probability.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace

from anchoring.description import SymbolicDescription
from anchoring.matching import _FOLDS, MatchResult
from anchoring.percept import Percept


class HypothesisStatus(enum.Enum):
    """What a set of hypotheses licenses the executor to do."""

    GROUNDED = "grounded"  # one fully observed candidate: anchor it
    HYPOTHESIS = "hypothesis"  # something unobserved could still decide: sense it
    AMBIGUOUS = "ambiguous"  # fully observed look-alikes: perception cannot split
    EMPTY = "empty"  # no candidate left


@dataclass(frozen=True, slots=True)
class Hypothesis:
    """One candidate percept with the description's degree interval on it.

    Attributes:
        percept: The candidate percept.
        match: Degrees of the description's predicates on it.
        rank: Position in the order the candidates were first given (breaks
            ties, so that the order does not depend on the evidence's order).
    """

    percept: Percept
    match: MatchResult
    rank: int = 0

    @property
    def id(self) -> str:
        """Return the candidate percept's id."""
        return self.percept.id

    @property
    def weight(self) -> float:
        """Return the unnormalised belief ½ (N + Π) that this is the referent."""
        return 0.5 * (self.match.necessity + self.match.possibility)


@dataclass(frozen=True, slots=True)
class Observed:
    """A predicate's degree measured on one candidate.

    Attributes:
        percept_id: The candidate.
        predicate: A predicate of the description.
        degree: Its degree on the candidate, in [0, 1].

    Raises:
        ValueError: If the degree is outside [0, 1].
    """

    percept_id: str
    predicate: str
    degree: float

    def __post_init__(self) -> None:
        if not 0.0 <= self.degree <= 1.0:
            raise ValueError(f"a degree must be in [0, 1], got {self.degree}")


@dataclass(frozen=True, slots=True)
class Reacquired:
    """A Reacquire matched the candidate again; its observed degrees replace the old.

    Attributes:
        percept_id: The candidate.
        match: The description's match on the re-observed signature.
    """

    percept_id: str
    match: MatchResult


@dataclass(frozen=True, slots=True)
class Excluded:
    """A candidate refused, e.g. by a track constraint's veto.

    Attributes:
        percept_id: The candidate.
        reason: Why (for the trace).
    """

    percept_id: str
    reason: str


@dataclass(frozen=True, slots=True)
class Vacant:
    """A sensor found nothing with ``attribute`` where the candidate is.

    Attributes:
        percept_id: The candidate.
        attribute: What was sensed there and not found (e.g. ``"odour"``).
    """

    percept_id: str
    attribute: str


#: Every kind of evidence :meth:`Hypotheses.updated` accepts.
Evidence = Observed | Reacquired | Excluded | Vacant


def rematch(
    match: MatchResult, degrees: Mapping[str, float], tnorm_name: str = "min"
) -> MatchResult:
    """Return ``match`` with the given predicate degrees now observed.

    Args:
        match: The current interval.
        degrees: Predicate -> newly observed degree (replaces an older one).
        tnorm_name: The t-norm that combines the degrees.

    Returns:
        The new interval: Π = T(known, 1), N = T(known, 0) if anything is still
        unobserved, else Π.

    Raises:
        ValueError: If a predicate is not in the match, or the t-norm is unknown.

    >>> m = MatchResult(0.0, 0.9, {"white": 0.9}, frozenset({"coffee"}))
    >>> r = rematch(m, {"coffee": 0.8})
    >>> (r.necessity, r.possibility, sorted(r.unobserved))
    (0.8, 0.8, [])
    """
    fold = _FOLDS.get(tnorm_name)
    if fold is None:
        raise ValueError(f"unknown t-norm {tnorm_name!r}; choose from {sorted(_FOLDS)}")
    known = dict(match.degrees)
    unknown = set(match.unobserved)
    for predicate, degree in degrees.items():
        if predicate not in known and predicate not in unknown:
            raise ValueError(f"predicate {predicate!r} is not in the description")
        known[predicate] = float(degree)
        unknown.discard(predicate)
    possibility = float(fold([*known.values(), 1.0]))  # Π = T(known, 1)
    necessity = 0.0 if unknown else possibility  # T(x, 0) = 0
    return MatchResult(necessity, possibility, known, frozenset(unknown))


def _order(candidates: Iterable[Hypothesis]) -> tuple[Hypothesis, ...]:
    return tuple(
        sorted(
            candidates,
            key=lambda h: (-h.match.possibility, -h.match.necessity, h.rank),
        )
    )


@dataclass(frozen=True, slots=True)
class Hypotheses:
    """The candidate percepts one symbol may denote, best first.

    Attributes:
        symbol: The symbol to anchor.
        description: Its symbolic description.
        candidates: The candidates, best first (possibility, necessity, rank).
        tnorm: Name of the t-norm combining degrees.
        min_degree: A candidate whose possibility falls below this is pruned.
        margin: Degrees closer than this cannot tell two candidates apart.
        pruned: Ids of candidates removed so far (evidence on them is ignored).

    Raises:
        ValueError: On repeated percept ids, an unknown t-norm, or a
            ``min_degree`` / ``margin`` out of range.
    """

    symbol: str
    description: SymbolicDescription
    candidates: tuple[Hypothesis, ...]
    tnorm: str = "min"
    min_degree: float = 0.5
    margin: float = 0.1
    pruned: frozenset[str] = field(default_factory=frozenset)

    def __post_init__(self) -> None:
        ids = [h.id for h in self.candidates]
        if len(set(ids)) != len(ids):
            raise ValueError(f"candidates repeat a percept id: {sorted(ids)}")
        if set(ids) & self.pruned:
            raise ValueError("a pruned candidate cannot also be held")
        if self.tnorm not in _FOLDS:
            raise ValueError(
                f"unknown t-norm {self.tnorm!r}; choose from {sorted(_FOLDS)}"
            )
        if not 0.0 < self.min_degree <= 1.0:
            raise ValueError(f"min_degree must be in (0, 1], got {self.min_degree}")
        if not 0.0 <= self.margin <= 1.0:
            raise ValueError(f"margin must be in [0, 1], got {self.margin}")
        object.__setattr__(self, "candidates", _order(self.candidates))

    @classmethod
    def of(
        cls,
        symbol: str,
        description: SymbolicDescription,
        matches: Sequence[tuple[Percept, MatchResult]],
        *,
        tnorm: str = "min",
        min_degree: float = 0.5,
        margin: float = 0.1,
    ) -> Hypotheses:
        """Return the hypotheses of ``(percept, match)`` pairs (below the floor: left out).

        The given order breaks ties between equal degrees (Find gives them
        nearest to the spatial prior first).
        """
        held = [
            Hypothesis(percept, match, rank)
            for rank, (percept, match) in enumerate(matches)
            if match.possibility >= min_degree
        ]
        return cls(symbol, description, tuple(held), tnorm, min_degree, margin)

    def __len__(self) -> int:
        return len(self.candidates)

    @property
    def ids(self) -> tuple[str, ...]:
        """Return the candidates' percept ids, best first."""
        return tuple(h.id for h in self.candidates)

    @property
    def best(self) -> Hypothesis | None:
        """Return the best candidate, or None if none is left."""
        return self.candidates[0] if self.candidates else None

    @property
    def probabilities(self) -> tuple[float, ...]:
        """Return each candidate's share of the belief, best first (sum 1)."""
        return _normalise([h.weight for h in self.candidates])

    @property
    def entropy(self) -> float:
        """Return the entropy (bits) of :attr:`probabilities`."""
        return _entropy(self.probabilities)

    @property
    def missing(self) -> frozenset[str]:
        """Return the predicates unobserved on some candidate (what sensing may add)."""
        return frozenset().union(*(h.match.unobserved for h in self.candidates))

    @property
    def status(self) -> HypothesisStatus:
        """Return whether the hypotheses ground the symbol, and if not, why not.

        A definite description is grounded only by a fully observed best
        candidate that every other candidate's possibility trails by at least
        ``margin``; fully observed rivals within the margin are ambiguous, and
        anything else (the best partial, or a partial rival that may yet match
        as well) is a hypothesis. An indefinite description is grounded by any
        fully observed candidate.
        """
        if not self.candidates:
            return HypothesisStatus.EMPTY
        if not self.description.definite:
            if any(h.match.complete for h in self.candidates):
                return HypothesisStatus.GROUNDED
            return HypothesisStatus.HYPOTHESIS
        best, *others = self.candidates
        if not best.match.complete:
            return HypothesisStatus.HYPOTHESIS
        rivals = [
            h
            for h in others
            if best.match.necessity - h.match.possibility < self.margin
        ]
        if not rivals:
            return HypothesisStatus.GROUNDED
        if all(h.match.complete for h in rivals):
            return HypothesisStatus.AMBIGUOUS
        return HypothesisStatus.HYPOTHESIS

    def grounded(self) -> Hypothesis | None:
        """Return the candidate to anchor when :attr:`status` is GROUNDED, else None.

        For an indefinite description this is the best fully observed candidate.
        """
        if self.status is not HypothesisStatus.GROUNDED:
            return None
        return next(h for h in self.candidates if h.match.complete)

    def updated(self, *evidence: Evidence) -> Hypotheses:
        """Return the hypotheses after the evidence, in the order given.

        Evidence on a candidate pruned earlier is ignored; evidence on one never
        held is an error.

        Raises:
            ValueError: If evidence names a percept never held, or a predicate
                not in the description.
        """
        held = {h.id: h for h in self.candidates}
        pruned = set(self.pruned)
        for item in evidence:
            if item.percept_id in pruned:
                continue
            if item.percept_id not in held:
                raise ValueError(
                    f"no candidate {item.percept_id!r} for {self.symbol!r}; "
                    f"held: {sorted(held)}"
                )
            hypothesis = held[item.percept_id]
            if isinstance(item, Excluded | Vacant):
                match = None
            elif isinstance(item, Observed):
                match = rematch(
                    hypothesis.match, {item.predicate: item.degree}, self.tnorm
                )
            else:
                match = rematch(hypothesis.match, item.match.degrees, self.tnorm)
            if match is None or match.possibility < self.min_degree:
                del held[item.percept_id]
                pruned.add(item.percept_id)
            else:
                held[item.percept_id] = replace(hypothesis, match=match)
        return replace(self, candidates=tuple(held.values()), pruned=frozenset(pruned))

    def extended(self, matches: Sequence[tuple[Percept, MatchResult]]) -> Hypotheses:
        """Return the hypotheses with further candidates (a search found more).

        Raises:
            ValueError: If a percept is already held or was pruned.
        """
        start = max((h.rank for h in self.candidates), default=-1) + 1
        added = [
            Hypothesis(percept, match, start + i)
            for i, (percept, match) in enumerate(matches)
            if match.possibility >= self.min_degree
        ]
        clash = {h.id for h in added} & (set(self.ids) | self.pruned)
        if clash:
            raise ValueError(f"candidates already considered: {sorted(clash)}")
        return replace(self, candidates=self.candidates + tuple(added))


@dataclass(frozen=True, slots=True)
class SensingOption:
    """Observing one predicate on one candidate, and what it is expected to buy.

    Attributes:
        predicate: The predicate to observe.
        percept_id: The candidate to observe it on.
        gain: Expected reduction of the hypotheses' entropy (bits, >= 0).
        expected_count: Expected number of candidates still possible after it.
    """

    predicate: str
    percept_id: str
    gain: float
    expected_count: float


def rank_sensing(
    hypotheses: Hypotheses, predicates: Iterable[str] | None = None
) -> tuple[SensingOption, ...]:
    """Rank the observations that could split the hypotheses, most useful first.

    For candidate j with unobserved predicate q: if j is the referent, q is true
    on it; if not, q is false on it for sure when q is j's only unobserved
    predicate, and as likely true as false otherwise. The gain is the prior
    entropy minus the entropy expected after the outcome (mutual information,
    never negative); ties go to the fewer expected candidates, then by name.

    Args:
        hypotheses: The current hypotheses.
        predicates: Only these predicates (what the robot can sense); default all.

    Returns:
        One option per (unobserved predicate, candidate), best first.

    >>> from anchoring.description import the
    >>> from anchoring.percept import Percept
    >>> cup = lambda i: Percept(i, "camera", 0.0, {"saturation": 0.1})
    >>> m = MatchResult(0.0, 1.0, {"white": 1.0}, frozenset({"coffee"}))
    >>> h = Hypotheses.of("c", the("white", "coffee"), [(cup("p"), m), (cup("q"), m)])
    >>> best = rank_sensing(h)[0]
    >>> (best.predicate, best.percept_id, round(best.gain, 3), best.expected_count)
    ('coffee', 'p', 1.0, 1.0)
    """
    allowed = None if predicates is None else frozenset(predicates)
    prior = hypotheses.probabilities
    before = _entropy(prior)
    options = []
    for j, h in enumerate(hypotheses.candidates):
        unknown = h.match.unobserved
        # P(q true on j | j is not the referent)
        rho = 0.0 if len(unknown) == 1 else 0.5
        for q in sorted(unknown):
            if allowed is not None and q not in allowed:
                continue
            gain, count = _split(prior, j, rho)
            options.append(SensingOption(q, h.id, max(0.0, before - gain), count))
    options.sort(key=lambda o: (-round(o.gain, 12), o.expected_count, o.predicate))
    return tuple(options)


def _split(prior: Sequence[float], j: int, rho: float) -> tuple[float, float]:
    """Return the expected posterior entropy and candidate count of observing j."""
    w = prior[j]
    n = len(prior)
    p_true = w + (1.0 - w) * rho  # P(true) = w_j + (1 - w_j) ρ
    p_false = 1.0 - p_true
    if_true = _normalise([p if i == j else p * rho for i, p in enumerate(prior)])
    if_false = _normalise([0.0 if i == j else p for i, p in enumerate(prior)])
    entropy = p_true * _entropy(if_true) + p_false * _entropy(if_false)
    count_true = 1.0 if rho == 0.0 else float(n)
    return entropy, p_true * count_true + p_false * (n - 1)


def _normalise(weights: Sequence[float]) -> tuple[float, ...]:
    total = math.fsum(weights)
    if total <= 0.0:
        return tuple(1.0 / len(weights) for _ in weights) if weights else ()
    return tuple(w / total for w in weights)


def _entropy(probabilities: Sequence[float]) -> float:
    # H = -Σ p log₂ p
    return -math.fsum(p * math.log2(p) for p in probabilities if p > 0.0)
