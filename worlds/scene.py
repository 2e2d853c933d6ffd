"""Scene objects: their specification, spawning in pybullet and their silhouettes."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from worlds.geometry import check_finite_point
from worlds.noise import NoiseModel
from worlds.percepts import Technique

SHAPE_KINDS = ("box", "cylinder")


@dataclass(frozen=True, slots=True)
class ObjectSpec:
    """What an object is and how it looks; the world owns where it is.

    Attributes:
        name: The symbol the scenario's PDDL uses (kept inside ``worlds``; never
            put on a percept).
        category: Object class a detector is trained for (``suitcase``, ``cup``…).
        shape: ``box`` or ``cylinder``.
        half_extents: Half sizes along local x, y, z (a cylinder uses x as radius).
        rgba: Colour in [0, 1].
        technique: How the camera detects this class.
        noise: Override of the technique's default noise (``None``: default).
        graspable: Whether the manipulator can pick it up.
        surface: Whether things can be placed on top of it.
        label_rgba: Colour of a label on the front (+x) face, or ``None``.
        readable_front: Whether the front face is one a label reader inspects.
        odour: The odour vector it emits, or ``None``.

    Raises:
        ValueError: On an unknown shape, non-positive sizes or colours out of range.
    """

    name: str
    category: str
    shape: str
    half_extents: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    technique: Technique = Technique.COLOUR_SEGMENTATION
    noise: NoiseModel | None = None
    graspable: bool = False
    surface: bool = False
    label_rgba: tuple[float, float, float, float] | None = None
    readable_front: bool = False
    odour: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.category:
            raise ValueError("an object needs a name and a category")
        if self.shape not in SHAPE_KINDS:
            raise ValueError(f"shape must be one of {SHAPE_KINDS}, got {self.shape!r}")
        if len(self.half_extents) != 3 or min(self.half_extents) <= 0.0:
            raise ValueError(
                f"half_extents must be 3 positive sizes: {self.half_extents}"
            )
        check_finite_point(f"{self.name} half_extents", self.half_extents)
        for colour in (self.rgba, self.label_rgba):
            if colour is not None and (
                len(colour) != 4 or not all(0.0 <= c <= 1.0 for c in colour)
            ):
                raise ValueError(f"colours are 4 values in [0, 1], got {colour}")
        if self.odour is not None and (
            not self.odour
            or min(self.odour) < 0.0
            or not all(map(math.isfinite, self.odour))
        ):
            raise ValueError(f"odour must be finite and >= 0, got {self.odour}")

    @property
    def height(self) -> float:
        """Return the full height (m)."""
        return 2.0 * self.half_extents[2]


def _quat(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def spawn(
    client: int, spec: ObjectSpec, position: tuple[float, float, float], yaw: float
) -> tuple[int, int | None]:
    """Create the bodies of ``spec`` with its centre at ``position``.

    Args:
        client: The pybullet client id.
        spec: What to create.
        position: Centre in the world frame (m).
        yaw: Heading (rad).

    Returns:
        ``(body, label_body)``; ``label_body`` is ``None`` without a label.
    """
    check_finite_point(f"{spec.name} position", (*position, yaw))
    hx, hy, hz = spec.half_extents
    if spec.shape == "box":
        vis = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=spec.half_extents,
            rgbaColor=spec.rgba,
            physicsClientId=client,
        )
        col = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=spec.half_extents, physicsClientId=client
        )
    else:
        vis = p.createVisualShape(
            p.GEOM_CYLINDER,
            radius=hx,
            length=2 * hz,
            rgbaColor=spec.rgba,
            physicsClientId=client,
        )
        col = p.createCollisionShape(
            p.GEOM_CYLINDER, radius=hx, height=2 * hz, physicsClientId=client
        )
    body = p.createMultiBody(
        0.0,
        col,
        vis,
        basePosition=position,
        baseOrientation=_quat(yaw),
        physicsClientId=client,
    )
    label = None
    if spec.label_rgba is not None:
        label = p.createMultiBody(
            0.0,
            -1,
            p.createVisualShape(
                p.GEOM_BOX,
                halfExtents=(0.004, 0.45 * hy, 0.3 * hz),
                rgbaColor=spec.label_rgba,
                physicsClientId=client,
            ),
            physicsClientId=client,
        )
        place_label(client, label, spec, position, yaw)
    return body, label


def place_label(
    client: int,
    label: int,
    spec: ObjectSpec,
    position: tuple[float, float, float],
    yaw: float,
) -> None:
    """Put a label body flat on the front (+x) face of an object at ``position``."""
    offset = spec.half_extents[0] + 0.004  # just proud of the face, so it renders
    p.resetBasePositionAndOrientation(
        label,
        (
            position[0] + offset * math.cos(yaw),
            position[1] + offset * math.sin(yaw),
            position[2],
        ),
        _quat(yaw),
        physicsClientId=client,
    )


def surface_triangles(spec: ObjectSpec) -> np.ndarray:
    """Return the object's closed surface as triangles in its own frame (T×3×3).

    A cylinder is a 16-sided prism whose cross-section has the circle's area.

    >>> s = ObjectSpec("x", "box", "box", (1.0, 1.0, 1.0), (0, 0, 0, 1))
    >>> surface_triangles(s).shape
    (12, 3, 3)
    """
    return _triangles(spec.shape, spec.half_extents)


@functools.lru_cache(maxsize=256)
def _triangles(
    shape: str, half_extents: tuple[float, float, float], rim: int = 16
) -> np.ndarray:
    hx, hy, hz = half_extents
    if shape == "box":
        ring = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    else:
        t = np.linspace(0.0, 2.0 * math.pi, rim, endpoint=False)
        # A polygon with the circle's area: R = r √(2π / (n sin(2π/n))).
        radius = hx * math.sqrt(2.0 * math.pi / (rim * math.sin(2.0 * math.pi / rim)))
        ring = np.stack([radius * np.cos(t), radius * np.sin(t)], axis=1)
    k = len(ring)
    bottom = np.column_stack([ring, np.full(k, -hz)])
    top = np.column_stack([ring, np.full(k, hz)])
    tris = []
    for i in range(k):
        j = (i + 1) % k
        tris += [(bottom[i], bottom[j], top[j]), (bottom[i], top[j], top[i])]
    for cap in (bottom, top):
        tris += [(cap[0], cap[i], cap[i + 1]) for i in range(1, k - 1)]
    out = np.array(tris, dtype=float)
    out.setflags(write=False)
    return out


def add_static(
    client: int,
    half_extents: tuple[float, float, float],
    position: tuple[float, float, float],
    rgba: tuple[float, float, float, float],
    yaw: float = 0.0,
) -> int:
    """Add a static box no detector fires on (floor, walls, roads); return its body."""
    return p.createMultiBody(
        0.0,
        p.createCollisionShape(
            p.GEOM_BOX, halfExtents=half_extents, physicsClientId=client
        ),
        p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=half_extents,
            rgbaColor=rgba,
            physicsClientId=client,
        ),
        basePosition=position,
        baseOrientation=(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)),
        physicsClientId=client,
    )
