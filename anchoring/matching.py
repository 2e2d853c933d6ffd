"""Degree to which a perceptual signature satisfies a symbolic description.

Each predicate of the description is evaluated by its fuzzy grounding on the attribute
it is about, and the degrees are combined by a t-norm (minimum by default, product
selectable; registry :data:`TNORMS`).

Partial matching (seed 001, Section 5.2): a predicate whose attribute the percept does
not carry (a label seen only from near, a smell sensed only when close) is *unknown*,
not false; so is one whose membership answers NaN, the way a learned grounding says
it has never seen anything like the value (:mod:`anchoring.smell`). Its degree may
be anything in [0, 1], so the match is the interval of degrees the full description
can take:

* possibility  Π = T(observed degrees, 1, ..., 1)  (every unknown turns out true)
* necessity    N = T(observed degrees, 0, ..., 0)  (every unknown turns out false)

With any t-norm T(x, 0) = 0, so N equals Π when everything is observed and 0 as soon
as one predicate is unknown; N <= Π always. Candidates are ranked by Π (what the
evidence does not exclude), and the unobserved predicates are reported so that a
plan can decide to go and observe them.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from anchoring.description import SymbolicDescription
from anchoring.membership_batch import EvaluationPlan, evaluate_plan, plan_evaluation
from anchoring.percept import AttributeValue
from anchoring.predicates import Grounding, PredicateGrounding
from anchoring.table import PerceptTable

#: t-norm name -> binary ufunc (its ``reduce`` combines a stack of degree arrays).
TNORMS: dict[str, np.ufunc] = {
    "min": np.minimum,
    "product": np.multiply,
}

#: The same t-norms folding a short list of Python floats (left to right, like the
#: ufunc's ``reduce``), for per-anchor results where an array costs more than it saves.
_FOLDS: dict[str, Callable[[list[float]], float]] = {"min": min, "product": math.prod}


def tnorm(name: str) -> np.ufunc:
    """Return the t-norm registered as ``name``.

    Raises:
        ValueError: If no t-norm has that name.
    """
    try:
        return TNORMS[name]
    except KeyError:
        raise ValueError(
            f"unknown t-norm {name!r}; choose from {sorted(TNORMS)}"
        ) from None


def combine(degrees: Sequence[float] | np.ndarray, name: str = "min") -> float:
    """Combine degrees by the t-norm ``name`` (the empty combination is 1).

    >>> combine([0.8, 0.5]), combine([0.8, 0.5], "product")
    (0.5, 0.4)
    """
    stack = np.asarray(degrees, dtype=float)
    if stack.size == 0:
        return 1.0
    return float(tnorm(name).reduce(stack.ravel()))


@dataclass(frozen=True, slots=True)
class MatchResult:
    """The degree interval of a description on one signature.

    Attributes:
        necessity: Lower bound of the degree (0 if anything is unobserved).
        possibility: Upper bound of the degree.
        degrees: Predicate -> degree, for the observed predicates.
        unobserved: Predicates whose attribute was not observed.
    """

    necessity: float
    possibility: float
    degrees: Mapping[str, float]
    unobserved: frozenset[str]

    def __post_init__(self) -> None:
        if not 0.0 <= self.necessity <= self.possibility <= 1.0:
            raise ValueError(
                "need 0 <= necessity <= possibility <= 1, got "
                f"{self.necessity}, {self.possibility}"
            )
        overlap = set(self.degrees) & self.unobserved
        if overlap:
            raise ValueError(
                f"predicates both observed and unobserved: {sorted(overlap)}"
            )
        object.__setattr__(self, "degrees", MappingProxyType(dict(self.degrees)))

    @property
    def complete(self) -> bool:
        """Return True if every predicate was observed (the interval is a point)."""
        return not self.unobserved


def _value_array(
    grounding: PredicateGrounding, predicate: str, value: object
) -> np.ndarray:
    """Wrap one attribute value as a one-row array, checking its kind."""
    is_label = isinstance(value, str)
    if is_label != (grounding.membership.kind == "label"):
        want = "a label" if grounding.membership.kind == "label" else "numeric"
        raise ValueError(
            f"predicate {predicate!r} needs {want} attribute {grounding.attribute!r}, "
            f"got {value!r}"
        )
    if is_label:
        return np.array([value], dtype=object)
    return np.asarray(value, dtype=float)[None, ...]


def match(
    description: SymbolicDescription,
    attributes: Mapping[str, AttributeValue],
    grounding: Grounding,
    tnorm_name: str = "min",
) -> MatchResult:
    """Match a description against one signature (a percept's or an anchor's).

    Args:
        description: The symbolic description.
        attributes: Attribute name -> value.
        grounding: The predicate grounding relation g.
        tnorm_name: Name of the t-norm in :data:`TNORMS`.

    Returns:
        The degree interval, the per-predicate degrees and the unobserved predicates.

    Raises:
        UnknownPredicateError: If a predicate has no grounding.
        ValueError: If an attribute has the wrong kind for its predicate.
    """
    reduce = tnorm(tnorm_name)
    degrees: dict[str, float] = {}
    unobserved: set[str] = set()
    for predicate, g in description.groundings(grounding).items():
        if g.attribute not in attributes:
            unobserved.add(predicate)
            continue
        value = _value_array(g, predicate, attributes[g.attribute])
        degree = float(g.degrees(value)[0])
        if math.isnan(degree):
            unobserved.add(predicate)  # the grounding does not know this value
            continue
        degrees[predicate] = degree
    known = list(degrees.values())
    possibility = float(reduce.reduce(np.array(known + [1.0])))
    necessity = (
        float(reduce.reduce(np.array(known + [0.0]))) if unobserved else possibility
    )
    return MatchResult(necessity, possibility, degrees, frozenset(unobserved))


@dataclass(frozen=True, slots=True)
class DegreeMatrix:
    """Degree intervals of A descriptions on P percepts.

    Attributes:
        necessity: (A, P) lower bounds.
        possibility: (A, P) upper bounds.
        complete: (A, P) bool, True where every predicate was observed.
    """

    necessity: np.ndarray
    possibility: np.ndarray
    complete: np.ndarray


@dataclass(frozen=True, slots=True, eq=False)
class CompiledDescriptions:
    """Descriptions reduced to arrays over the predicates they use, for one table.

    Attributes:
        inverse: (A,) index of each description among the distinct ones.
        uses: (U, K) bool, distinct description u uses predicate key k.
        degrees: (K, P) membership degree of predicate key k on percept p (1 where
            unobserved, so that it is neutral for the possibility).
        observed: (K, P) bool, percept p carries the attribute of key k.
    """

    inverse: np.ndarray
    uses: np.ndarray
    degrees: np.ndarray
    observed: np.ndarray


@dataclass(frozen=True, slots=True, eq=False)
class DescriptionIndex:
    """A sequence of descriptions resolved against g once, reusable across cycles.

    Attributes:
        descriptions: The descriptions, in order.
        inverse: (A,) index of each description among the distinct ones.
        uses: (U, K) bool, distinct description u uses predicate key k.
        keys: The K predicate keys with their groundings.
        plan: The keys grouped for evaluation (built from ``keys`` if not given).
        members: Per distinct description, its (key, predicate) pairs (derived).
    """

    descriptions: tuple[SymbolicDescription, ...]
    inverse: np.ndarray
    uses: np.ndarray
    keys: tuple[tuple[str, PredicateGrounding], ...]
    plan: EvaluationPlan | None = None
    members: tuple[tuple[tuple[int, str], ...], ...] = field(init=False)

    def __post_init__(self) -> None:
        if self.plan is None:
            object.__setattr__(self, "plan", plan_evaluation(self.keys))
        members = tuple(
            tuple((int(k), self.keys[k][0]) for k in np.flatnonzero(row))
            for row in self.uses
        )
        object.__setattr__(self, "members", members)

    def __len__(self) -> int:
        return len(self.descriptions)


def index_descriptions(
    descriptions: Sequence[SymbolicDescription], grounding: Grounding
) -> DescriptionIndex:
    """Resolve every predicate of every description once.

    Raises:
        UnknownPredicateError: If a predicate has no grounding.
    """
    distinct: dict[SymbolicDescription, int] = {}
    inverse = np.array(
        [distinct.setdefault(d, len(distinct)) for d in descriptions], dtype=int
    )
    keys: dict[tuple[str, str | None], int] = {}
    resolved: list[tuple[str, PredicateGrounding]] = []
    members: list[list[int]] = []
    for description in distinct:
        mine = []
        for predicate, g in description.groundings(grounding).items():
            key = (predicate, description.object_type)
            if key not in keys:
                keys[key] = len(resolved)
                resolved.append((predicate, g))
            mine.append(keys[key])
        members.append(mine)
    uses = np.zeros((len(distinct), len(resolved)), dtype=bool)
    for u, mine in enumerate(members):
        uses[u, mine] = True
    return DescriptionIndex(tuple(descriptions), inverse, uses, tuple(resolved))


#: Per grounding, the last few (version, descriptions, index) that were resolved.
_INDEXES: weakref.WeakKeyDictionary[
    Grounding, list[tuple[int, tuple[SymbolicDescription, ...], DescriptionIndex]]
] = weakref.WeakKeyDictionary()
_INDEXES_KEPT = 8


def cached_index(
    descriptions: Sequence[SymbolicDescription], grounding: Grounding
) -> DescriptionIndex:
    """Return :func:`index_descriptions`, reusing a recent index of the same inputs.

    The anchors tracked from one cycle to the next mostly keep their description
    objects, so comparing the sequence with a recent one is a pass of identity
    checks, where resolving it again costs a grounding lookup per predicate. An
    index is reused only while no grounding was registered since it was built.

    Raises:
        UnknownPredicateError: If a predicate has no grounding.
    """
    descriptions = tuple(descriptions)
    recent = _INDEXES.setdefault(grounding, [])
    for i, (version, seen, index) in enumerate(recent):
        if version == grounding.version and seen == descriptions:
            if i:
                recent.insert(0, recent.pop(i))  # most recent first
            return index
    index = index_descriptions(descriptions, grounding)
    recent.insert(0, (grounding.version, descriptions, index))
    del recent[_INDEXES_KEPT:]
    return index


def evaluate(index: DescriptionIndex, table: PerceptTable) -> CompiledDescriptions:
    """Evaluate every predicate key of ``index`` once over the whole table.

    The keys are evaluated group by group (:mod:`anchoring.membership_batch`): all
    trapezoids on one attribute in one pass, all labels of one attribute in one
    gather, and so on.

    Raises:
        ValueError: If an attribute has the wrong kind for its predicate.
    """
    assert index.plan is not None  # set by __post_init__
    degrees, observed = evaluate_plan(index.plan, table)
    return CompiledDescriptions(index.inverse, index.uses, degrees, observed)


def compile_descriptions(
    descriptions: Sequence[SymbolicDescription],
    table: PerceptTable,
    grounding: Grounding,
) -> CompiledDescriptions:
    """Evaluate every (predicate, object type) once over the whole table.

    Raises:
        UnknownPredicateError: If a predicate has no grounding.
        ValueError: If an attribute has the wrong kind for its predicate.
    """
    return evaluate(index_descriptions(descriptions, grounding), table)


def pair_degrees(
    compiled: CompiledDescriptions,
    rows: np.ndarray,
    cols: np.ndarray,
    tnorm_name: str = "min",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return necessity, possibility, completeness of pair (``rows[i]``, ``cols[i]``).

    Unknown predicates enter the t-norm as 1 for the possibility; the necessity is 0
    wherever one is unknown, because T(x, 0) = 0 for every t-norm.
    """
    uses = compiled.uses[compiled.inverse[rows]].T  # (K, k)
    possibility = _possibility(compiled, uses, cols, tnorm_name)
    complete = ~(uses & ~compiled.observed[:, cols]).any(axis=0)
    necessity = np.where(complete, possibility, 0.0)  # T(x, 0) = 0
    return necessity, possibility, complete


def pair_possibility(
    compiled: CompiledDescriptions,
    rows: np.ndarray,
    cols: np.ndarray,
    tnorm_name: str = "min",
) -> np.ndarray:
    """Return the possibility of :func:`pair_degrees` alone (what a cycle ranks by)."""
    uses = compiled.uses[compiled.inverse[rows]].T  # (K, k)
    return _possibility(compiled, uses, cols, tnorm_name)


def _possibility(
    compiled: CompiledDescriptions, uses: np.ndarray, cols: np.ndarray, name: str
) -> np.ndarray:
    """Return T over the used predicates of each pair, unknown ones counting as 1."""
    if uses.shape[0] == 0:
        return np.ones(cols.size)
    known = np.where(uses, compiled.degrees[:, cols], 1.0)
    return tnorm(name).reduce(known, axis=0)


def match_from_compiled(
    index: DescriptionIndex,
    compiled: CompiledDescriptions,
    row: int,
    col: int,
    previous: MatchResult | None,
    tnorm_name: str = "min",
) -> MatchResult:
    """Return the match of description ``row`` on percept ``col`` merged with memory.

    Predicates the percept observed take their degree from ``compiled``; those it did
    not observe keep their degree from ``previous`` (the match on the remembered
    signature, whose attribute is unchanged), else they are unobserved. This equals
    :func:`match` on the merged signature without re-evaluating any membership.
    """
    return matches_from_compiled(index, compiled, [row], [col], [previous], tnorm_name)[
        0
    ]


def matches_from_compiled(
    index: DescriptionIndex,
    compiled: CompiledDescriptions,
    rows: Sequence[int],
    cols: Sequence[int],
    previous: Sequence[MatchResult | None],
    tnorm_name: str = "min",
) -> list[MatchResult]:
    """Return :func:`match_from_compiled` for many (row, col) pairs at once.

    The degrees of all the pairs' predicates are read from ``compiled`` in one
    gather, so the per-pair work is only building the result.
    """
    fold = _FOLDS.get(tnorm_name)
    if fold is None:
        tnorm(tnorm_name)  # raises the error naming the t-norms
    assert fold is not None
    members = [index.members[index.inverse[row]] for row in rows]
    flat_keys = [k for mine in members for k, _ in mine]
    flat_cols = [c for mine, c in zip(members, cols, strict=True) for _ in mine]
    degrees = compiled.degrees[flat_keys, flat_cols].tolist()
    observed = compiled.observed[flat_keys, flat_cols].tolist()
    results = []
    at = 0
    for mine, memory in zip(members, previous, strict=True):
        remembered = {} if memory is None else memory.degrees
        known: dict[str, float] = {}
        unknown: set[str] = set()
        for _, predicate in mine:
            if observed[at]:
                known[predicate] = degrees[at]
            elif predicate in remembered:
                known[predicate] = remembered[predicate]
            else:
                unknown.add(predicate)
            at += 1
        possibility = float(fold([*known.values(), 1.0]))
        necessity = 0.0 if unknown else possibility  # T(x, 0) = 0
        results.append(MatchResult(necessity, possibility, known, frozenset(unknown)))
    return results


def degree_matrix(
    descriptions: Sequence[SymbolicDescription],
    table: PerceptTable,
    grounding: Grounding,
    tnorm_name: str = "min",
) -> DegreeMatrix:
    """Match every description against every percept in one vectorised pass.

    Raises:
        UnknownPredicateError: If a predicate has no grounding.
        ValueError: If an attribute has the wrong kind for its predicate.
    """
    compiled = compile_descriptions(descriptions, table, grounding)
    a, p = len(descriptions), len(table)
    rows, cols = np.repeat(np.arange(a), p), np.tile(np.arange(p), a)
    necessity, possibility, complete = pair_degrees(compiled, rows, cols, tnorm_name)
    return DegreeMatrix(
        necessity.reshape(a, p), possibility.reshape(a, p), complete.reshape(a, p)
    )


def signature_similarity(
    remembered: Mapping[str, AttributeValue],
    observed: Mapping[str, AttributeValue],
    tolerances: Mapping[str, float],
    tnorm_name: str = "min",
) -> float:
    """Return how well an observed signature agrees with a remembered one, in [0, 1].

    Each attribute named in ``tolerances`` and present on both sides scores
    exp(-½ (‖Δ‖ / tolerance)²) for numbers and vectors, and 1 or 0 for labels
    (equal or not); attributes absent on either side are not evidence either way.

    >>> signature_similarity({"w": 1.0}, {"w": 1.0}, {"w": 0.1})
    1.0
    >>> signature_similarity({"c": "cup"}, {"c": "box"}, {"c": 1.0})
    0.0
    """
    scores = []
    for name, tol in tolerances.items():
        if not tol > 0:
            raise ValueError(f"tolerance of {name!r} must be positive, got {tol}")
        if name not in remembered or name not in observed:
            continue
        old, new = remembered[name], observed[name]
        if isinstance(old, str) or isinstance(new, str):
            scores.append(1.0 if old == new else 0.0)
            continue
        a, b = (
            np.atleast_1d(np.asarray(old, float)),
            np.atleast_1d(np.asarray(new, float)),
        )
        if a.shape != b.shape:
            scores.append(0.0)
            continue
        distance = float(np.linalg.norm(a - b)) / tol
        scores.append(float(np.exp(-0.5 * distance * distance)))  # s = exp(-½ (Δ/τ)²)
    return combine(scores, tnorm_name)
