"""The range to a target, measured from fresh images, and what it says of "near".

The head camera measures where an object stands relative to the robot; the
executor keeps its percepts in the believed world frame by the believed pose,
so the distance from that pose to a percept is the distance the camera
measured, whatever the pose's own error. Averaged over a few images, the range
is known only as well as the images' covariances allow: :func:`measured_range`
returns it with its standard deviation along the line of sight, and
:class:`Range` says whether it supports standing within a tolerance of a
stand-off distance, contradicts it, or cannot decide.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: One-sided standard deviations between a measured range and the tolerance's
#: edge for the range to decide (about 98% one-sided for a Gaussian).
RANGE_Z = 2.0


@dataclass(frozen=True, slots=True)
class Range:
    """A measured distance to a target and its standard deviation.

    Attributes:
        metres: The distance from the robot to the mean of the sightings (m).
        sigma: Its standard deviation along the line of sight (m).

    Raises:
        ValueError: If either is negative or not finite.

    >>> Range(1.42, 0.07).supports(1.15, 0.3), Range(1.42, 0.07).denies(1.15, 0.3)
    (False, False)
    >>> Range(1.20, 0.02).supports(1.15, 0.3), Range(1.70, 0.05).denies(1.15, 0.3)
    (True, True)
    """

    metres: float
    sigma: float

    def __post_init__(self) -> None:
        for value in (self.metres, self.sigma):
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"a range needs finite values >= 0, got {value}")

    def supports(self, standoff: float, tolerance: float, z: float = RANGE_Z) -> bool:
        """Return whether the robot surely stands within ``tolerance`` of ``standoff``.

        The far side counts with its uncertainty: the range plus ``z`` sigma is
        at most the stand-off plus the tolerance. The near side is the point
        estimate's (standing too close leaves the robot before the target).
        """
        return (
            self.metres + z * self.sigma <= standoff + tolerance
            and self.metres >= standoff - tolerance
        )

    def denies(self, standoff: float, tolerance: float, z: float = RANGE_Z) -> bool:
        """Return whether the robot surely stands beyond ``tolerance`` of ``standoff``."""
        return self.metres - z * self.sigma > standoff + tolerance


def measured_range(
    points: np.ndarray, covs: np.ndarray, origin: tuple[float, float]
) -> Range:
    """Return the range from ``origin`` to the mean of planar sightings.

    The sightings are independent: the mean's covariance is ``Σᵢ Σᵢ / n²``,
    and the range's variance is that covariance along the unit line of sight
    ``u`` from ``origin`` to the mean, ``uᵀ Σ u``.

    Args:
        points: Sightings, ``(n, 2)`` (m).
        covs: Their covariances, ``(n, 2, 2)`` (m²).
        origin: Where the robot stands (the same frame).

    >>> r = measured_range(np.array([[1.0, 0.0], [1.2, 0.0]]),
    ...                    np.stack([np.diag([0.02, 0.01])] * 2), (0.0, 0.0))
    >>> round(r.metres, 3), round(r.sigma, 3)
    (1.1, 0.1)
    """
    n = len(points)
    mean = points.mean(axis=0)
    line = mean - np.asarray(origin, dtype=float)
    metres = float(np.hypot(line[0], line[1]))
    cov = covs.sum(axis=0) / n**2  # Σ = Σᵢ Σᵢ / n²
    u = line / metres if metres > 0.0 else np.array([1.0, 0.0])
    variance = float(u @ cov @ u)  # σ² = uᵀ Σ u
    return Range(metres, math.sqrt(max(variance, 0.0)))
