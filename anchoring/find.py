"""Find: create an anchor for a symbol from its symbolic description (seed 001, Fig. 5).

The percepts whose signature matches the description (possibility at least
``min_degree``) are the candidates. A *definite* description ("the cup of coffee")
with two candidates whose degrees are closer than ``margin`` is :class:`Ambiguous`: the
result names the candidates, their degree intervals and the unobserved predicates that
could tell them apart (go and smell the cups). An *indefinite* description ("a cup")
takes the best candidate by a replaceable selection function.

A :class:`SpatialPrior` says where the object is expected (the world model's prior,
or where it was last seen): a percept outside the prior's gate is no candidate, and
of equally good candidates the nearest to the prior comes first, so look-alikes are
told apart by where they are expected ("turned toward the expected position of B
... anchored B", seed 001, Sec. 4.1).

Partial matches (seed 001, Sec. 5.2): a candidate on which a predicate of the
description is unobserved (the smell of a cup not yet smelled) has necessity 0 <
possibility. :func:`find` grounds such a candidate, and the anchor's
``match.unobserved`` names what is missing: the caller verifies it (the executor's
partial-match phase senses it before any action uses the anchor).
:func:`find_verified` never does: it answers
:class:`~anchoring.hypotheses.Hypotheses` (every candidate with its degrees and the
missing predicates) unless a fully observed candidate is unrivalled, so one visible
cup of two is not "the cup of coffee" until smelled.
:func:`find_hypotheses` always gives that value, and :func:`missing_predicates` reads
the missing predicates off any result.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass

import numpy as np

from anchoring.anchor import DEFAULT_EPSILON, Anchor, AnchorStatus, SpatialState
from anchoring.description import SymbolicDescription
from anchoring.hypotheses import Hypotheses, HypothesisStatus
from anchoring.kalman import gate_threshold, initial_state
from anchoring.matching import TNORMS, MatchResult, match
from anchoring.percept import (
    POSITION,
    Percept,
    check_unique_ids,
    validate_covariance,
)
from anchoring.predicates import Grounding


@dataclass(frozen=True, slots=True)
class Candidate:
    """A percept that matches a description, with its degree interval."""

    percept: Percept
    match: MatchResult


def select_best(candidates: Sequence[Candidate]) -> Candidate:
    """Return the candidate of highest possibility, then necessity, then first seen."""
    if not candidates:
        raise ValueError("select_best needs at least one candidate")
    return max(candidates, key=lambda c: (c.match.possibility, c.match.necessity))


#: A selection function: picks one of several matching candidates.
Selection = Callable[[Sequence[Candidate]], Candidate]


@dataclass(frozen=True, slots=True)
class SpatialPrior:
    """Where an object is expected: a Gaussian on the first ``d`` position axes.

    Attributes:
        mean: (d,) expected position (e.g. only x, y of a 3D percept position).
        cov: (d, d) its covariance (positive definite).
        probability: Probability that the gate keeps the object's percept.

    Raises:
        ValueError: If the mean is not a finite vector, the covariance does not
            fit it, or the probability is not in (0, 1).

    >>> prior = SpatialPrior((1.0, 2.0), ((0.04, 0.0), (0.0, 0.04)))
    >>> round(prior.distance2(np.array([1.2, 2.0, 0.3]), np.eye(3) * 1e-4), 3)
    0.998
    """

    mean: np.ndarray
    cov: np.ndarray
    probability: float = 0.99

    def __post_init__(self) -> None:
        mean = np.asarray(self.mean, dtype=float)
        if mean.ndim != 1 or not mean.size or not np.all(np.isfinite(mean)):
            raise ValueError(f"prior mean must be a finite vector, got {self.mean!r}")
        cov = validate_covariance(self.cov, mean.size, "prior covariance")
        if not 0.0 < self.probability < 1.0:
            raise ValueError(
                f"prior gate probability must be in (0, 1), got {self.probability}"
            )
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "cov", cov)

    def distance2(self, position: np.ndarray, cov: np.ndarray) -> float:
        """Return d² = yᵀ (P + R)⁻¹ y of a position with covariance R to the prior.

        Raises:
            ValueError: If the position has fewer axes than the prior.
        """
        d = self.mean.size
        if position.size < d:
            raise ValueError(f"a {position.size}D position against a {d}D prior")
        y = position[:d] - self.mean  # y = z - μ
        S = self.cov + np.asarray(cov)[:d, :d]  # S = P + R
        return float(y @ np.linalg.solve(S, y))

    def admits(self, position: np.ndarray, cov: np.ndarray) -> bool:
        """Return whether the position lies inside the prior's χ² gate."""
        threshold = gate_threshold(self.probability, self.mean.size)
        return self.distance2(position, cov) <= threshold


@dataclass(frozen=True, slots=True)
class Ambiguous:
    """A definite description matched by several percepts that cannot be told apart.

    Attributes:
        symbol: The symbol that was to be anchored.
        candidates: The competing candidates, best first.
        distinguishing: Predicates unobserved on some candidate: observing them
            could resolve the ambiguity (empty if perception cannot tell them apart).
    """

    symbol: str
    candidates: tuple[Candidate, ...]
    distinguishing: frozenset[str]


@dataclass(frozen=True, slots=True)
class NotFound:
    """No percept matches the description well enough.

    Attributes:
        symbol: The symbol that was to be anchored.
        best: The highest possibility seen (0 if there were no percepts).
    """

    symbol: str
    best: float


@dataclass(frozen=True, slots=True)
class FindParams:
    """Configuration of Find.

    Attributes:
        tnorm: Name of the t-norm combining predicate degrees.
        min_degree: Least possibility a percept needs to be a candidate.
        margin: A definite description is ambiguous when the runner-up's
            possibility is within ``margin`` of the best.
        selection: Picks one candidate for an indefinite description.
        position: Name of the spatial attribute.
        default_position_std: Per-axis std (m) for a position without covariance.
        velocity_std: Initial velocity std (m/s) of a new anchor.
        epsilon: ε (m) of the accuracy P(|O - μ| < ε).
    """

    tnorm: str = "min"
    min_degree: float = 0.5
    margin: float = 0.1
    selection: Selection = select_best
    position: str = POSITION
    default_position_std: float = 0.05
    velocity_std: float = 1.0
    epsilon: float = DEFAULT_EPSILON

    def __post_init__(self) -> None:
        if self.tnorm not in TNORMS:
            raise ValueError(
                f"unknown t-norm {self.tnorm!r}; choose from {sorted(TNORMS)}"
            )
        if not 0.0 < self.min_degree <= 1.0:
            raise ValueError(f"min_degree must be in (0, 1], got {self.min_degree}")
        if not 0.0 <= self.margin <= 1.0:
            raise ValueError(f"margin must be in [0, 1], got {self.margin}")
        for name in ("default_position_std", "velocity_std", "epsilon"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive, got {value}")


def ground(
    symbol: str,
    description: SymbolicDescription,
    percept: Percept,
    result: MatchResult,
    params: FindParams,
    status: AnchorStatus = AnchorStatus.GROUNDED,
) -> Anchor:
    """Return a new anchor storing the symbol, the percept and its signature."""
    state = None
    position = percept.position(params.position)
    if position is not None:
        cov = percept.covariances.get(params.position)
        if cov is None:
            cov = np.eye(position.size) * params.default_position_std**2
        state = SpatialState(*initial_state(position, cov, params.velocity_std))
    anchor = Anchor(
        symbol=symbol,
        description=description,
        percept=percept,
        signature=dict(percept.attributes),
        state=state,
        time=percept.timestamp,
        time_grounded=percept.timestamp,
        status=status,
        match=result,
        position_name=params.position,
    )
    return anchor.evolve(params.epsilon)


def candidates(
    description: SymbolicDescription,
    percepts: Sequence[Percept],
    grounding: Grounding,
    params: FindParams,
    exclude: Collection[str] = (),
    prior: SpatialPrior | None = None,
) -> tuple[list[Candidate], float]:
    """Return the candidates best first, and the best possibility over all percepts.

    With a ``prior``, percepts without a position or outside its gate are left out,
    and equal degrees are ordered by the distance to the prior (nearest first).
    """
    description.groundings(
        grounding
    )  # an ungrounded predicate fails even with no percept
    found, best = [], 0.0
    distance: dict[str, float] = {}
    for percept in percepts:
        if percept.id in exclude:
            continue
        if prior is not None:
            position = percept.position(params.position)
            if position is None:
                continue
            cov = percept.covariances.get(params.position)
            if cov is None:
                cov = np.eye(position.size) * params.default_position_std**2
            if not prior.admits(position, cov):
                continue
            distance[percept.id] = prior.distance2(position, cov)
        result = match(description, percept.attributes, grounding, params.tnorm)
        best = max(best, result.possibility)
        if result.possibility >= params.min_degree:
            found.append(Candidate(percept, result))
    found.sort(
        key=lambda c: (
            -c.match.possibility,
            -c.match.necessity,
            distance.get(c.percept.id, 0.0),
        )
    )
    return found, best


def find(
    symbol: str,
    description: SymbolicDescription,
    percepts: Sequence[Percept],
    grounding: Grounding,
    params: FindParams | None = None,
    exclude: Collection[str] = (),
    prior: SpatialPrior | None = None,
) -> Anchor | Ambiguous | NotFound:
    """Anchor ``symbol`` to the percept that matches its description (seed 001, Fig. 5).

    Args:
        symbol: The symbol to anchor.
        description: Its symbolic description.
        percepts: The percepts of the current cycle.
        grounding: The predicate grounding relation g.
        params: Configuration; defaults to :class:`FindParams`.
        exclude: Ids of percepts already anchored to other symbols this cycle.
        prior: Where the object is expected: only percepts inside its gate are
            candidates, nearest first among equal degrees (an indefinite
            description's default selection then takes the nearest).

    Returns:
        A new anchor with status GROUNDED (possibly on a partial match: see
        :func:`missing_predicates`), or :class:`Ambiguous`, or :class:`NotFound`.

    Raises:
        UnknownPredicateError: If the description uses a predicate with no grounding.
        InvalidPerceptError: If two percepts share an id.
        ValueError: If a percept's position has fewer axes than the prior.
    """
    params = params or FindParams()
    percepts = check_unique_ids(percepts)
    found, best = candidates(description, percepts, grounding, params, exclude, prior)
    if not found:
        return NotFound(symbol, best)
    if description.definite and len(found) > 1:
        top = found[0].match.possibility
        close = tuple(c for c in found if top - c.match.possibility < params.margin)
        if len(close) > 1:
            unobserved = frozenset().union(*(c.match.unobserved for c in close))
            return Ambiguous(symbol, close, unobserved)
    chosen = found[0] if description.definite else params.selection(found)
    return ground(symbol, description, chosen.percept, chosen.match, params)


def _hypotheses_of(
    symbol: str,
    description: SymbolicDescription,
    found: Sequence[Candidate],
    params: FindParams,
) -> Hypotheses:
    return Hypotheses.of(
        symbol,
        description,
        [(c.percept, c.match) for c in found],
        tnorm=params.tnorm,
        min_degree=params.min_degree,
        margin=params.margin,
    )


def find_verified(
    symbol: str,
    description: SymbolicDescription,
    percepts: Sequence[Percept],
    grounding: Grounding,
    params: FindParams | None = None,
    exclude: Collection[str] = (),
    prior: SpatialPrior | None = None,
) -> Anchor | Ambiguous | NotFound | Hypotheses:
    """Find that never grounds a partial match (seed 001, Sec. 5.2).

    The arguments and candidates are those of :func:`find`. The answer is an
    anchor only for a fully observed candidate that every rival trails by
    ``margin`` (:attr:`Hypotheses.status` GROUNDED); :class:`Ambiguous` for
    fully observed look-alikes (nothing left to sense); :class:`NotFound`; and
    otherwise :class:`Hypotheses`, which name the missing predicates.

    Raises:
        UnknownPredicateError: If the description uses a predicate with no grounding.
        InvalidPerceptError: If two percepts share an id.
        ValueError: If a percept's position has fewer axes than the prior.
    """
    params = params or FindParams()
    percepts = check_unique_ids(percepts)
    found, best = candidates(description, percepts, grounding, params, exclude, prior)
    if not found:
        return NotFound(symbol, best)
    held = _hypotheses_of(symbol, description, found, params)
    status = held.status
    if status is HypothesisStatus.GROUNDED:
        return ground_hypotheses(held, params)
    if status is HypothesisStatus.AMBIGUOUS:
        top = held.candidates[0].match.necessity
        close = tuple(
            Candidate(h.percept, h.match)
            for h in held.candidates
            if top - h.match.possibility < params.margin
        )
        return Ambiguous(symbol, close, frozenset())
    return held


def find_hypotheses(
    symbol: str,
    description: SymbolicDescription,
    percepts: Sequence[Percept],
    grounding: Grounding,
    params: FindParams | None = None,
    exclude: Collection[str] = (),
    prior: SpatialPrior | None = None,
) -> Hypotheses:
    """Return every candidate of ``symbol`` as :class:`Hypotheses`, best first.

    The arguments are those of :func:`find`; the candidates are Find's (inside
    the prior's gate, possibility at least ``min_degree``, nearest the prior first
    among equal degrees). The value's ``status`` says whether it grounds the
    symbol, ``missing`` which predicates are unobserved, and evidence
    (:meth:`Hypotheses.updated`) prunes it.

    Raises:
        UnknownPredicateError: If the description uses a predicate with no grounding.
        InvalidPerceptError: If two percepts share an id.
    """
    params = params or FindParams()
    percepts = check_unique_ids(percepts)
    found, _ = candidates(description, percepts, grounding, params, exclude, prior)
    return _hypotheses_of(symbol, description, found, params)


def ground_hypotheses(held: Hypotheses, params: FindParams | None = None) -> Anchor:
    """Return the anchor of hypotheses whose status is GROUNDED.

    The anchor's match is the candidate's current one (with the degrees later
    evidence added, such as the smell); an indefinite description takes
    ``params.selection`` among the fully observed candidates.

    Raises:
        ValueError: If the hypotheses do not ground the symbol (naming why).
    """
    params = params or FindParams()
    chosen = held.grounded()
    if chosen is None:
        raise ValueError(
            f"{held.symbol!r} is not grounded: its hypotheses are "
            f"{held.status.value} (missing {sorted(held.missing)})"
        )
    if not held.description.definite:
        full = [
            Candidate(h.percept, h.match) for h in held.candidates if h.match.complete
        ]
        pick = params.selection(full)
        return ground(held.symbol, held.description, pick.percept, pick.match, params)
    return ground(held.symbol, held.description, chosen.percept, chosen.match, params)


def missing_predicates(
    result: Anchor | Ambiguous | NotFound | Hypotheses,
) -> frozenset[str]:
    """Return the description's predicates that a Find result has not observed.

    Empty for a full match and for :class:`NotFound`; for an anchor :func:`find`
    grounded on a partial match, the predicates it was grounded without.
    """
    if isinstance(result, Anchor):
        return result.match.unobserved if result.match is not None else frozenset()
    if isinstance(result, Ambiguous):
        return result.distinguishing
    if isinstance(result, Hypotheses):
        return result.missing
    return frozenset()
