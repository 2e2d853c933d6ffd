"""Scene objects: their specification, spawning in pybullet and their silhouettes."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from worlds.bullet import pybullet as p
from worlds.geometry import check_finite_point
from worlds.noise import NoiseModel
from worlds.nose import COMPOUNDS
from worlds.percepts import Technique

SHAPE_KINDS = ("box", "cylinder", "sphere", "urdf")


@dataclass(frozen=True, slots=True)
class ObjectSpec:
    """What an object is and how it looks; the world owns where it is.

    Attributes:
        name: The symbol the scenario's PDDL uses (kept inside ``worlds``; never
            put on a percept).
        category: Object class a detector is trained for (``suitcase``, ``cup``…).
        shape: ``box``, ``cylinder``, ``sphere`` or ``urdf`` (a model file).
        half_extents: Half sizes along local x, y, z (a cylinder uses x as radius, a
            sphere has three equal ones; a URDF model's are its bounding box about
            the base frame's origin, see :func:`urdf_half_extents`).
        rgba: Colour in [0, 1].
        technique: How the camera detects this class.
        noise: Override of the technique's default noise (``None``: default).
        graspable: Whether the manipulator can pick it up.
        surface: Whether things can be placed on top of it.
        label_rgba: Colour of a label on the front (+x) face, or ``None``.
        readable_front: Whether the front face is one a label reader inspects.
        odour: What it emits over ``worlds.nose.COMPOUNDS`` (one concentration
            per compound class), or ``None``.
        urdf: The URDF file of a ``urdf`` shape (its base frame's origin is the
            object's centre; every link is drawn in ``rgba``), else ``None``.

    Raises:
        ValueError: On an unknown shape, non-positive sizes, colours out of range,
            a sphere with unequal half extents, or a ``urdf`` path on another
            shape (or none on a ``urdf`` shape).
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
    urdf: str | None = None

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
        if self.shape == "sphere" and len(set(self.half_extents)) != 1:
            raise ValueError(
                f"a sphere's half_extents are three equal radii: {self.half_extents}"
            )
        if (self.shape == "urdf") != bool(self.urdf):
            raise ValueError(
                f"object {self.name!r}: a urdf file goes with shape 'urdf' only"
            )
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
        if self.odour is not None and len(self.odour) != len(COMPOUNDS):
            raise ValueError(
                f"odour gives one emission per compound class {COMPOUNDS}, "
                f"got {len(self.odour)} values"
            )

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
    if spec.shape == "urdf":
        body = _load_urdf(client, spec, position, yaw)
    else:
        visual = _primitive(client, spec, collision=False)
        body = p.createMultiBody(
            0.0,
            _primitive(client, spec, collision=True),
            visual,
            basePosition=position,
            baseOrientation=_quat(yaw),
            physicsClientId=client,
        )
    _, hy, hz = spec.half_extents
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


def _primitive(client: int, spec: ObjectSpec, *, collision: bool) -> int:
    """Create the collision or the visual shape of a box, cylinder or sphere."""
    hx, _, hz = spec.half_extents
    if spec.shape == "box":
        geometry: dict[str, object] = {"halfExtents": spec.half_extents}
        kind = p.GEOM_BOX
    elif spec.shape == "cylinder":
        # The collision call names the length "height", the visual call "length".
        geometry = {"radius": hx, ("height" if collision else "length"): 2 * hz}
        kind = p.GEOM_CYLINDER
    else:
        geometry = {"radius": hx}
        kind = p.GEOM_SPHERE
    if collision:
        return p.createCollisionShape(kind, physicsClientId=client, **geometry)
    return p.createVisualShape(
        kind, rgbaColor=spec.rgba, physicsClientId=client, **geometry
    )


def _load_urdf(
    client: int, spec: ObjectSpec, position: tuple[float, float, float], yaw: float
) -> int:
    """Load a URDF model as a fixed body and draw every link in ``spec.rgba``.

    Raises:
        ValueError: If the file is missing or pybullet cannot load it (naming it).
    """
    path = Path(str(spec.urdf))
    if not path.is_file():
        raise ValueError(f"{path}: object {spec.name!r} has no such URDF file")
    try:
        body = p.loadURDF(
            str(path),
            basePosition=position,
            baseOrientation=_quat(yaw),
            useFixedBase=True,
            physicsClientId=client,
        )
    except p.error as error:
        raise ValueError(f"{path}: pybullet cannot load it ({error})") from None
    for link in range(-1, p.getNumJoints(body, physicsClientId=client)):
        p.changeVisualShape(body, link, rgbaColor=spec.rgba, physicsClientId=client)
    return body


def urdf_half_extents(path: str | Path) -> tuple[float, float, float]:
    """Measure a URDF model's half extents about its base frame's origin.

    The model is loaded once, at the origin with no rotation, in a private
    headless client; each half extent is the farther of the bounding box's two
    faces on that axis, so the box ``±half_extents`` contains the whole model
    (pybullet's collision bounding boxes, which include its ~2 mm margin).

    Args:
        path: The URDF file.

    Returns:
        ``(hx, hy, hz)`` in metres.

    Raises:
        ValueError: If the file is missing or cannot be loaded (naming it), or the
            model has no extent.
    """
    client = p.connect(p.DIRECT)
    try:
        probe = ObjectSpec(
            "probe", "probe", "urdf", (1.0, 1.0, 1.0), (0, 0, 0, 1), urdf=str(path)
        )
        body = _load_urdf(client, probe, (0.0, 0.0, 0.0), 0.0)
        links = range(-1, p.getNumJoints(body, physicsClientId=client))
        boxes = [p.getAABB(body, link, physicsClientId=client) for link in links]
    finally:
        p.disconnect(physicsClientId=client)
    low = np.min([b[0] for b in boxes], axis=0)
    high = np.max([b[1] for b in boxes], axis=0)
    half = np.maximum(np.abs(low), np.abs(high))
    if half.min() <= 0.0:
        raise ValueError(f"{path}: the model has no extent along some axis ({half})")
    return (float(half[0]), float(half[1]), float(half[2]))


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

    A cylinder is a 16-sided prism whose cross-section has the circle's area; a
    sphere an 8 × 16 polyhedron inscribed in it; a URDF model its bounding box.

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
    if shape == "sphere":
        return _sphere_triangles(hx, rim)
    if shape in ("box", "urdf"):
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


def _sphere_triangles(radius: float, rim: int, rings: int = 8) -> np.ndarray:
    """Return a closed convex polyhedron inscribed in a sphere (T×3×3, read-only)."""
    polar = np.linspace(0.0, math.pi, rings + 1)
    azimuth = np.linspace(0.0, 2.0 * math.pi, rim, endpoint=False)
    sin_p, cos_p = np.sin(polar)[:, None], np.cos(polar)[:, None]
    grid = radius * np.stack(
        [
            sin_p * np.cos(azimuth),
            sin_p * np.sin(azimuth),
            np.broadcast_to(cos_p, (rings + 1, rim)),
        ],
        axis=-1,
    )  # (rings + 1, rim, 3); the first and last rows are the poles
    tris = []
    for i in range(rings):
        for j in range(rim):
            k = (j + 1) % rim
            a, b, c, d = grid[i, j], grid[i, k], grid[i + 1, k], grid[i + 1, j]
            if i > 0:
                tris.append((a, b, c))
            if i < rings - 1:
                tris.append((a, c, d))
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
