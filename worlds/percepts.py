"""What the sensors emit: percepts that carry measured attributes, never identities."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from enum import Enum

import numpy as np


class Technique(Enum):
    """How a percept was obtained; each technique has its own noise model."""

    MARKER = "marker"
    COLOUR_SEGMENTATION = "colour_segmentation"
    STEREO = "stereo"
    OLFACTION = "olfaction"


class Attributes(Mapping[str, float]):
    """An immutable, hashable, picklable mapping of attribute names to values.

    >>> a = Attributes({"hue": 10.0})
    >>> a["hue"], len(a), a == {"hue": 10.0}
    (10.0, 1, True)
    """

    __slots__ = ("_data",)

    def __init__(self, data: Mapping[str, float]) -> None:
        self._data = {str(k): float(v) for k, v in data.items()}

    def __getitem__(self, key: str) -> float:
        return self._data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __hash__(self) -> int:
        return hash(tuple(sorted(self._data.items())))

    def __repr__(self) -> str:
        return f"Attributes({self._data!r})"

    def __reduce__(self) -> tuple:
        return (Attributes, (self._data,))


#: A point in the robot frame (m): x ahead, y to the left, z up from the floor
#: below the base's centre. Percepts' positions and the arm's points are in it.
RobotPoint = tuple[float, float, float]

#: A percept's measured position in the robot frame (three coordinates, m).
RobotPosition = tuple[float, ...]

#: The 3×3 covariance (m²) of a robot-frame position, row by row.
RobotCovariance = tuple[tuple[float, ...], ...]

#: Coarse shape classes the camera assigns from a region's measured aspect ratio.
SHAPES = ("tall", "compact", "flat", "none")


@dataclass(frozen=True, slots=True)
class Percept:
    """One detection in one sensing cycle, with measured attributes only.

    Attributes:
        percept_id: Fresh for every detection in every cycle; never a body id.
        sensor: Which sensor produced it (``camera``, ``hand_camera``, ``nose``).
        timestamp: World time of the acquisition, in seconds.
        technique: Detection technique (sets the noise level).
        category: The detector that fired (the object class that was requested).
        attributes: Measured values, e.g. ``hue`` (degrees), ``saturation``,
            ``value``, ``width``/``height``/``size`` (m), ``yaw`` (degrees, robot
            frame), ``visible_fraction``, ``distance`` (m), ``label`` (1.0 or 0.0,
            present only when the label was within reading range and facing),
            ``odour_0``… for the nose.
        position: Measured centroid in the robot frame (m).
        position_cov: Covariance of ``position`` (3×3, m², robot frame).
        bbox: Image bounding box ``(u_min, v_min, u_max, v_max)`` or ``None``.
        shape: A coarse shape class from :data:`SHAPES`.

    Raises:
        ValueError: On a non-finite value, a covariance that is not symmetric
            positive semi-definite, or an unknown shape.
    """

    percept_id: int
    sensor: str
    timestamp: float
    technique: Technique
    category: str
    attributes: Mapping[str, float]
    position: RobotPosition
    position_cov: RobotCovariance
    bbox: tuple[int, int, int, int] | None = None
    shape: str = field(default="none")

    def __post_init__(self) -> None:
        if self.percept_id < 0:
            raise ValueError(f"percept_id must be >= 0, got {self.percept_id}")
        if not self.sensor:
            raise ValueError("a percept needs a sensor name")
        if not isinstance(self.technique, Technique):
            raise ValueError(f"technique must be a Technique, got {self.technique!r}")
        if not math.isfinite(self.timestamp):
            raise ValueError(f"timestamp must be finite, got {self.timestamp}")
        if len(self.position) != 3 or not all(map(math.isfinite, self.position)):
            raise ValueError(f"position must be 3 finite numbers, got {self.position}")
        for key, value in self.attributes.items():
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"attribute {key!r} is not finite: {value}")
        if not _finite_3x3(self.position_cov):
            raise ValueError("position_cov must be a finite 3×3 matrix")
        if not symmetric_psd(self.position_cov):
            raise ValueError("position_cov must be symmetric positive semi-definite")
        if self.shape not in SHAPES:
            raise ValueError(f"shape must be one of {SHAPES}, got {self.shape!r}")
        if self.bbox is not None and (
            len(self.bbox) != 4
            or self.bbox[0] > self.bbox[2]
            or self.bbox[1] > self.bbox[3]
        ):
            raise ValueError(f"bbox must be (u_min, v_min, u_max, v_max): {self.bbox}")
        # Freeze the mapping so a percept cannot be edited after the fact.
        object.__setattr__(self, "attributes", Attributes(self.attributes))


def _finite_3x3(cov: RobotCovariance) -> bool:
    """Say whether a covariance is three rows of three finite numbers."""
    try:
        return len(cov) == 3 and all(
            len(row) == 3 and all(map(math.isfinite, row)) for row in cov
        )
    except TypeError:  # not numbers, or not rows
        return False


def symmetric_psd(cov: RobotCovariance, tol: float = 1e-12) -> bool:
    """Say whether a finite 3×3 matrix is symmetric positive semi-definite.

    Symmetric within ``tol``, and no eigenvalue below ``-tol``. A matrix whose
    seven principal minors are all positive is positive definite (Sylvester's
    criterion), which settles most covariances without an eigen-decomposition;
    the others (singular or nearly so, or indefinite) go to ``eigvalsh``.

    >>> symmetric_psd(((2.0, 1.0, 0.0), (1.0, 2.0, 0.0), (0.0, 0.0, 1.0)))
    True
    >>> symmetric_psd(((1.0, 2.0, 0.0), (2.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
    False
    >>> symmetric_psd(((1.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
    True
    """
    (a, b, c), (d, e, f), (g, h, i) = cov
    if abs(b - d) > tol or abs(c - g) > tol or abs(f - h) > tol:
        return False
    if (
        a > 0.0
        and e > 0.0
        and i > 0.0
        and a * e - b * b > 0.0
        and a * i - c * c > 0.0
        and e * i - f * f > 0.0
        and a * (e * i - f * f) - b * (b * i - f * c) + c * (b * f - e * c) > 0.0
    ):
        return True
    return bool(np.linalg.eigvalsh(np.asarray(cov, dtype=float)).min() >= -tol)


def diagonal_cov(
    variances: tuple[float, float, float],
) -> tuple[tuple[float, ...], ...]:
    """Return a 3×3 diagonal covariance as nested tuples.

    >>> diagonal_cov((1.0, 2.0, 3.0))[1]
    (0.0, 2.0, 0.0)
    """
    vx, vy, vz = variances
    return ((vx, 0.0, 0.0), (0.0, vy, 0.0), (0.0, 0.0, vz))
