"""Retrospective book cataloguing: the user moves the robot between cart and holder."""

from __future__ import annotations

import colorsys
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from worlds.bullet import pybullet as p
from worlds.camera import Frame
from worlds.contract import (
    CatalogueBook,
    CommandResult,
    Grasp,
    HandCameraRequest,
    OperateHolder,
    Place,
    ReplaceCart,
    UserMoveRobot,
    Wait,
)
from worlds.geometry import Pose2D, nearest_within
from worlds.library.problem_pddl import library_problem
from worlds.noise import NoiseModel
from worlds.percepts import Percept, Technique
from worlds.robot import HAND_CAMERA, ArmConfig, RobotConfig
from worlds.scene import ObjectSpec
from worlds.world import BulletWorld, _Object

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
MAX_CARTS = 10  # carts replaced one after another in one run
_CART = (0.4, 0.22, 0.015)  # the upper shelf board: the marker-tagged part
_HOLDER = (0.12, 0.16, 0.09)
_TABLE = (0.35, 0.5, 0.36)
_TABLE_XY = (2.3, -0.7)  # beyond the holder, out of the user's way
_BOOK = (0.015, 0.09, 0.11)  # thickness, depth, height (halves)
#: How far (m) beyond a book's half depth the evaluator still takes a
#: hand-camera percept for that book (:meth:`LibraryWorld._hand_camera`).
_PERCEPT_MARGIN = 0.03
_SHELF_TOP = (0.78, 0.43)  # heights of the first (upper) and second shelf (m)
_PAPER = (0.96, 0.95, 0.9, 1.0)
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_STEP = 0.32  # how far the lower shelf stands out from under the upper one (m)


def grounding(n: int) -> dict[str, dict[str, dict[str, object]]]:
    """Return the predicate grounding per object type (see ``worlds.suitcase``).

    The library's objects are told apart by detector (category) and by their
    relations; the cart's marker board is blue and the holder red (their
    symbolic descriptions γ₁, γ₂ in the seed's Fig. 2); ``open`` is the page
    colour.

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
        "cart": {
            "blue": {
                "attribute": "hue",
                "membership": "trapezoid",
                "params": (190.0, 205.0, 245.0, 260.0),
                "period": 360.0,
            },
        },
        "holder": {
            "red": {
                "attribute": "hue",
                "membership": "trapezoid",
                "params": (-30.0, -15.0, 15.0, 30.0),
                "period": 360.0,
            },
        },
        "table": {},
    }


def book_names(n: int, carts: int = 1) -> tuple[str, ...]:
    """Return the books of every cart in order: cart k holds the k-th run of ``n``.

    >>> book_names(2, carts=2)
    ('book1', 'book2', 'book3', 'book4')
    """
    return tuple(f"book{i}" for i in range(1, n * carts + 1))


def descriptions(n: int, carts: int = 1) -> dict[str, dict[str, object]]:
    """Return the symbolic description of each PDDL object.

    Args:
        n: Number of books per cart.
        carts: Number of carts catalogued one after the other.

    Returns:
        symbol -> ``{"type": ..., "predicates": frozenset(...)}`` for ``cart``,
        ``holder``, ``table`` and ``book1..book(n·carts)``.

    Raises:
        ValueError: If ``n`` or ``carts`` is out of range.

    >>> sorted(descriptions(2))
    ['book1', 'book2', 'cart', 'holder', 'table']
    """
    _check_n(n)
    _check_carts(carts)
    out: dict[str, dict[str, object]] = {
        "cart": {"type": "cart", "predicates": frozenset({"blue"})},
        "holder": {"type": "holder", "predicates": frozenset({"red"})},
        "table": {"type": "table", "predicates": frozenset()},
    }
    for name in book_names(n, carts):
        # Books differ only in where they are: relations, not perceptual predicates.
        out[name] = {"type": "book", "predicates": frozenset()}
    return out


def _check_n(n: int) -> None:
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_BOOKS:
        raise ValueError(f"the library needs 1 <= n <= {MAX_BOOKS} books, got {n!r}")


def _check_carts(carts: int) -> None:
    if (
        isinstance(carts, bool)
        or not isinstance(carts, int)
        or not 1 <= carts <= MAX_CARTS
    ):
        raise ValueError(f"the library needs 1 <= carts <= {MAX_CARTS}, got {carts!r}")


@dataclass(frozen=True, slots=True)
class BookState:
    """Where a book ended up (ground truth, for tests and scoring).

    Attributes:
        catalogued: The user catalogued it while it lay open on the holder.
        on_second_shelf: It stands on its cart's second shelf.
    """

    catalogued: bool
    on_second_shelf: bool


class LibraryWorld(BulletWorld):
    """A cart with two shelves of books, a book holder and a table.

    The robot starts at the ``cart`` station; the scripted user moves it
    between the ``cart`` and ``holder`` stations (:class:`UserMoveRobot`). With
    several carts, :class:`ReplaceCart` swaps the finished cart (and its books)
    for the next one, standing roughly at the same place.

    Args:
        n: Number of books on each cart's first shelf (1..20).
        carts: Number of carts, catalogued one after the other.
        **kwargs: Passed to :class:`~worlds.world.BulletWorld`.

    Raises:
        ValueError: If ``n`` or ``carts`` is out of range.
    """

    name = "library"
    #: A detector is trained for this world (worlds/detector_model.json).
    default_detector = "pixels"

    def __init__(self, *, n: int = 4, carts: int = 1, **kwargs) -> None:
        _check_n(n)
        _check_carts(carts)
        self.n = n
        self.carts = carts
        # A book takes about 6 s of world time; disturbances fall due before the end.
        self.disturbance_horizon = 5.0 * n * carts
        super().__init__(**kwargs)

    @classmethod
    def default_robot(cls) -> RobotConfig:
        """Return FRIEND: a wheelchair base with an arm and a head camera.

        The arm reaches 1.4 m: the far end of a 20-book shelf row is 1.3 m from
        the cart station, and the user parks the wheelchair only roughly.
        """
        return RobotConfig(
            camera_pitch_deg=-35.0,
            camera_height=1.4,
            nose_offset=None,
            arm=ArmConfig(reach=1.4),
        )

    def _build(self, rng: np.random.Generator) -> Pose2D:
        self._surfaces = [
            self._add_static(
                (1.4, 1.4, 0.01), (1.0, -0.3, -0.01), (0.62, 0.6, 0.55, 1.0)
            )
        ]
        jitter = rng.uniform(-0.02, 0.02, 4)
        self.load = 1
        self.catalogued: set[str] = set()
        #: Evaluator only: each hand-camera image's objects (:meth:`_hand_acquired`)
        #: and each book a grasp took, in order.
        self.hand_views: list[frozenset[str]] = []
        #: Evaluator only: the books each hand-camera image's percepts were.
        self.hand_detected: list[frozenset[str]] = []
        self.grasped: list[str] = []
        self._finished: dict[str, BookState] = {}
        self._spawn_cart(jitter[:2], rng.uniform(0.0, 1.0))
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
        self._add(table, (*_TABLE_XY, _TABLE[2]), 0.0)
        self.stations = {
            "cart": Pose2D(0.0, 0.0, -0.6),
            # In front of the holder, the cart still in view (Task 2.2 acquires it).
            "holder": Pose2D(1.45, 0.45, -1.75),
        }
        return self.stations["cart"]

    def _spawn_cart(self, jitter: np.ndarray, hue0: float) -> None:
        """Create the cart of ``self.load`` with its books on the first shelf."""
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
        shelf = self._add_static(
            _CART, (*lower, _SHELF_TOP[1] - _CART[2]), (0.2, 0.3, 0.6, 1), cart_yaw
        )
        self._surfaces.append(shelf)
        self._cart_bodies = [shelf]
        for lx in (-_CART[0], _CART[0]):
            for ly in (-_CART[1], _CART[1]):
                post = (cx + c * lx - s * ly, cy + s * lx + c * ly, 0.39)  # t + R p
                self._cart_bodies.append(
                    self._add_static((0.012, 0.012, 0.39), post, (0.4, 0.4, 0.45, 1))
                )
        # Task 1 takes books from the first shelf, Task 5 puts them on the second.
        spacing = min(0.07, 2 * (_CART[0] - 0.03) / self.n)
        first = (self.load - 1) * self.n
        for i in range(self.n):
            along = (i - (self.n - 1) / 2.0) * spacing
            # Golden-ratio hue steps: every book's colour differs from its
            # neighbours' by ~140°, so colour tells adjacent books apart.
            hue = (hue0 + i * _GOLDEN) % 1.0
            colour = (*colorsys.hsv_to_rgb(hue, 0.7, 0.75), 1.0)
            spec = ObjectSpec(
                f"book{first + i + 1}",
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
        self._colours = {name: o.spec.rgba for name, o in self._objects.items()}

    def _user_move_robot(self, command: UserMoveRobot) -> CommandResult:
        """Let the user push the wheelchair; the push takes its time (base speed)."""
        before = self._truth
        result = super()._user_move_robot(command)
        dist = math.hypot(self._truth.x - before.x, self._truth.y - before.y)
        self._wait(Wait(dist / self.robot_config.speed))
        return result

    #: The hand camera's images are recorded for the truth (:attr:`hand_views`).
    evaluates_hand_frames = True

    def _hand_acquired(self, frame: Frame) -> None:
        """Record the objects a hand-camera image shows. EVALUATOR ONLY.

        An object counts with at least the hand camera's ``min_pixels`` of its
        own in the id buffer (occlusion included), as the detector needs.
        """
        assert frame.seg is not None
        ids = np.where(frame.seg >= 0, frame.seg & 0xFFFFFF, -1)
        bodies, counts = np.unique(ids, return_counts=True)
        shown = {
            int(b)
            for b, n in zip(bodies, counts, strict=True)
            if n >= HAND_CAMERA.min_pixels
        }
        self.hand_views.append(
            frozenset(n for n, o in self._objects.items() if o.body in shown)
        )

    def _hand_camera(self, request: HandCameraRequest) -> tuple[Percept, ...]:
        """Take a hand-camera image; the evaluator records the books its percepts are."""
        percepts = super()._hand_camera(request)
        self._hand_detected(request.category, percepts)
        return percepts

    def _hand_detected(self, category: str, percepts: tuple[Percept, ...]) -> None:
        """Record the books a hand-camera image's percepts are. EVALUATOR ONLY.

        A book percept is the book whose true top face lies nearest it, within
        the book's half depth plus :data:`_PERCEPT_MARGIN` across and a book's
        height up or down (:attr:`hand_detected`, one entry per image; none
        for another class's image).
        """
        books = {
            n: o.position for n, o in self._objects.items() if o.spec.category == "book"
        }
        detected: set[str] = set()
        if books and percepts and category == "book":
            names = list(books)
            tops = np.array([books[n] for n in names], dtype=float)
            tops[:, 2] += _BOOK[2]
            points = self._truth.from_frame(np.array([q.position for q in percepts]))
            across, up = _BOOK[1] + _PERCEPT_MARGIN, 2.0 * _BOOK[2]
            detected = {names[i] for i in nearest_within(points, tops, across, up)}
        self.hand_detected.append(frozenset(detected))

    def _grasp(self, command: Grasp) -> CommandResult:
        """Grasp, and record which book the gripper took (evaluator only)."""
        result = super()._grasp(command)
        held = self._held()
        if result.success and held is not None:
            self.grasped.append(held.spec.name)
        return result

    def _place(self, command: Place) -> CommandResult:
        """Put the held book down; placing by force-torque control squares it up.

        A book put on the second shelf ends standing across it as the books of
        the first shelf do (the cart's yaw), one put on the holder along the
        holder, whatever the wheelchair's heading.
        """
        held = self._held()
        result = super()._place(command)
        if not result.success or held is None or held.spec.category != "book":
            return result
        if self._on_second_shelf(held):
            self._set_object(held, held.position, math.radians(CART_MU[2]))
        elif self._on_holder(held):
            self._set_object(held, held.position, self._objects["holder"].yaw)
        return result

    def _handlers(self) -> dict[type, Callable[[Any], CommandResult]]:
        """Return the base world's handlers and the book holder's and cart's."""
        return {
            **super()._handlers(),
            OperateHolder: self._operate_holder,
            CatalogueBook: self._catalogue_book,
            ReplaceCart: self._replace_cart,
        }

    def _replace_cart(self, command: ReplaceCart) -> CommandResult:
        if self.load >= self.carts:
            return CommandResult(False, f"all {self.carts} cart(s) are done")
        if self._held() is not None:
            return CommandResult(False, "the robot holds a book of this cart")
        books = [f"book{(self.load - 1) * self.n + i + 1}" for i in range(self.n)]
        if any(b not in self._objects for b in books) or any(
            self._on_holder(self._objects[b]) for b in books
        ):
            return CommandResult(False, "a book of this cart is not on it")
        for name in books:
            self._finished[name] = self._state_of(name)
        for name in ("cart", *books):
            p.removeBody(self._objects.pop(name).body, physicsClientId=self.client)
        for body in self._cart_bodies:
            p.removeBody(body, physicsClientId=self.client)
            if body in self._surfaces:
                self._surfaces.remove(body)
        self.load += 1
        # The new cart is pushed in by someone else: about the same place, unseen.
        self._spawn_cart(self._rng.uniform(-0.02, 0.02, 2), self._rng.uniform(0, 1))
        return CommandResult(True, f"cart {self.load} of {self.carts} in place")

    def _on_holder(self, book: _Object) -> bool:
        holder = self._objects["holder"]
        return bool(
            not book.held
            and np.hypot(*(book.position[:2] - holder.position[:2])) < max(_HOLDER[:2])
            and abs(book.position[2] - _BOOK[2] - (holder.position[2] + _HOLDER[2]))
            < 0.02
        )

    def _on_second_shelf(self, book: _Object) -> bool:
        yaw = math.radians(CART_MU[2])
        local = Pose2D(*self.second_shelf, yaw).to_frame(
            np.array([book.position], dtype=float)
        )[0]
        return bool(
            not book.held
            and abs(local[0]) <= _CART[0]
            and abs(local[1]) <= _CART[1]
            and abs(book.position[2] - _BOOK[2] - _SHELF_TOP[1]) < 0.02
        )

    def _state_of(self, name: str) -> BookState:
        return BookState(
            name in self.catalogued, self._on_second_shelf(self._objects[name])
        )

    def book_states(self) -> dict[str, BookState]:
        """Return every book's end state so far, the replaced carts' books included.

        Ground truth, for tests and scoring, never for the executor.
        """
        states = dict(self._finished)
        for name, obj in self._objects.items():
            if obj.spec.category == "book":
                states[name] = self._state_of(name)
        return states

    def grounding(self) -> dict[str, dict[str, dict[str, object]]]:
        """Return :func:`grounding` for this world's ``n``."""
        return grounding(self.n)

    def descriptions(self) -> dict[str, dict[str, object]]:
        """Return :func:`descriptions` for this world's ``n`` and ``carts``."""
        return descriptions(self.n, self.carts)

    def problem_text(self) -> str:
        """Return the PDDL problem of cataloguing every book of every cart."""
        return library_problem(self.n, self.carts)

    def expected_positions(self) -> dict[str, tuple[float, float]]:
        """Return the seed's μ for the cart and the holder, and the table's place."""
        return {"cart": CART_MU[:2], "holder": HOLDER_MU[:2], "table": _TABLE_XY}

    def _book_on_holder(self) -> _Object | None:
        return next(
            (
                o
                for o in self._objects.values()
                if o.spec.category == "book" and self._on_holder(o)
            ),
            None,
        )

    def _operate_holder(self, command: OperateHolder) -> CommandResult:
        book = self._book_on_holder()
        if book is None:
            return CommandResult(False, "there is no book on the holder")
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

    def _catalogue_book(self, command: CatalogueBook) -> CommandResult:
        book = self._book_on_holder()
        if book is None or not book.open:
            return CommandResult(False, "there is no open book on the holder")
        self.catalogued.add(book.spec.name)
        return CommandResult(True, f"catalogued {book.spec.name}")

    def overview_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """Return an eye behind the cart station, above the scene."""
        return np.array([-1.0, 1.2, 2.4]), np.array([1.0, -0.4, 0.5])
