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
        cov = np.asarray(self.position_cov, dtype=float)
        if cov.shape != (3, 3) or not np.all(np.isfinite(cov)):
            raise ValueError("position_cov must be a finite 3×3 matrix")
        if np.abs(cov - cov.T).max() > 1e-12 or np.linalg.eigvalsh(cov).min() < -1e-12:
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


def diagonal_cov(
    variances: tuple[float, float, float],
) -> tuple[tuple[float, ...], ...]:
    """Return a 3×3 diagonal covariance as nested tuples.

    >>> diagonal_cov((1.0, 2.0, 3.0))[1]
    (0.0, 2.0, 0.0)
    """
    vx, vy, vz = variances
    return ((vx, 0.0, 0.0), (0.0, vy, 0.0), (0.0, 0.0, vz))
