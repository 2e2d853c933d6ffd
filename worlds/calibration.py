"""The pixel detector's calibrated uncertainty: measured error against truth, by distance.

The table (``worlds/detector_calibration.json``, written by ``anchorplan
experiment detector``) holds, per world, sensor and class, and per distance bin
(the measured distance from the camera to the region's centroid): the mean and
the variance of the position error along the camera's ray seen from above
(``range``, horizontal), across it (``lateral``, horizontal) and vertically
(``up``), and the
variance of the measured yaw (deg²) and of the relative size error. A percept's
position is its measured centroid corrected by the bin's mean error (the visible
surface lies in front of the object's centre), and its covariance is
``R diag(σ²_range, σ²_lateral, σ²_up) Rᵀ`` with ``R`` the ray-aligned axes
(:func:`ray_axes`) in the robot frame.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: The shipped table.
CALIBRATION_FILE = Path(__file__).with_name("detector_calibration.json")

#: Upper edges of the distance bins (m); the last bin is open.
DISTANCE_BINS: tuple[float, ...] = (0.6, 1.0, 1.5, 2.0, 2.75, 3.5, 5.0, 10.0, 38.0)

#: The key suffix of a class's regions cut by the image border (their centroid is
#: the visible part's): ``world/sensor/class/cut``.
CUT = "/cut"

#: A bin needs this many errors; with fewer, the nearest bin with enough is used.
MIN_SAMPLES = 8


def ray_axes(eye: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Return the ray-aligned axes (columns range, lateral, up) at a point.

    Range is the horizontal direction from the camera to the point (robot x
    when the point lies nearly straight below or above the camera), lateral is
    horizontal and perpendicular to it, up is the world's vertical. The
    vertical axis is kept apart because the largest offset, between the
    visible surface and the object's centre, is partly vertical.

    >>> (ray_axes(np.zeros(3), np.array([2.0, 0.0, -1.0])) + 0.0).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    return ray_axes_many(
        np.asarray(eye, dtype=float), np.asarray([point], dtype=float)
    )[0]


def ray_axes_many(eye: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Return :func:`ray_axes` at many points at once (n×3×3).

    >>> (ray_axes_many(np.zeros(3), np.array([[0.0, 2.0, 0.0]]))[0] + 0.0).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    r = np.asarray(points, dtype=float) - np.asarray(eye, dtype=float)
    horizontal = np.linalg.norm(r[:, :2], axis=1)
    steep = horizontal < 0.3 * np.linalg.norm(r, axis=1)
    rh = np.zeros_like(r)
    rh[:, :2] = r[:, :2] / np.maximum(horizontal, 1e-12)[:, None]
    rh[steep] = (1.0, 0.0, 0.0)
    lateral = np.stack([-rh[:, 1], rh[:, 0], np.zeros(len(r))], axis=1)  # ẑ × r_h
    up = np.broadcast_to(np.array([0.0, 0.0, 1.0]), r.shape)
    return np.stack([rh, lateral, up], axis=2)


def touches_border(bbox: np.ndarray, config: object) -> bool:
    """Say whether a region's box touches the image border (the region is cut).

    >>> from worlds.camera import CameraConfig
    >>> touches_border(np.array([0, 5, 9, 9]), CameraConfig())
    True
    """
    width, height = config.width, config.height  # type: ignore[attr-defined]
    u0, v0, u1, v1 = (int(b) for b in bbox)
    return u0 <= 0 or v0 <= 0 or u1 >= width - 1 or v1 >= height - 1


def distance_bin(distance: float) -> int:
    """Return the index of the distance bin a measured distance falls in.

    >>> distance_bin(0.3), distance_bin(1.2), distance_bin(100.0)
    (0, 2, 9)
    """
    for i, edge in enumerate(DISTANCE_BINS):
        if distance <= edge:
            return i
    return len(DISTANCE_BINS)


@dataclass(frozen=True, slots=True)
class ErrorBin:
    """The calibrated error of one class at one distance bin.

    Attributes:
        count: Errors measured.
        bias: Mean position error (range, lateral, up), m.
        var: Position error variance (range, lateral, up), m².
        yaw_var: Variance of the measured yaw (deg², mod 180).
        size_var: Variance of the relative size error.
    """

    count: int
    bias: tuple[float, float, float]
    var: tuple[float, float, float]
    yaw_var: float
    size_var: float

    def __post_init__(self) -> None:
        values = (*self.bias, *self.var, self.yaw_var, self.size_var)
        if self.count < 0 or not all(map(math.isfinite, values)):
            raise ValueError(f"a calibration bin needs finite values: {values}")
        if min(self.var) <= 0.0 or self.yaw_var < 0.0 or self.size_var < 0.0:
            raise ValueError(f"calibration variances must be positive: {self.var}")


@functools.lru_cache(maxsize=256)
def _nearest_usable(bins: tuple[ErrorBin | None, ...]) -> list[int]:
    """Return, for each bin, the nearest bin with enough errors (ties: farther)."""
    usable = [i for i, b in enumerate(bins) if b is not None and b.count >= MIN_SAMPLES]
    return [min(usable, key=lambda i: (abs(i - k), -i)) for k in range(len(bins))]


@dataclass(frozen=True, slots=True)
class ClassCalibration:
    """The error bins of one (world, sensor, class); None where a bin had no data."""

    bins: tuple[ErrorBin | None, ...]

    def __post_init__(self) -> None:
        if len(self.bins) != len(DISTANCE_BINS) + 1:
            raise ValueError(f"a calibration needs {len(DISTANCE_BINS) + 1} bins")
        if not any(b is not None and b.count >= MIN_SAMPLES for b in self.bins):
            raise ValueError("a calibration needs one bin with enough errors")

    def at(self, distance: float) -> ErrorBin:
        """Return the bin for a measured distance (the nearest one with data)."""
        k = distance_bin(distance)
        usable = [
            i
            for i, b in enumerate(self.bins)
            if b is not None and b.count >= MIN_SAMPLES
        ]
        best = min(usable, key=lambda i: (abs(i - k), -i))
        found = self.bins[best]
        assert found is not None
        return found


@dataclass(frozen=True, slots=True)
class Calibration:
    """The whole table: ``world/sensor/class`` -> its error bins."""

    entries: dict[str, ClassCalibration] = field(default_factory=dict)

    def lookup(
        self, world: str, sensor: str, category: str, *, cut: bool = False
    ) -> ClassCalibration:
        """Return a class's calibration (of its border-cut regions if ``cut``).

        A class with no entry of its own for cut regions uses its whole ones'.

        Raises:
            ValueError: If the table has none for it (naming the command that
                makes it).
        """
        key = f"{world}/{sensor}/{category}"
        if cut and key + CUT in self.entries:
            return self.entries[key + CUT]
        if key not in self.entries:
            raise ValueError(
                f"no calibration for {key} in {CALIBRATION_FILE.name}; run "
                "`anchorplan experiment detector`"
            )
        return self.entries[key]

    def to_json(self) -> dict[str, object]:
        """Return the table as plain data."""
        return {
            "distance_bins": list(DISTANCE_BINS),
            "entries": {
                key: [
                    None
                    if b is None
                    else {
                        "count": b.count,
                        "bias": list(b.bias),
                        "var": list(b.var),
                        "yaw_var": b.yaw_var,
                        "size_var": b.size_var,
                    }
                    for b in entry.bins
                ]
                for key, entry in sorted(self.entries.items())
            },
        }

    @classmethod
    def from_json(cls, data: dict) -> Calibration:
        """Return the table plain data describes.

        Raises:
            ValueError: If its bins are not :data:`DISTANCE_BINS` or it is malformed.
        """
        if tuple(data.get("distance_bins", ())) != DISTANCE_BINS:
            raise ValueError("the calibration's distance bins are not this version's")
        entries = {}
        for key, bins in data["entries"].items():
            entries[key] = ClassCalibration(
                tuple(
                    None
                    if b is None
                    else ErrorBin(
                        int(b["count"]),
                        tuple(b["bias"]),  # type: ignore[arg-type]
                        tuple(b["var"]),  # type: ignore[arg-type]
                        float(b["yaw_var"]),
                        float(b["size_var"]),
                    )
                    for b in bins
                )
            )
        return cls(entries)


def load_calibration(path: Path = CALIBRATION_FILE) -> Calibration:
    """Return the calibration table in a file.

    Raises:
        ValueError: If the file is missing or malformed, naming it.
    """
    try:
        return Calibration.from_json(json.loads(Path(path).read_text(encoding="utf-8")))
    except (OSError, KeyError, TypeError, json.JSONDecodeError) as error:
        raise ValueError(f"{path}: not a detector calibration file ({error})") from None
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from None


def corrected(
    error: ErrorBin, eye: np.ndarray, centroid: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Return the bias-corrected position and its covariance (robot frame).

    ``p = c − R b`` (the mean error removed) and ``Σ = R diag(σ²) Rᵀ``.
    """
    axes = ray_axes(eye, centroid)
    position = centroid - axes @ np.asarray(error.bias)
    cov = axes @ np.diag(error.var) @ axes.T
    return position, 0.5 * (cov + cov.T)
