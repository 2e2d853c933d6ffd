"""Track: keep anchors up to date as time passes and percepts arrive (seed 001, Fig. 6).

For each anchor: predict its signature at the current time (Kalman, constant
velocity), select a percept that matches both the symbolic description and the
predicted signature (Mahalanobis gate), ask the symbolic constraints whether the
percept is acceptable, and update by combining prediction and percept. With no
acceptable percept the anchor is updated by prediction only (status PREDICTED, its
covariance grows); once unseen for longer than ``obsolete_after`` it becomes OBSOLETE.

A symbolic constraint is a callable ``(predicted_anchor, percept) -> str | None``; a
string vetoes the percept and says why. This is how the UAV of seed 001, Section 4.2
refuses the look-alike car on the bridge: "the car is on the lower road; cars change
road only at crossings".
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from anchoring.anchor import (
    DEFAULT_EPSILON,
    Anchor,
    AnchorStatus,
    SpatialState,
    check_covariances,
    merge_signature,
    position_accuracies,
)
from anchoring.cycle import CycleParams, CycleResult, predict_states, run_cycle
from anchoring.matching import (
    MatchResult,
    matches_from_compiled,
    signature_similarity,
)
from anchoring.percept import POSITION, Percept, check_unique_ids
from anchoring.predicates import Grounding
from anchoring.table import PerceptTable

#: A symbolic constraint: returns a reason to veto the percept, or None to accept it.
Constraint = Callable[[Anchor, Percept], "str | None"]


@dataclass(frozen=True, slots=True)
class TrackParams:
    """Configuration of Track.

    Attributes:
        cycle: Prediction noise, gate, minimum degree and t-norm.
        signature_tolerances: Attribute -> tolerance for comparing a percept with
            the anchor's remembered signature (empty: the description and the
            position decide alone).
        obsolete_after: Seconds without a matching percept after which the anchor
            is OBSOLETE.
        position: Name of the spatial attribute.
        default_position_std: Per-axis std (m) for a position without covariance.
        epsilon: ε (m) of the accuracy P(|O - μ| < ε).
        reconfirm_after: Seconds an anchor may coast (be predicted only) after
            which a Track hit is not taken at once but starts a tentative track,
            confirmed as a reacquisition is (:mod:`anchoring.coasting`); None
            (the default) takes every hit at once.
    """

    cycle: CycleParams = field(default_factory=CycleParams)
    signature_tolerances: Mapping[str, float] = field(default_factory=dict)
    obsolete_after: float = 5.0
    position: str = POSITION
    default_position_std: float = 0.05
    epsilon: float = DEFAULT_EPSILON
    reconfirm_after: float | None = None

    def __post_init__(self) -> None:
        if self.reconfirm_after is not None and not (
            np.isfinite(self.reconfirm_after) and self.reconfirm_after >= 0
        ):
            raise ValueError(
                f"reconfirm_after must be None or >= 0, got {self.reconfirm_after}"
            )
        for name, tol in self.signature_tolerances.items():
            if not (np.isfinite(tol) and tol > 0):
                raise ValueError(f"tolerance of {name!r} must be positive, got {tol}")
        if not self.obsolete_after > 0:
            raise ValueError(
                f"obsolete_after must be positive, got {self.obsolete_after}"
            )
        for name in ("default_position_std", "epsilon"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive, got {value}")
        object.__setattr__(
            self,
            "signature_tolerances",
            MappingProxyType(dict(self.signature_tolerances)),
        )


@dataclass(frozen=True, slots=True)
class Veto:
    """A percept refused to an anchor by a symbolic constraint."""

    symbol: str
    percept_id: str
    reason: str


@dataclass(frozen=True, slots=True)
class TrackOutcome:
    """The new value of one anchor after a cycle.

    Attributes:
        anchor: The updated anchor.
        percept_id: The percept used, or None if updated by prediction only.
        vetoes: The percepts the symbolic constraints refused to this anchor.
    """

    anchor: Anchor
    percept_id: str | None
    vetoes: tuple[Veto, ...] = ()


def check_dt(dt: float) -> float:
    """Return ``dt`` as a float after checking it is a finite time step >= 0.

    Raises:
        ValueError: If ``dt`` is negative, NaN or infinite.
    """
    dt = float(dt)
    if not (np.isfinite(dt) and dt >= 0.0):
        raise ValueError(f"dt must be a finite time step >= 0, got {dt}")
    return dt


def stack_states(
    anchors: Sequence[Anchor],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stack the anchors' spatial states into (A, n), (A, n, n) and a has-state mask.

    Raises:
        ValueError: If anchors with states mix 2D and 3D.
    """
    dims = {a.state.dim for a in anchors if a.state is not None}
    if len(dims) > 1:
        raise ValueError(f"cannot track 2D and 3D anchors together: {sorted(dims)}")
    n = 2 * (dims.pop() if dims else 2)
    x, P = np.zeros((len(anchors), n)), np.tile(np.eye(n), (len(anchors), 1, 1))
    has = np.zeros(len(anchors), dtype=bool)
    for i, anchor in enumerate(anchors):
        if anchor.state is not None:
            x[i], P[i], has[i] = anchor.state.x, anchor.state.P, True
    return x, P, has


def track_many(
    anchors: Sequence[Anchor],
    percepts: Sequence[Percept],
    dt: float,
    grounding: Grounding,
    params: TrackParams | None = None,
    constraints: Sequence[Constraint] = (),
    *,
    extra_score: Callable[[Anchor, Percept], float] | None = None,
    prediction: tuple[np.ndarray, np.ndarray] | None = None,
    matched_status: AnchorStatus = AnchorStatus.TRACKED,
) -> list[TrackOutcome]:
    """Track several anchors at once, assigning percepts globally (one per anchor).

    Args:
        anchors: The anchors (obsolete ones are passed through unchanged).
        percepts: The percepts of this cycle.
        dt: Seconds since the anchors' time, >= 0.
        grounding: The predicate grounding relation g.
        params: Configuration; defaults to :class:`TrackParams`.
        constraints: Symbolic constraints that may veto a (predicted anchor,
            percept) pair.
        extra_score: Further score of a (predicted anchor, percept) pair in [0, 1];
            defaults to the remembered-signature similarity under
            ``params.signature_tolerances``.
        prediction: Stacked predicted ``(x, P)`` replacing the constant-velocity
            prediction (Reacquire).
        matched_status: Status given to anchors that matched a percept.

    Returns:
        One outcome per anchor, in input order.

    Raises:
        ValueError: On negative ``dt`` or mixed dimensions.
        UnknownPredicateError: If a description uses an ungrounded predicate.
        InvalidPerceptError: If two percepts share an id.
    """
    params = params or TrackParams()
    dt = check_dt(dt)
    percepts = check_unique_ids(percepts)
    live = [i for i, a in enumerate(anchors) if a.status is not AnchorStatus.OBSOLETE]
    outcomes = [TrackOutcome(a, None) for a in anchors]
    if not live:
        return outcomes
    active = [anchors[i] for i in live]
    table = PerceptTable.from_percepts(
        percepts,
        position=params.position,
        default_position_std=params.default_position_std,
    )
    x, P, has = stack_states(active)
    if prediction is None:
        prediction = predict_states(x, P, dt, params.cycle.accel_std)
    check_covariances(prediction[1][has], "predicted covariance")
    accuracy = position_accuracies(
        prediction[1][:, : x.shape[1] // 2, : x.shape[1] // 2], params.epsilon
    )
    hooks = _PairHooks(
        active,
        percepts,
        prediction,
        dt,
        params,
        accuracy,
        constraints,
        _pair_scorer(params, extra_score),
    )
    result = run_cycle(
        x,
        P,
        has,
        [a.description for a in active],
        table,
        dt,
        grounding,
        params.cycle,
        extra_score=hooks.pair_score if hooks.score is not None else None,
        veto=hooks.veto if constraints else None,
        prediction=prediction,
    )
    check_covariances(result.P[has], "updated covariance")
    tracked = _outcomes(hooks, result, accuracy, matched_status)
    for i, index in enumerate(live):
        outcomes[index] = tracked[i]
    return outcomes


def _pair_scorer(
    params: TrackParams, extra_score: Callable[[Anchor, Percept], float] | None
) -> Callable[[Anchor, Percept], float] | None:
    """Return the pair score: ``extra_score``, else the remembered-signature one."""
    if extra_score is not None or not params.signature_tolerances:
        return extra_score

    def score(anchor: Anchor, percept: Percept) -> float:
        return signature_similarity(
            anchor.signature,
            percept.attributes,
            params.signature_tolerances,
            params.cycle.tnorm,
        )

    return score


class _PairHooks:
    """The cycle's hooks of one :func:`track_many` call (runtime state, not a value).

    Predicted anchors are built only where needed (hooks, unmatched anchors): most
    anchors match. Vetoes are recorded per row for the outcomes.
    """

    def __init__(
        self,
        active: Sequence[Anchor],
        percepts: Sequence[Percept],
        prediction: tuple[np.ndarray, np.ndarray],
        dt: float,
        params: TrackParams,
        accuracy: np.ndarray,
        constraints: Sequence[Constraint],
        score: Callable[[Anchor, Percept], float] | None,
    ) -> None:
        self.active, self.percepts = active, percepts
        self.prediction, self.dt, self.params = prediction, dt, params
        self.accuracy, self.constraints, self.score = accuracy, constraints, score
        self.vetoes: dict[int, list[Veto]] = {}
        self._cache: dict[int, Anchor] = {}

    def predicted(self, i: int) -> Anchor:
        """Return row ``i``'s predicted anchor (built once)."""
        if i not in self._cache:
            self._cache[i] = _predicted(
                self.active[i],
                self.prediction,
                i,
                self.dt,
                self.params,
                float(self.accuracy[i]),
            )
        return self._cache[i]

    def veto(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Return which (row, column) pairs a constraint vetoes, recording why."""
        mask = np.zeros(rows.size, dtype=bool)
        for k, (r, c) in enumerate(zip(rows.tolist(), cols.tolist(), strict=True)):
            for constraint in self.constraints:
                reason = constraint(self.predicted(r), self.percepts[c])
                if reason is not None:
                    why = str(reason) or f"vetoed by {constraint!r}"
                    mask[k] = True
                    self.vetoes.setdefault(r, []).append(
                        Veto(self.active[r].symbol, self.percepts[c].id, why)
                    )
                    break
        return mask

    def pair_score(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Return the pair score of each (row, column) pair."""
        score = self.score
        assert score is not None
        return np.array(
            [
                score(self.predicted(r), self.percepts[c])
                for r, c in zip(rows, cols, strict=True)
            ]
        )


def _outcomes(
    hooks: _PairHooks,
    result: CycleResult,
    accuracy: np.ndarray,
    matched_status: AnchorStatus,
) -> list[TrackOutcome]:
    """Return the outcome of each active anchor once the cycle has assigned."""
    active, percepts, params = hooks.active, hooks.percepts, hooks.params
    d = result.P.shape[1] // 2
    updated_accuracy = position_accuracies(result.P[:, :d, :d], params.epsilon)
    assigned = result.assigned.tolist()
    matched = [i for i, col in enumerate(assigned) if col >= 0]
    matches = dict(
        zip(
            matched,
            matches_from_compiled(
                result.index,
                result.compiled,
                matched,
                [assigned[i] for i in matched],
                [active[i].match for i in matched],
                params.cycle.tnorm,
            ),
            strict=True,
        )
    )
    accuracy_list, updated_list = accuracy.tolist(), updated_accuracy.tolist()
    outcomes = []
    for i in range(len(active)):
        why = tuple(hooks.vetoes.get(i, []))
        col = assigned[i]
        if col < 0:
            outcomes.append(TrackOutcome(hooks.predicted(i), None, why))
            continue
        new = _updated(
            active[i],
            i,
            percepts[col],
            result,
            hooks.dt,
            params,
            matched_status,
            accuracy_list[i],
            updated_list[i],
            matches[i],
        )
        outcomes.append(TrackOutcome(new, percepts[col].id, why))
    return outcomes


def _predicted(
    anchor: Anchor,
    prediction: tuple[np.ndarray, np.ndarray],
    row: int,
    dt: float,
    params: TrackParams,
    accuracy: float,
) -> Anchor:
    """Return the anchor's predicted value (what constraints and scores look at)."""
    state = None
    if anchor.state is not None:
        state = SpatialState.trusted(prediction[0][row], prediction[1][row])
    else:
        accuracy = 0.0
    status = AnchorStatus.PREDICTED
    if anchor.time + dt - anchor.time_grounded > params.obsolete_after:
        status = AnchorStatus.OBSOLETE
    return anchor.evolve(
        params.epsilon,
        state=state,
        time=anchor.time + dt,
        status=status,
        accuracy=accuracy,
    )


def _updated(
    anchor: Anchor,
    row: int,
    percept: Percept,
    result: CycleResult,
    dt: float,
    params: TrackParams,
    status: AnchorStatus,
    predicted_accuracy: float,
    updated_accuracy: float,
    match: MatchResult,
) -> Anchor:
    """Return the anchor combined with the percept the cycle assigned to its row."""
    state, accuracy = None, 0.0
    if anchor.state is not None:
        if percept.position(params.position) is not None:
            state = SpatialState.trusted(result.x[row], result.P[row])
            accuracy = updated_accuracy
        else:  # matched on other attributes only: the position stays predicted
            state = SpatialState.trusted(
                result.predicted_x[row], result.predicted_P[row]
            )
            accuracy = predicted_accuracy
    time = anchor.time + dt
    return anchor.evolve(
        params.epsilon,
        accuracy=accuracy,
        percept=percept,
        signature=merge_signature(anchor.signature, percept),
        state=state,
        time=time,
        time_grounded=time,  # the cycle's time, when the percept was used
        status=status,
        match=match,
    )


def track(
    anchor: Anchor,
    percepts: Sequence[Percept],
    dt: float,
    grounding: Grounding,
    params: TrackParams | None = None,
    constraints: Sequence[Constraint] = (),
) -> TrackOutcome:
    """Track one anchor (seed 001, Fig. 6); see :func:`track_many`."""
    return track_many([anchor], percepts, dt, grounding, params, constraints)[0]
