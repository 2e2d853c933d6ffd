"""Where a car on its road can be, seen from where it was last seen.

A car drives along its road: in ``dt`` seconds it moves at most ``max_speed · dt``
along it and ``max_lateral_speed · dt`` across it (a lane change, a swerve). A
percept that would have the car move farther than that since the last percept
its anchor was grounded on is not that car. :func:`displacement` measures the
move in the road's own axes, and the Mahalanobis distance of its excess over those
bounds, which :meth:`Displacement.beyond` tests.

The test is *relative*: it compares two percepts, both in the robot's believed
(odometry) frame, rather than placing one percept against the map. The map is in
the world frame, and the believed frame drifts from it: at noise ×4 a car on its
road is seen up to about 5 m off it, late in a run. Both percepts carry the same
drift, up to what the robot flew between them, so their difference does not. The
uncertainty of the difference is the two percepts' measured covariances plus, for
each, ``placement_sd``: the centroid of a car's region moves with what shows of
the car (cut by the image border or the bridge, its sides seen off-nadir), which
the detector's covariance does not say.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import anchoring
from executor.scenarios.traffic.checks import require_positive

#: χ²(2) at 0.999: a displacement beyond the bounds by more than this (squared
#: Mahalanobis distance) is not a car's.
GATE = 13.82


@dataclass(frozen=True, slots=True)
class CarMotion:
    """How far a car on its road can move, and how well two sightings place it.

    Attributes:
        max_speed: The fastest a car drives along a road (m/s; 20 m/s is
            72 km/h, above an urban limit of 50 km/h).
        max_lateral_speed: The fastest a car moves across its road (m/s; a
            lane change crosses 3.5 m in two seconds or more).
        placement_sd: Standard deviation of a car region's centroid beyond the
            detector's covariance, per axis (m).
        gate: Squared Mahalanobis distance of the excess above which the move
            is refused.

    Raises:
        ValueError: If a value is not finite and > 0.

    >>> CarMotion().max_speed
    20.0
    """

    max_speed: float = 20.0
    max_lateral_speed: float = 2.0
    placement_sd: float = 0.5
    gate: float = GATE

    def __post_init__(self) -> None:
        require_positive(self, "max_speed", "max_lateral_speed", "placement_sd", "gate")


@dataclass(frozen=True, slots=True)
class Displacement:
    """The move from one sighting of a car to another, in the road's axes.

    Attributes:
        dt: Seconds between the two sightings (> 0).
        along: Distance along the road (m, signed: + in the road's direction).
        across: Distance across it (m, signed: + to the road's left).
        excess: Squared Mahalanobis distance of the move beyond what a car can
            do in ``dt`` (0 when it could).
    """

    dt: float
    along: float
    across: float
    excess: float

    def beyond(self, motion: CarMotion) -> bool:
        """Return True if no car moving within ``motion`` makes this move."""
        return self.excess > motion.gate


def displacement(
    direction: np.ndarray,
    seen: anchoring.Percept,
    percept: anchoring.Percept,
    motion: CarMotion,
) -> Displacement | None:
    """Return the move from ``seen`` to ``percept`` of a car on a road.

    The axes are the road's ``direction`` (a unit (x, y) vector) where ``seen``
    lies, and its normal. The excess over the bounds is
    ``e_s = max(|Δs| − v dt, 0)`` along and ``e_n = max(|Δn| − w dt, 0)``
    across, weighed by the variance of the difference in each axis:
    ``d² = e_s² / σ_s² + e_n² / σ_n²`` with
    ``σ² = uᵀ (Σ_seen + Σ_percept) u + 2 placement_sd²``.

    Returns:
        The move, or None when either percept has no position or ``percept``
        is not later than ``seen`` (a percept of the same instant is left to
        the other tests).

    >>> def car(pid, t, x, y):
    ...     return anchoring.Percept(pid, "camera", t, {
    ...         anchoring.POSITION: np.array([x, y, 0.0])},
    ...         {anchoring.POSITION: np.eye(3) * 0.01})
    >>> east = np.array([1.0, 0.0])
    >>> move = displacement(east, car("a", 0.0, -31.3, -0.1),
    ...                     car("b", 0.6, -15.4, -4.3), CarMotion())
    >>> round(move.along, 1), round(move.across, 1), move.beyond(CarMotion())
    (15.9, -4.2, True)
    >>> displacement(east, car("a", 0.0, -31.3, -0.1),
    ...              car("b", 0.6, -28.3, 0.2), CarMotion()).excess
    0.0
    """
    p0, p1 = seen.position(), percept.position()
    dt = percept.timestamp - seen.timestamp
    if p0 is None or p1 is None or not dt > 0.0:
        return None
    d = np.asarray(direction, dtype=float)[:2]
    n = np.array([-d[1], d[0]])
    delta = np.asarray(p1[:2], float) - np.asarray(p0[:2], float)
    along, across = float(delta @ d), float(delta @ n)
    cov = _planar(seen) + _planar(percept)
    floor = 2.0 * motion.placement_sd**2
    var_s = float(d @ cov @ d) + floor  # σ_s² = dᵀ Σ d + 2 σ_place²
    var_n = float(n @ cov @ n) + floor
    e_s = max(abs(along) - motion.max_speed * dt, 0.0)
    e_n = max(abs(across) - motion.max_lateral_speed * dt, 0.0)
    excess = e_s * e_s / var_s + e_n * e_n / var_n  # d² = e_s²/σ_s² + e_n²/σ_n²
    return Displacement(dt, along, across, excess)


def _planar(percept: anchoring.Percept) -> np.ndarray:
    """Return the percept's (x, y) position covariance (zeros if it has none)."""
    cov = percept.covariances.get(anchoring.POSITION)
    if cov is None:
        return np.zeros((2, 2))
    return np.asarray(cov, dtype=float)[:2, :2]
