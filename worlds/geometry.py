"""Planar poses and the pinhole maths that turn depth pixels into robot-frame points."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _finite(name: str, *values: float) -> None:
    for value in values:
        if not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value!r}")


@dataclass(frozen=True, slots=True)
class Pose2D:
    """A planar pose: position in metres and heading in radians.

    Raises:
        ValueError: If a coordinate is NaN or infinite.
    """

    x: float
    y: float
    yaw: float

    def __post_init__(self) -> None:
        _finite("Pose2D", self.x, self.y, self.yaw)
        # Plain floats, whatever numeric type came in (numpy scalars, ints).
        for name in ("x", "y", "yaw"):
            object.__setattr__(self, name, float(getattr(self, name)))

    def compose(self, other: Pose2D) -> Pose2D:
        """Return ``self ⊕ other``: ``other`` (in this pose's frame) in the outer frame.

        >>> Pose2D(1.0, 0.0, math.pi / 2).compose(Pose2D(1.0, 0.0, 0.0)).y
        1.0
        """
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(
            self.x + c * other.x - s * other.y,  # x' = x + R(θ) p
            self.y + s * other.x + c * other.y,
            wrap_angle(self.yaw + other.yaw),  # θ' = θ + θ_other
        )

    def inverse(self) -> Pose2D:
        """Return the pose that undoes this one (``p ⊕ p⁻¹ = identity``).

        >>> p = Pose2D(1.0, 2.0, 0.5).inverse().compose(Pose2D(1.0, 2.0, 0.5))
        >>> [round(v, 12) + 0.0 for v in (p.x, p.y, p.yaw)]
        [0.0, 0.0, 0.0]
        """
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(
            -c * self.x - s * self.y,  # -Rᵀ t
            s * self.x - c * self.y,
            wrap_angle(-self.yaw),
        )

    def to_frame(self, points: np.ndarray) -> np.ndarray:
        """Express world points (N×3) in this pose's frame (z is unchanged)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = points[:, 0] - self.x, points[:, 1] - self.y
        out = points.astype(float, copy=True)
        out[:, 0] = c * dx + s * dy  # Rᵀ (p - t)
        out[:, 1] = -s * dx + c * dy
        return out

    def from_frame(self, points: np.ndarray) -> np.ndarray:
        """Express points (N×3) given in this pose's frame in the world frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        out = points.astype(float, copy=True)
        out[:, 0] = self.x + c * points[:, 0] - s * points[:, 1]  # t + R p
        out[:, 1] = self.y + s * points[:, 0] + c * points[:, 1]
        return out


def wrap_angle(angle: float) -> float:
    """Wrap an angle to [-π, π).

    >>> round(wrap_angle(3 * math.pi), 6)
    -3.141593
    """
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def check_finite_point(name: str, point: tuple[float, ...]) -> None:
    """Raise ``ValueError`` naming ``name`` if a coordinate of ``point`` is not finite.

    Args:
        name: What the point is, for the message.
        point: The coordinates.

    Raises:
        ValueError: If a coordinate is NaN or infinite.
    """
    _finite(name, *point)


def camera_basis(yaw: float, pitch: float) -> np.ndarray:
    """Return the camera's forward, right and up unit vectors as rows (3×3).

    Args:
        yaw: Heading of the optical axis in radians.
        pitch: Elevation of the optical axis in radians (negative looks down).

    Returns:
        Rows ``forward, right, up``, orthonormal and right-handed
        (``right × forward = up``); valid even when looking straight down.

    >>> b = camera_basis(0.0, 0.0)
    >>> (b.round(6) + 0.0).tolist()
    [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    forward = np.array([cp * cy, cp * sy, sp])  # f = (cos p cos y, cos p sin y, sin p)
    right = np.array([sy, -cy, 0.0])  # r ⟂ f, horizontal
    up = np.cross(right, forward)  # u = r × f
    return np.stack([forward, right, up])


def linear_depth(buffer: np.ndarray, near: float, far: float) -> np.ndarray:
    """Convert an OpenGL depth buffer in [0, 1] to distance along the optical axis.

    >>> float(linear_depth(np.array([0.0]), 0.1, 10.0)[0])
    0.1
    """
    return far * near / (far - (far - near) * buffer)  # z = f n / (f - (f - n) d)


def tan_half_fovs(fov_deg: float, width: int, height: int) -> tuple[float, float]:
    """Return ``tan(hfov/2), tan(vfov/2)`` for pybullet's vertical ``fov_deg``.

    >>> [round(v, 6) for v in tan_half_fovs(90.0, 200, 100)]
    [2.0, 1.0]
    """
    tv = math.tan(math.radians(fov_deg) / 2.0)  # pybullet's fov is vertical
    return tv * width / height, tv


def focal_px(fov_deg: float, height: int) -> float:
    """Return the focal length in pixels, square pixels (``f = (H/2) / tan(vfov/2)``).

    >>> round(focal_px(90.0, 240), 6)
    120.0
    """
    return (height / 2.0) / math.tan(math.radians(fov_deg) / 2.0)


def project(
    points: np.ndarray,
    eye: np.ndarray,
    basis: np.ndarray,
    fov_deg: float,
    width: int,
    height: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Project points (N×3) to pixel coordinates.

    Args:
        points: Points in the same frame as ``eye`` and ``basis``.
        eye: Camera centre.
        basis: Rows forward, right, up (see :func:`camera_basis`).
        fov_deg: Vertical field of view in degrees.
        width: Image width in pixels.
        height: Image height in pixels.

    Returns:
        ``(uv, z)``: pixel coordinates (N×2, column then row) and depth along
        the optical axis (N,).
    """
    rel = points - eye
    z = rel @ basis[0]  # depth along the optical axis
    th, tv = tan_half_fovs(fov_deg, width, height)
    safe = np.where(z > 1e-9, z, 1e-9)
    u = (1.0 + (rel @ basis[1]) / (safe * th)) * width / 2.0  # u = W/2 (1 + x/(z tan))
    v = (1.0 - (rel @ basis[2]) / (safe * tv)) * height / 2.0  # rows grow downward
    return np.stack([u, v], axis=1), z


def nearest_within(
    points: np.ndarray, centres: np.ndarray, across: float, up: float
) -> list[int]:
    """Return, per point, the index of the nearest centre within reach (skipped if none).

    A centre is within reach of a point when it lies less than ``across``
    from it in the plane and less than ``up`` from it in height; the nearest
    in the plane wins.

    >>> nearest_within(np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]]),
    ...                np.array([[0.1, 0.0, 0.0], [0.05, 0.0, 1.0]]), 0.2, 0.5)
    [0]
    """
    found = []
    for point in points:
        flat = np.hypot(*(centres[:, :2] - point[:2]).T)
        near = (flat < across) & (np.abs(centres[:, 2] - point[2]) < up)
        if near.any():
            found.append(int(np.argmin(np.where(near, flat, np.inf))))
    return found
