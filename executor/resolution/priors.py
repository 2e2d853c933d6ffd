"""Where the resolver looks for a symbol's object: spatial priors and gates.

Find takes a symbol's expected position as a prior (:class:`Expected`: a point
with its own σ, :data:`PRIOR_STD` unless given, or a :class:`Region`), mode
``none`` re-detects near where the symbol was anchored (:func:`near_prior`), and
Reacquire after a robot move widens the prediction to at least :data:`MOVED_STD`
(:func:`after_move`). Pure functions of anchors, percepts and parameters.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

import anchoring
from anchoring.cycle import predict_states

#: Per-axis standard deviation (m) of an expected position: the world model's prior
#: error (0.15 m in the suitcase world) and the offset between an object's centre and
#: the centroid of its visible surface, which the camera measures (~0.1 m).
PRIOR_STD = 0.2

#: Per-axis standard deviation (m) added to a believed position once the robot has
#: moved since the object was seen: odometry drift over a move of a few metres
#: (2 cm/m, about 1 degree of heading at 1-3 m range) and the change of viewpoint
#: (from 3 m away the camera sees the front face, from 1 m also the top: the
#: measured centroid moves by up to ~0.15 m).
MOVED_STD = 0.1

#: Probability that a position gate keeps the right object.
GATE_PROBABILITY = 0.99


def after_move(
    hook: anchoring.SymbolicPrediction | None, accel_std: float
) -> anchoring.SymbolicPrediction:
    """Return Reacquire's prediction after a robot move.

    The hook's prediction if it makes one, else the constant-velocity one
    (``accel_std`` as Reacquire's), its position covariance at least
    :data:`MOVED_STD` along every axis (:func:`floored`). Measured in the
    suitcase world (20 seeds): after ``gonear`` the same case is seen up to 0.21 m
    from its anchor (0.13 m of it in height), where the anchor's and the
    detection's covariances (~3 cm each) gated it out; a look-alike is at least
    0.7 m away, outside the widened gate (~0.4 m).
    """

    def predict(
        anchor: anchoring.Anchor, elapsed: float
    ) -> tuple[np.ndarray, np.ndarray] | None:
        guess = None if hook is None else hook(anchor, elapsed)
        if guess is None:
            if anchor.state is None:
                return None
            x, P = predict_states(
                anchor.state.x[None], anchor.state.P[None], elapsed, accel_std
            )
            d = anchor.state.dim
            guess = (x[0, :d], P[0, :d, :d])
        return np.asarray(guess[0], dtype=float), floored(guess[1])

    return predict


def near_prior(anchor: anchoring.Anchor) -> anchoring.SpatialPrior | None:
    """Return the planar prior "where the anchor places its object", or None.

    Its covariance is the anchor's, at least :data:`MOVED_STD` along every axis
    (the robot may have moved since); only (x, y) are compared, since the height of a region's
    centroid changes with the viewpoint.
    """
    if anchor.position is None or anchor.state is None:
        return None
    cov = floored(anchor.state.P[:2, :2])
    return anchoring.SpatialPrior(anchor.position[:2], cov, GATE_PROBABILITY)


@dataclass(frozen=True, slots=True)
class Region:
    """An axis-aligned rectangle of the believed world frame: "somewhere on the table".

    As a prior it is the Gaussian of a uniform spread over the rectangle (per
    axis σ² = w² / 12) widened by the offset of a visible surface's centroid
    (:data:`MOVED_STD`): its 99% gate holds the whole rectangle.

    Attributes:
        low: The corner of least x and y (m).
        high: The corner of greatest x and y (m).

    Raises:
        ValueError: If a coordinate is not finite or ``high`` is below ``low``.

    >>> Region((1.0, -0.5), (2.0, 0.5)).centre
    (1.5, 0.0)
    """

    low: tuple[float, float]
    high: tuple[float, float]

    def __post_init__(self) -> None:
        low = tuple(float(v) for v in self.low)
        high = tuple(float(v) for v in self.high)
        if len(low) != 2 or len(high) != 2:
            raise ValueError(
                f"a region has two corners (x, y), got {self.low, self.high}"
            )
        if not all(math.isfinite(v) for v in (*low, *high)):
            raise ValueError(f"a region's corners must be finite, got {low, high}")
        if high[0] < low[0] or high[1] < low[1]:
            raise ValueError(f"a region's high corner {high} is below its low {low}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    @property
    def centre(self) -> tuple[float, float]:
        """Return the rectangle's centre."""
        return (
            (self.low[0] + self.high[0]) / 2.0,
            (self.low[1] + self.high[1]) / 2.0,
        )


@dataclass(frozen=True, slots=True)
class Expected:
    """Where a symbol's object is expected: a hint for Find, never a hard gate.

    Find takes the matching percepts inside the prior's gate first, nearest
    first (so look-alikes are told apart by where each is expected); a match
    outside the gate is still taken when no other symbol's description fits it
    as well. Not in view, the robot turns toward ``mean``.

    Attributes:
        mean: The expected (x, y), believed world frame (m).
        cov: Its 2×2 covariance (m²).

    Raises:
        ValueError: If the mean is not a finite point or the covariance not
            positive definite.

    >>> Expected.of((1.0, 2.0)).sigma
    0.2
    >>> Expected.of(((1.0, 2.0), 0.5)).sigma
    0.5
    >>> round(Expected.of(Region((1.0, -0.5), (2.0, 0.5))).sigma, 3)
    0.306
    """

    mean: tuple[float, float]
    cov: tuple[tuple[float, float], tuple[float, float]]

    def __post_init__(self) -> None:
        mean = tuple(float(v) for v in self.mean)
        if len(mean) != 2 or not all(math.isfinite(v) for v in mean):
            raise ValueError(
                f"an expected position is a finite (x, y), got {self.mean}"
            )
        cov = np.asarray(self.cov, dtype=float)
        if cov.shape != (2, 2) or not np.all(np.isfinite(cov)):
            raise ValueError(
                f"an expected position's covariance is 2×2, got {self.cov}"
            )
        if not np.allclose(cov, cov.T) or np.linalg.eigvalsh(cov).min() <= 0.0:
            raise ValueError(
                f"an expected position's covariance must be positive definite: {self.cov}"
            )
        object.__setattr__(self, "mean", mean)
        object.__setattr__(
            self, "cov", tuple(tuple(float(v) for v in row) for row in cov)
        )

    @classmethod
    def of(cls, value: object) -> Expected:
        """Return the prior a user gave: ``(x, y)``, ``((x, y), σ)`` or a :class:`Region`.

        A bare point has σ :data:`PRIOR_STD` per axis.

        Raises:
            ValueError: Naming what was given, if it is none of these.
        """
        if isinstance(value, Expected):
            return value
        if isinstance(value, Region):
            (x0, y0), (x1, y1) = value.low, value.high
            # a uniform spread over the rectangle, σ² = w² / 12, and the centroid offset
            vx = (x1 - x0) ** 2 / 12.0 + MOVED_STD**2
            vy = (y1 - y0) ** 2 / 12.0 + MOVED_STD**2
            return cls(value.centre, ((vx, 0.0), (0.0, vy)))
        point, sigma = _point_and_sigma(value)
        if not (math.isfinite(sigma) and sigma > 0.0):
            raise ValueError(f"an expected position's sigma must be > 0, got {sigma}")
        variance = sigma**2
        return cls(point, ((variance, 0.0), (0.0, variance)))

    @property
    def sigma(self) -> float:
        """Return the largest per-axis standard deviation (m)."""
        return float(math.sqrt(max(self.cov[0][0], self.cov[1][1])))

    def prior(self) -> anchoring.SpatialPrior:
        """Return Find's spatial prior of this expectation."""
        return anchoring.SpatialPrior(
            np.asarray(self.mean), np.asarray(self.cov), GATE_PROBABILITY
        )

    def describe(self) -> str:
        """Return the expectation for a message.

        >>> Expected.of(((1.0, 2.0), 0.5)).describe()
        'expected near (1.00, 2.00), sigma 0.50 m'
        """
        return (
            f"expected near ({self.mean[0]:.2f}, {self.mean[1]:.2f}), "
            f"sigma {self.sigma:.2f} m"
        )


def _point_and_sigma(value: object) -> tuple[tuple[float, float], float]:
    """Return the point and σ of ``(x, y)`` (σ :data:`PRIOR_STD`) or ``((x, y), σ)``.

    >>> _point_and_sigma(((1, 2), 0.5)), _point_and_sigma((1, 2))
    (((1.0, 2.0), 0.5), ((1.0, 2.0), 0.2))

    Raises:
        ValueError: If ``value`` is neither.
    """
    try:
        items = list(value)  # type: ignore[call-overload]
        if len(items) == 2 and not isinstance(items[0], int | float | np.number):
            point, sigma = list(items[0]), float(items[1])
        else:
            point, sigma = items, PRIOR_STD
        if len(point) != 2:
            raise ValueError
        return (float(point[0]), float(point[1])), sigma
    except (TypeError, ValueError):
        raise ValueError(
            f"an expected position is (x, y), ((x, y), sigma) or a Region, got {value!r}"
        ) from None


def expected_all(values: Mapping[str, object]) -> dict[str, Expected]:
    """Return symbol -> :class:`Expected` of the priors a user or a world gave.

    Raises:
        ValueError: Naming the symbol whose prior is malformed.
    """
    out = {}
    for symbol, value in values.items():
        try:
            out[symbol] = Expected.of(value)
        except ValueError as error:
            raise ValueError(f"expected[{symbol!r}]: {error}") from None
    return out


def floored(cov: np.ndarray, std: float = MOVED_STD) -> np.ndarray:
    """Return ``cov`` with every variance along its principal axes at least std².

    A floor, not a sum: reacquiring again and again at one time does not widen
    the prediction further (a failed Reacquire keeps the prediction).

    >>> floored(np.diag([0.001, 0.04]), 0.1).round(3).tolist()
    [[0.01, 0.0], [0.0, 0.04]]
    """
    w, V = np.linalg.eigh(np.asarray(cov, dtype=float))
    return (V * np.maximum(w, std**2)) @ V.T  # V max(Λ, σ²) Vᵀ


def distance2(
    prior: anchoring.SpatialPrior,
    percept: anchoring.Percept,
    params: anchoring.FindParams,
) -> float:
    """Return the percept's d² to the prior (infinite without a position)."""
    position = percept.position(params.position)
    if position is None:
        return math.inf
    return prior.distance2(position, position_covariance(percept, params))


def position_covariance(
    percept: anchoring.Percept, params: anchoring.FindParams
) -> np.ndarray:
    """Return the percept's position covariance (Find's default if it has none)."""
    position = percept.position(params.position)
    size = 3 if position is None else position.size
    cov = percept.covariances.get(params.position)
    if cov is None:
        return np.eye(size) * params.default_position_std**2
    return np.asarray(cov)
