"""Retrospective book cataloguing: the user moves the robot between cart and holder."""

from __future__ import annotations

import colorsys
import math

import numpy as np
import pybullet as p

from worlds.contract import CommandResult, OperateHolder
from worlds.geometry import Pose2D
from worlds.noise import NoiseModel
from worlds.percepts import Technique
from worlds.robot import ArmConfig, RobotConfig
from worlds.scene import ObjectSpec
from worlds.world import BulletWorld

#: Seed 000, Sec. III: σ² of the book cart O1 (marker) and the book holder O2, as
#: [x (m²), y (m²), rotation (deg²)]; z takes the larger planar variance.
CART_NOISE = NoiseModel((0.000225, 0.0004, 0.0004), 5.0, 1.0, 0.01, 0.01)
HOLDER_NOISE = NoiseModel((0.001, 0.0008, 0.001), 5.0, 3.0, 0.03, 0.05)

#: Seed 000, Sec. III: μ of O1 and O2 as [x (m), y (m), rotation (deg)] from the
#: robot at its cart station.
CART_MU = (0.6, -0.8, 90.0)
HOLDER_MU = (1.6, -0.2, 5.0)

#: The scripted user of Tasks 1–5: after which task it moves the robot where.
USER_MOVES: dict[int, str] = {1: "holder", 4: "cart"}

MAX_BOOKS = 20  # one shelf row at a 3.7 cm pitch; Table I counts 20 books
_CART = (0.4, 0.22, 0.015)  # the upper shelf board: the marker-tagged part
_HOLDER = (0.12, 0.16, 0.09)
_TABLE = (0.35, 0.5, 0.36)
_BOOK = (0.015, 0.09, 0.11)  # thickness, depth, height (halves)
_SHELF_TOP = (0.78, 0.43)  # heights of the first (upper) and second shelf (m)
_PAPER = (0.96, 0.95, 0.9, 1.0)
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_STEP = 0.32  # how far the lower shelf stands out from under the upper one (m)


def grounding(n: int) -> dict[str, dict[str, dict[str, object]]]:
    """Return the predicate grounding per object type (see ``worlds.suitcase``).

    The library's objects are told apart by detector (category) and by their
    relations, so the table is mostly empty; ``open`` is the page colour.

    Args:
        n: Number of books (the table does not depend on it; kept for symmetry).

    Returns:
        type -> predicate -> grounding entry.
    """
    _check_n(n)
    return {
        "book": {
            "open": {
                "attribute": "saturation",
                "membership": "trapezoid",
                "params": (0.0, 0.0, 0.1, 0.2),
            },
        },
        "cart": {},
        "holder": {},
        "table": {},
    }


def descriptions(n: int) -> dict[str, dict[str, object]]:
    """Return the symbolic description of each PDDL object.

    Args:
        n: Number of books.

    Returns:
        symbol -> ``{"type": ..., "predicates": frozenset(...)}`` for ``cart``,
        ``holder``, ``table`` and ``book1..bookN``.

    Raises:
        ValueError: If ``n`` is out of range.

    >>> sorted(descriptions(2))
    ['book1', 'book2', 'cart', 'holder', 'table']
    """
    _check_n(n)
    out: dict[str, dict[str, object]] = {
        "cart": {"type": "cart", "predicates": frozenset()},
        "holder": {"type": "holder", "predicates": frozenset()},
        "table": {"type": "table", "predicates": frozenset()},
    }
    for i in range(1, n + 1):
        # Books differ only in where they are: relations, not perceptual predicates.
        out[f"book{i}"] = {"type": "book", "predicates": frozenset()}
    return out


def _check_n(n: int) -> None:
    if not isinstance(n, int) or not 1 <= n <= MAX_BOOKS:
        raise ValueError(f"the library needs 1 <= n <= {MAX_BOOKS} books, got {n!r}")


class LibraryWorld(BulletWorld):
    """A cart with two shelves of books, a book holder and a table.

    The robot starts at the ``cart`` station; the scripted user moves it
    between the ``cart`` and ``holder`` stations (:class:`UserMoveRobot`).

    Args:
        n: Number of books on the cart's first shelf (1..20).
        **kwargs: Passed to :class:`~worlds.world.BulletWorld`.

    Raises:
        ValueError: If ``n`` is out of range.
    """

    name = "library"

    def __init__(self, *, n: int = 4, **kwargs) -> None:
        _check_n(n)
        self.n = n
        super().__init__(**kwargs)

    @classmethod
    def default_robot(cls) -> RobotConfig:
        """Return FRIEND: a wheelchair base with an arm and a head camera."""
        return RobotConfig(
            camera_pitch_deg=-35.0,
            camera_height=1.4,
            nose_offset=None,
            arm=ArmConfig(reach=1.3),
        )

    def _build(self, rng: np.random.Generator) -> Pose2D:
        self._surfaces = [
            self._add_static(
                (1.4, 1.4, 0.01), (1.0, -0.3, -0.01), (0.62, 0.6, 0.55, 1.0)
            )
        ]
        jitter = rng.uniform(-0.02, 0.02, 4)
        cx, cy = CART_MU[0] + jitter[0], CART_MU[1] + jitter[1]
        cart_yaw = math.radians(CART_MU[2])
        cart = ObjectSpec(
            "cart",
            "cart",
            "box",
            _CART,
            (0.2, 0.3, 0.6, 1.0),
            technique=Technique.MARKER,
            noise=CART_NOISE,
            surface=True,
        )
        self._add(cart, (cx, cy, _SHELF_TOP[0] - _CART[2]), cart_yaw)
        c, s = math.cos(cart_yaw), math.sin(cart_yaw)
        # The second shelf steps out toward the robot (local +y) so what is put on
        # it shows; it is scenery one can place on, the marker is on the first.
        lower = (cx - s * _STEP, cy + c * _STEP)
        self.second_shelf = lower
        self._surfaces.append(
            self._add_static(
                _CART, (*lower, _SHELF_TOP[1] - _CART[2]), (0.2, 0.3, 0.6, 1), cart_yaw
            )
        )
        for lx in (-_CART[0], _CART[0]):
            for ly in (-_CART[1], _CART[1]):
                post = (cx + c * lx - s * ly, cy + s * lx + c * ly, 0.39)  # t + R p
                self._add_static((0.012, 0.012, 0.39), post, (0.4, 0.4, 0.45, 1))
        hx, hy = HOLDER_MU[0] + jitter[2], HOLDER_MU[1] + jitter[3]
        holder_top = 0.74
        holder = ObjectSpec(
            "holder",
            "holder",
            "box",
            _HOLDER,
            (0.75, 0.2, 0.2, 1.0),
            technique=Technique.STEREO,  # Task 1.1: "using stereo vision"
            noise=HOLDER_NOISE,
            surface=True,
        )
        self._add(holder, (hx, hy, holder_top - _HOLDER[2]), math.radians(HOLDER_MU[2]))
        self._add_static(
            (0.1, 0.1, (holder_top - 2 * _HOLDER[2]) / 2),
            (hx, hy, (holder_top - 2 * _HOLDER[2]) / 2),
            (0.4, 0.4, 0.45, 1),
        )
        table = ObjectSpec(
            "table", "table", "box", _TABLE, (0.55, 0.4, 0.25, 1.0), surface=True
        )
        self._add(table, (1.7, 0.55, _TABLE[2]), 0.0)
        # Task 1 takes books from the first shelf, Task 5 puts them on the second.
        spacing = min(0.07, 2 * (_CART[0] - 0.03) / self.n)
        hue0 = rng.uniform(0.0, 1.0)
        for i in range(self.n):
            along = (i - (self.n - 1) / 2.0) * spacing
            # Golden-ratio hue steps: every book's colour differs from its
            # neighbours' by ~140°, so colour tells adjacent books apart.
            hue = (hue0 + i * _GOLDEN) % 1.0
            colour = (*colorsys.hsv_to_rgb(hue, 0.7, 0.75), 1.0)
            spec = ObjectSpec(
                f"book{i + 1}",
                "book",
                "box",
                _BOOK,
                colour,
                technique=Technique.COLOUR_SEGMENTATION,
                graspable=True,
            )
            # The cart's long axis is its local x; books stand across it.
            bx, by = cx + along * c, cy + along * s
            self._add(spec, (bx, by, _SHELF_TOP[0] + _BOOK[2]), cart_yaw)
        self.stations = {
            "cart": Pose2D(0.0, 0.0, -0.6),
            "holder": Pose2D(1.05, 0.05, -0.35),
        }
        self._colours = {name: o.spec.rgba for name, o in self._objects.items()}
        return self.stations["cart"]

    def grounding(self) -> dict[str, dict[str, dict[str, object]]]:
        """Return :func:`grounding` for this world's ``n``."""
        return grounding(self.n)

    def descriptions(self) -> dict[str, dict[str, object]]:
        """Return :func:`descriptions` for this world's ``n``."""
        return descriptions(self.n)

    def expected_positions(self) -> dict[str, tuple[float, float]]:
        """Return the seed's μ for the cart and the holder, and the table's place."""
        return {"cart": CART_MU[:2], "holder": HOLDER_MU[:2], "table": (1.7, 0.55)}

    def _operate_holder(self, command: OperateHolder) -> CommandResult:
        holder = self._objects["holder"]
        on_holder = [
            o
            for o in self._objects.values()
            if o.spec.category == "book"
            and not o.held
            and np.hypot(*(o.position[:2] - holder.position[:2])) < max(_HOLDER[:2])
            and abs(o.position[2] - _BOOK[2] - (holder.position[2] + _HOLDER[2])) < 0.02
        ]
        if not on_holder:
            return CommandResult(False, "there is no book on the holder")
        book = on_holder[0]
        if book.open == command.open:
            return CommandResult(
                False, f"the book is already {'open' if book.open else 'closed'}"
            )
        book.open = command.open
        # Open pages show paper to the camera; closing shows the cover again.
        colour = _PAPER if book.open else self._colours[book.spec.name]
        p.changeVisualShape(
            book.body, -1, rgbaColor=colour, physicsClientId=self.client
        )
        return CommandResult(True, "opened" if book.open else "closed")

    def overview_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """Return an eye behind the cart station, above the scene."""
        return np.array([-1.0, 1.2, 2.4]), np.array([1.0, -0.4, 0.5])
