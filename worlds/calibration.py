"""The pixel detector's calibrated uncertainty: measured error against truth, by view.

The table (``worlds/detector_calibration.json``, written by ``anchorplan
experiment detector``) holds, per world, sensor and class, and per distance bin
(the measured distance from the camera to the region's centroid): the mean and
the variance of the position error along the camera's ray seen from above
(``range``, horizontal), across it (``lateral``, horizontal) and vertically
(``up``), the mean and variance of the yaw error (deg², sensor noise included)
and the variance of the relative size error. The errors of one distance depend
on the side the object is seen from, so each distance bin is split again by the
*aspect* (:func:`aspect_of`: the angle between the region's measured long axis
and the camera's ray seen from above, 0° end-on, 90° broadside), on a finer
grid of distances (:data:`VIEW_DISTANCE_BINS`): a view bin
with at least :data:`MIN_VIEW_SAMPLES` errors is used, a sparser one falls back
to its distance bin over every aspect. A percept's position is its measured
centroid corrected by the bin's mean error (the visible surface lies in front of
the object's centre), its yaw is corrected by the bin's mean yaw error, and its
covariance is ``R diag(σ²_range, σ²_lateral, σ²_up) Rᵀ`` with ``R`` the
ray-aligned axes (:func:`ray_axes`) in the robot frame.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: The shipped table.
CALIBRATION_FILE = Path(__file__).with_name("detector_calibration.json")

#: Upper edges of the distance bins (m); the last bin is open.
DISTANCE_BINS: tuple[float, ...] = (0.6, 1.0, 1.5, 2.0, 2.75, 3.5, 5.0, 10.0, 38.0)

#: Upper edges of the view bins' distances (m), finer than :data:`DISTANCE_BINS`
#: where the robot looks from; the last bin is open.
VIEW_DISTANCE_BINS: tuple[float, ...] = (
    0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 3.5, 5.0, 10.0, 38.0,
)  # fmt: skip

#: Upper edges of the aspect bins (degrees, of [0, 90]); the last bin ends at 90.
ASPECT_BINS: tuple[float, ...] = (15.0, 30.0, 45.0, 60.0, 75.0)

#: A view bin (distance and aspect) needs this many errors to be used.
MIN_VIEW_SAMPLES = 30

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


def distance_bin(distance: float, edges: tuple[float, ...] = DISTANCE_BINS) -> int:
    """Return the index of the distance bin a measured distance falls in.

    >>> distance_bin(0.3), distance_bin(1.2), distance_bin(100.0)
    (0, 2, 9)
    >>> distance_bin(1.2, VIEW_DISTANCE_BINS)
    3
    """
    for i, edge in enumerate(edges):
        if distance <= edge:
            return i
    return len(edges)


def aspect_of(yaw_deg: float, eye: np.ndarray, point: np.ndarray) -> float:
    """Return the angle (deg, [0, 90]) between a long axis and the ray to a point.

    Both seen from above in the robot frame: 0° when the camera looks along
    the object's long axis (end-on), 90° when across it (broadside). A point
    nearly straight below the camera takes the robot's x axis as its ray (as
    :func:`ray_axes` does).

    >>> aspect_of(0.0, np.zeros(3), np.array([2.0, 0.0, -1.0]))
    0.0
    >>> aspect_of(135.0, np.zeros(3), np.array([2.0, 2.0, -1.0]))
    90.0
    """
    axes = ray_axes(eye, point)
    bearing = math.degrees(math.atan2(axes[1, 0], axes[0, 0]))
    return abs((yaw_deg - bearing + 90.0) % 180.0 - 90.0)


def aspect_bin(aspect: float) -> int:
    """Return the index of the aspect bin an aspect (deg) falls in.

    >>> aspect_bin(10.0), aspect_bin(45.0), aspect_bin(90.0)
    (0, 2, 5)
    """
    for i, edge in enumerate(ASPECT_BINS):
        if aspect <= edge:
            return i
    return len(ASPECT_BINS)


def yaw_difference(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    """Return ``a − b`` of axes (deg, mod 180) in [−90, 90).

    >>> float(yaw_difference(175.0, 5.0)), float(yaw_difference(5.0, 175.0))
    (-10.0, 10.0)
    """
    return (np.asarray(a, dtype=float) - b + 90.0) % 180.0 - 90.0


def axial_mean(errors: np.ndarray) -> float:
    """Return the mean of axis errors (deg, mod 180): the doubled angles' mean, halved.

    >>> round(axial_mean(np.array([89.0, -89.0])), 6)
    -90.0
    """
    doubled = np.radians(2.0 * np.asarray(errors, dtype=float))
    mean = math.degrees(math.atan2(np.sin(doubled).mean(), np.cos(doubled).mean()))
    return float(yaw_difference(0.5 * mean, 0.0))


@dataclass(frozen=True, slots=True)
class ErrorBin:
    """The calibrated error of one class at one distance bin.

    Attributes:
        count: Errors measured.
        bias: Mean position error (range, lateral, up), m.
        var: Position error variance (range, lateral, up), m².
        yaw_var: Variance of the yaw error about its mean (deg², mod 180,
            the sensor noise included).
        size_var: Variance of the relative size error.
        yaw_bias: Mean yaw error (deg, mod 180, in [−90, 90)).
    """

    count: int
    bias: tuple[float, float, float]
    var: tuple[float, float, float]
    yaw_var: float
    size_var: float
    yaw_bias: float = 0.0

    def __post_init__(self) -> None:
        values = (*self.bias, *self.var, self.yaw_var, self.size_var, self.yaw_bias)
        if self.count < 0 or not all(map(math.isfinite, values)):
            raise ValueError(f"a calibration bin needs finite values: {values}")
        if min(self.var) <= 0.0 or self.yaw_var < 0.0 or self.size_var < 0.0:
            raise ValueError(f"calibration variances must be positive: {self.var}")


def _nearest(bins: tuple[ErrorBin | None, ...], k: int) -> ErrorBin:
    """Return the bin nearest index ``k`` with enough errors (ties: the farther)."""
    usable = [i for i, b in enumerate(bins) if b is not None and b.count >= MIN_SAMPLES]
    found = bins[min(usable, key=lambda i: (abs(i - k), -i))]
    assert found is not None
    return found


@dataclass(frozen=True, slots=True)
class ClassCalibration:
    """The error bins of one (world, sensor, class); None where a bin had no data.

    Attributes:
        bins: Per distance bin, the errors of every aspect.
        views: Per view distance bin (:data:`VIEW_DISTANCE_BINS`), per aspect
            bin, the errors of that view (empty: none measured).
    """

    bins: tuple[ErrorBin | None, ...]
    views: tuple[tuple[ErrorBin | None, ...], ...] = ()

    def __post_init__(self) -> None:
        if len(self.bins) != len(DISTANCE_BINS) + 1:
            raise ValueError(f"a calibration needs {len(DISTANCE_BINS) + 1} bins")
        if not any(b is not None and b.count >= MIN_SAMPLES for b in self.bins):
            raise ValueError("a calibration needs one bin with enough errors")
        if self.views and (
            len(self.views) != len(VIEW_DISTANCE_BINS) + 1
            or any(len(row) != len(ASPECT_BINS) + 1 for row in self.views)
        ):
            raise ValueError(
                f"a calibration's views need {len(VIEW_DISTANCE_BINS) + 1} rows "
                f"of {len(ASPECT_BINS) + 1} aspect bins"
            )

    def at(self, distance: float, aspect: float | None = None) -> ErrorBin:
        """Return the bin for a measured distance and aspect (deg).

        The view bin when it holds at least :data:`MIN_VIEW_SAMPLES` errors,
        else the distance bin over every aspect (the nearest one with data).
        """
        if aspect is not None and self.views:
            row = self.views[distance_bin(distance, VIEW_DISTANCE_BINS)]
            view = row[aspect_bin(aspect)]
            if view is not None and view.count >= MIN_VIEW_SAMPLES:
                return view
        return _nearest(self.bins, distance_bin(distance))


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
            "view_distance_bins": list(VIEW_DISTANCE_BINS),
            "aspect_bins": list(ASPECT_BINS),
            "entries": {
                key: {
                    "bins": [_bin_json(b) for b in entry.bins],
                    "views": [[_bin_json(b) for b in row] for row in entry.views],
                }
                for key, entry in sorted(self.entries.items())
            },
        }

    @classmethod
    def from_json(cls, data: dict) -> Calibration:
        """Return the table plain data describes.

        Raises:
            ValueError: If its bins are not :data:`DISTANCE_BINS`,
                :data:`VIEW_DISTANCE_BINS` and :data:`ASPECT_BINS` or it is
                malformed.
        """
        bins = {
            "distance_bins": DISTANCE_BINS,
            "view_distance_bins": VIEW_DISTANCE_BINS,
            "aspect_bins": ASPECT_BINS,
        }
        if any(tuple(data.get(key, ())) != edges for key, edges in bins.items()):
            raise ValueError("the calibration's bins are not this version's")
        entries = {}
        for key, entry in data["entries"].items():
            entries[key] = ClassCalibration(
                tuple(_bin_of(b) for b in entry["bins"]),
                tuple(tuple(_bin_of(b) for b in row) for row in entry["views"]),
            )
        return cls(entries)


def _bin_json(b: ErrorBin | None) -> dict[str, object] | None:
    """Return one bin as plain data."""
    if b is None:
        return None
    return {
        "count": b.count,
        "bias": list(b.bias),
        "var": list(b.var),
        "yaw_bias": b.yaw_bias,
        "yaw_var": b.yaw_var,
        "size_var": b.size_var,
    }


def _bin_of(b: dict | None) -> ErrorBin | None:
    """Return the bin plain data describes."""
    if b is None:
        return None
    return ErrorBin(
        int(b["count"]),
        tuple(b["bias"]),  # type: ignore[arg-type]
        tuple(b["var"]),  # type: ignore[arg-type]
        float(b["yaw_var"]),
        float(b["size_var"]),
        float(b["yaw_bias"]),
    )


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
