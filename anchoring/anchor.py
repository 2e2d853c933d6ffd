"""Anchors: the symbol, the last percept, the signature, the accuracy, the status.

Seed 001, Definition 1: an anchor is a partial function from time to triples
(symbol, percept, signature). Seed 000, Definition 1 adds an accuracy component
α_acc in [0, 1]. An :class:`Anchor` is one value of that function (immutable; every
transition returns a new one) and an :class:`AnchorTimeline` is the function itself:
the values an anchor took, queryable by time, undefined before it was grounded.
"""

from __future__ import annotations

import bisect
import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from types import MappingProxyType

import numpy as np
from scipy.special import erf

from anchoring.description import SymbolicDescription
from anchoring.matching import MatchResult
from anchoring.percept import AttributeValue, Percept

#: Default tolerance ε (m) of the accuracy P(|O - μ| < ε) (seed 000, Eq. 1).
DEFAULT_EPSILON = 0.01


class AnchorStatus(enum.Enum):
    """Where an anchor's current signature comes from."""

    GROUNDED = "grounded"  # created or re-established from a percept (Find, Reacquire)
    TRACKED = "tracked"  # updated with a matching percept by Track
    PREDICTED = "predicted"  # no acceptable percept: signature from prediction only
    OBSOLETE = "obsolete"  # unseen too long, or invalidated: not to be acted upon


def position_accuracy(cov: np.ndarray, epsilon: float = DEFAULT_EPSILON) -> float:
    """Return α_acc = P(|O - μ| < ε) per axis for O ~ N(μ, cov) (seed 000, Eq. 1).

    Each axis contributes P(|O_i - μ_i| < ε) = erf(ε / (σ_i √2)); the axes are
    multiplied, i.e. the correlations of ``cov`` are ignored (exact for a diagonal
    covariance, the box [μ - ε, μ + ε]^d otherwise).

    Args:
        cov: Position covariance (d, d).
        epsilon: Allowed inaccuracy ε in metres, > 0.

    Returns:
        The accuracy in [0, 1].

    Raises:
        ValueError: If ``epsilon`` is not positive.

    >>> round(position_accuracy(np.diag([0.01**2, 0.01**2])), 4)
    0.4661
    >>> position_accuracy(np.zeros((2, 2)))
    1.0
    """
    return float(position_accuracies(np.asarray(cov, dtype=float), epsilon))


def position_accuracies(
    cov: np.ndarray, epsilon: float = DEFAULT_EPSILON
) -> np.ndarray:
    """Return :func:`position_accuracy` for stacked covariances (..., d, d).

    >>> position_accuracies(np.stack([np.eye(2) * 1e-8, np.eye(2)])).round(3).tolist()
    [1.0, 0.0]
    """
    if not (np.isfinite(epsilon) and epsilon > 0):
        raise ValueError(f"epsilon must be positive, got {epsilon}")
    variance = np.maximum(np.diagonal(cov, axis1=-2, axis2=-1), 0.0)
    # erf(ε / (σ √2)) with σ = 0 is erf(inf) = 1: a perfectly known axis
    with np.errstate(divide="ignore"):
        per_axis = erf(epsilon / np.sqrt(2.0 * variance))
    return np.prod(per_axis, axis=-1)  # α = Π_i erf(ε / (σ_i √2))


def check_covariances(P: np.ndarray, what: str = "state covariance") -> None:
    """Check stacked covariances are finite, symmetric and PSD, in one batched call.

    Raises:
        ValueError: Naming the first offending index.
    """
    scale = np.maximum(1.0, np.abs(P).max(axis=(-2, -1)))
    bad = ~np.isfinite(P).all(axis=(-2, -1))
    bad |= (np.abs(P - np.swapaxes(P, -1, -2)).max(axis=(-2, -1))) > 1e-9 * scale
    if not bad.any():
        # λ_min(P) >= -tol  <=>  P + tol I is positive definite: one batched
        # Cholesky, several times cheaper than the eigenvalues, which are computed
        # only to name the offender (or settle a case on the rounding boundary).
        tol = 1e-9 * scale
        try:
            np.linalg.cholesky(P + tol[..., None, None] * np.eye(P.shape[-1]))
        except np.linalg.LinAlgError:
            bad |= np.linalg.eigvalsh(P)[..., 0] < -tol
    if bad.any():
        index = int(np.flatnonzero(bad.ravel())[0])
        raise ValueError(f"{what} {index} is not finite, symmetric and PSD")


@dataclass(frozen=True, slots=True, eq=False)
class SpatialState:
    """Position and velocity with their covariance (constant-velocity model).

    Attributes:
        x: State [position, velocity], size 2d with d in {2, 3}.
        P: State covariance (2d, 2d), symmetric positive semi-definite.
    """

    x: np.ndarray
    P: np.ndarray

    def __post_init__(self) -> None:
        x = np.array(self.x, dtype=float)
        P = np.array(self.P, dtype=float)
        if x.ndim != 1 or x.size not in (4, 6):
            raise ValueError(
                f"state must be [position, velocity] in 2D/3D, got {x.shape}"
            )
        if P.shape != (x.size, x.size):
            raise ValueError(
                f"state covariance must be {x.size}x{x.size}, got {P.shape}"
            )
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(P))):
            raise ValueError("state or covariance holds NaN or infinite values")
        if not np.allclose(P, P.T, atol=1e-9 * max(1.0, float(np.abs(P).max()))):
            raise ValueError("state covariance is not symmetric")
        if np.linalg.eigvalsh(P).min() < -1e-9 * max(1.0, float(np.abs(P).max())):
            raise ValueError("state covariance is not positive semi-definite")
        x.setflags(write=False)
        P.setflags(write=False)
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "P", P)

    @classmethod
    def trusted(cls, x: np.ndarray, P: np.ndarray) -> SpatialState:
        """Build a state without re-checking it.

        Only for filter outputs whose whole batch was checked with
        :func:`check_covariances`; everything else goes through the constructor.
        """
        state = object.__new__(cls)
        x, P = np.array(x, dtype=float), np.array(P, dtype=float)
        x.setflags(write=False)
        P.setflags(write=False)
        object.__setattr__(state, "x", x)
        object.__setattr__(state, "P", P)
        return state

    @property
    def dim(self) -> int:
        """Return the spatial dimension."""
        return self.x.size // 2

    @property
    def position(self) -> np.ndarray:
        """Return the position estimate."""
        return self.x[: self.dim]

    @property
    def velocity(self) -> np.ndarray:
        """Return the velocity estimate."""
        return self.x[self.dim :]

    @property
    def position_cov(self) -> np.ndarray:
        """Return the covariance of the position estimate."""
        return self.P[: self.dim, : self.dim]


@dataclass(frozen=True, slots=True, eq=False)
class Anchor:
    """One value of an anchor: what the system believes about one object at one time.

    Attributes:
        symbol: The individual symbol, e.g. ``"cup-22"``.
        description: Its symbolic description.
        percept: The last percept matched to it (None if created by prediction).
        signature: Best current estimate of every attribute (last observed value;
            attributes not seen in a later percept are remembered, not forgotten).
            The spatial attribute is kept in ``state`` and mirrored here.
        state: Spatial state with covariance, or None if no position was perceived.
        time: Time of this value.
        time_grounded: Time of the last percept-based grounding or update.
        status: Where the signature comes from.
        accuracy: α_acc in [0, 1] (seed 000, Definition 1), from the position
            covariance; 0 without a spatial state.
        match: The degree interval of the description on the last percept.
    """

    symbol: str
    description: SymbolicDescription
    percept: Percept | None
    signature: Mapping[str, AttributeValue]
    state: SpatialState | None
    time: float
    time_grounded: float
    status: AnchorStatus
    accuracy: float = 0.0
    match: MatchResult | None = None
    position_name: str = field(default="position")

    def __post_init__(self) -> None:
        if not isinstance(self.symbol, str) or not self.symbol:
            raise ValueError("an anchor needs a non-empty symbol")
        if not isinstance(self.status, AnchorStatus):
            raise TypeError(f"status must be an AnchorStatus, got {self.status!r}")
        # math.isfinite: a tenth of np.isfinite's cost on a number, and an anchor
        # value is built per anchor per cycle.
        if not (math.isfinite(self.time) and math.isfinite(self.time_grounded)):
            raise ValueError("anchor times must be finite")
        if self.time_grounded > self.time:
            raise ValueError(
                f"anchor {self.symbol}: grounded at {self.time_grounded} "
                f"after {self.time}"
            )
        if not 0.0 <= self.accuracy <= 1.0:
            raise ValueError(f"accuracy must be in [0, 1], got {self.accuracy}")
        signature = dict(self.signature)
        if self.state is not None:
            signature[self.position_name] = self.state.position
        object.__setattr__(self, "signature", MappingProxyType(signature))

    @property
    def position(self) -> np.ndarray | None:
        """Return the estimated position, or None."""
        return None if self.state is None else self.state.position

    @property
    def unseen_for(self) -> float:
        """Return how long the anchor has gone without a matching percept."""
        return self.time - self.time_grounded

    def evolve(self, epsilon: float = DEFAULT_EPSILON, **changes: object) -> Anchor:
        """Return a copy with ``changes`` applied and the accuracy recomputed with ε.

        An ``accuracy`` among the changes (computed in batch by the caller) is used
        as given.
        """
        if "accuracy" not in changes:
            state = changes.get("state", self.state)
            changes["accuracy"] = accuracy_of(state, epsilon)  # type: ignore[arg-type]
        # Direct construction: dataclasses.replace costs several times more, and
        # Track builds one value per anchor per cycle.
        values = {name: getattr(self, name) for name in _ANCHOR_FIELDS}
        values.update(changes)
        return Anchor(**values)  # type: ignore[arg-type]


_ANCHOR_FIELDS = tuple(f.name for f in fields(Anchor))


def accuracy_of(state: SpatialState | None, epsilon: float = DEFAULT_EPSILON) -> float:
    """Return the accuracy of a spatial state (0 without one)."""
    return 0.0 if state is None else position_accuracy(state.position_cov, epsilon)


def merge_signature(
    old: Mapping[str, AttributeValue], percept: Percept
) -> dict[str, AttributeValue]:
    """Return the old signature overwritten by every attribute the percept observed."""
    merged = dict(old)
    merged.update(percept.attributes)
    return merged


class AnchorTimeline:
    """The anchor as a partial function of time: every value it took, in time order."""

    def __init__(self, symbol: str) -> None:
        self.symbol = symbol
        self._times: list[float] = []
        self._values: list[Anchor] = []

    def append(self, anchor: Anchor) -> None:
        """Record a new value.

        Raises:
            ValueError: If the anchor is for another symbol or goes back in time.
        """
        if anchor.symbol != self.symbol:
            raise ValueError(f"timeline of {self.symbol} cannot hold {anchor.symbol}")
        if self._times and anchor.time < self._times[-1]:
            raise ValueError(
                f"anchor {self.symbol}: time {anchor.time} before {self._times[-1]}"
            )
        self._times.append(anchor.time)
        self._values.append(anchor)

    def at(self, t: float) -> Anchor | None:
        """Return the value in force at time ``t``, or None where undefined.

        The function is undefined before the first grounding and after the anchor
        became obsolete.
        """
        i = bisect.bisect_right(self._times, t) - 1
        if i < 0:
            return None
        value = self._values[i]
        return None if value.status is AnchorStatus.OBSOLETE else value

    @property
    def latest(self) -> Anchor | None:
        """Return the most recent value, or None if the timeline is empty."""
        return self._values[-1] if self._values else None

    def __len__(self) -> int:
        return len(self._values)

    def __iter__(self):
        return iter(self._values)
