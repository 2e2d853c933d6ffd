"""The library's skills (seed 000, Section III, Tasks 1–5), registered with their needs.

Each PDDL action of ``worlds/library/domain.pddl`` is one task step of the book
cataloguing, and :data:`NEEDS` declares, as data, which objects the step needs
anchored by the head camera (``MV::AcquireObjectBySCam``) as target and which as
obstacle; the executor resolves them by the anchoring mode before the skill runs, so
the machine-vision counts of Table I follow from execution:

========================  ===========================  ==========================
action                    seed task                    target / obstacle
========================  ===========================  ==========================
``take-from-cart b l``    Task 1 (1.1 Bh, 1.2 Bc)      cart / holder
``user-moves-robot f t``  the user moves FRIEND        — (the robot moved)
``place-on-holder b``     Task 2 (2.1 Bh, 2.2 Bc)      holder / cart
``open-book b``           Task 3 (3.1 Bh, open)        holder / —
``catalog-book b``        Task 3 (the user)            —
``close-book b``          Task 3 (close)               —
``take-from-holder b``    Task 4 (4.1 Bh)              holder / —
``put-on-cart b l``       Task 5 (5.1 Bc, 5.2 Bh)      cart / holder
``replace-cart l m``      a new cart (Sec. III end)    — (the cart is replaced)
========================  ===========================  ==========================

Books are not head-camera objects: the hand camera finds them (fine approach), on the
cart's first shelf or on the holder. The hand camera also measures the holder while
placing and before taking the book back; the two measurements, combined, refine the
cart–holder relation (:mod:`executor.scenarios.library.relation`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

import anchoring
import worlds
from executor.configuration import AnchoringConfig
from executor.percepts import to_robot_frame, to_world_frame
from executor.scenarios.library.causes import first_shelf_empty
from executor.scenarios.library.config import NEEDS, LibraryConfig, needs
from executor.scenarios.library.reach import parking
from executor.scenarios.library.relation import HolderRelation
from executor.scenarios.library.row_search import along_row, search_row
from executor.scenarios.library.second_shelf import GONE_LEVEL, SecondShelf
from executor.scenarios.library.shelves import (
    CartLayout,
    beyond_ends,
    fit_row,
    on_level,
)
from executor.scenarios.library.state import LibraryState, planar_cov
from executor.skills import (
    Skill,
    SkillCall,
    SkillContext,
    SkillError,
    SkillResult,
    SkillSet,
    position_of,
)
from executor.skills.hand_camera import fine_enough, hand_anchored, hand_look

__all__ = [
    "ANCHORING",
    "ARITY",
    "NEEDS",
    "LibraryConfig",
    "LibrarySkills",
    "fine_enough",
    "needs",
    "skill_set",
]

#: The head camera's objects (cart, holder, table) are furniture nobody moves while
#: the robot works (a replaced cart is found anew): velocity (m/s), acceleration (m/s²).
FURNITURE_SPEED = 1e-3
FURNITURE_ACCEL = 1e-4

#: How the library anchors: a failed head-camera acquisition is repeated up to
#: five times; Reacquire compares colour only, since a region's size changes with
#: the viewpoint (the holder is seen close up from its station, far off from the
#: cart's) and with what lies on it (a book on the holder, books leaving the cart).
ANCHORING = AnchoringConfig(
    retries=5,
    odometry=(0.03, 0.03),  # the user's parking, as LibraryConfig.move_sd
    find=anchoring.FindParams(velocity_std=FURNITURE_SPEED),
    reacquire=anchoring.ReacquireParams(
        signature_tolerances={"hsv": 0.1},
        track=anchoring.TrackParams(
            cycle=anchoring.CycleParams(
                accel_std=FURNITURE_ACCEL, gate_probability=0.999, min_degree=0.5
            ),
            obsolete_after=600.0,
        ),
    ),
)

#: Action -> number of PDDL arguments.
ARITY: dict[str, int] = {
    "take-from-cart": 2,
    "user-moves-robot": 2,
    "put-on-cart": 2,
    "replace-cart": 2,
}


class LibrarySkills(SecondShelf):
    """The skills of the library actions, sharing one run's state.

    Every point the hand camera looks at, the gripper closes at or a book is
    let go at lies within the arm's reach as the robot's published spec states
    it: a point beyond it moves the base toward it first (:func:`parking`), and
    the skill then reports that the robot moved.

    Args:
        config: The robot's knowledge of the furniture and its look heights.
        robot: The robot's published spec (its arm's reach, its base's
            odometry error); None: the library's robot, FRIEND.
    """

    def __init__(
        self,
        config: LibraryConfig | None = None,
        robot: worlds.RobotConfig | None = None,
    ) -> None:
        self.config = config or LibraryConfig()
        self.robot = robot or _friend()
        self.state = LibraryState(relation=HolderRelation(self.config.move_sd))

    def report(self) -> dict[str, Any]:
        """Return what the run adds to its JSON report: the holder's accuracy per book."""
        relation = self.state.relation
        return {
            "holder_variance": [entry["variance"] for entry in relation.variances],
            "holder_accuracy": [entry["accuracy"] for entry in relation.variances],
            "refinements": relation.refinements,
        }

    def skill_set(self) -> SkillSet:
        """Return the registry with this instance's report."""
        return SkillSet(self.registry(), self.report)

    def registry(self) -> dict[str, Skill]:
        """Return action name -> skill, with the declared needs and arities."""
        runs = {
            "take-from-cart": self.take_from_cart,
            "user-moves-robot": self.user_moves_robot,
            "place-on-holder": self.place_on_holder,
            "open-book": self.open_book,
            "catalog-book": self.catalog_book,
            "close-book": self.close_book,
            "take-from-holder": self.take_from_holder,
            "put-on-cart": self.put_on_cart,
            "replace-cart": self.replace_cart,
        }
        states = {"put-on-cart": self.put_on_cart_tolerances}
        return {
            name: Skill(
                self._noting_parking(run),
                arity=ARITY.get(name, 1),
                needs=needs(self.config)[name],
                tolerances=states.get(name),
            )
            for name, run in runs.items()
        }

    def _noting_parking(
        self, run: Callable[[SkillContext, SkillCall], SkillResult]
    ) -> Callable[[SkillContext, SkillCall], SkillResult]:
        """Return ``run`` reporting that the robot moved when it parked closer."""

        def noted(ctx: SkillContext, call: SkillCall) -> SkillResult:
            self.state.parked = False
            result = run(ctx, call)
            if self.state.parked and not result.moved:
                result = replace(result, moved=True)
            return result

        return noted

    def _within_reach(
        self, ctx: SkillContext, point: tuple[float, ...] | np.ndarray
    ) -> np.ndarray:
        """Return a believed-world point in the robot frame, parked within reach.

        A point beyond the arm's reach moves the base toward it first
        (:func:`parking`, ``reach_margin`` inside the reach), so the look or
        the grasp is asked from a new parking, never again from one whose
        reach it exceeds.
        """
        arm = self.robot.arm
        local = to_robot_frame(point, ctx.world.pose_belief())
        if arm is None:
            return local
        move = parking(
            _point(local), arm.reach, self.config.reach_margin, self.robot.motion
        )
        if move is None:
            return local
        target = ctx.world.pose_belief().compose(move)
        result = ctx.world.apply(worlds.MoveTo(target))
        if not result.success:
            raise SkillError(
                f"the base did not park within the arm's reach of "
                f"({', '.join(f'{v:.2f}' for v in point[:2])}): "
                f"{result.message or 'the move failed'}"
            )
        self.state.parked = True
        ctx.trace.emit(
            "parking",
            ctx.world.time,
            point=[float(v) for v in point[:3]],
            distance=float(np.hypot(local[0], local[1])),
            reach=arm.reach,
            pose=[target.x, target.y, target.yaw],
        )
        return to_robot_frame(point, ctx.world.pose_belief())

    def user_moves_robot(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """The user pushes FRIEND to the other station; the robot knows it moved."""
        _, station = call.args
        result = ctx.world.apply(worlds.UserMoveRobot(station))
        if not result.success:
            return SkillResult(False, result.message or f"not moved to {station}")
        return SkillResult(True, result.message, moved=True, pushed=True)

    def take_from_cart(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """Task 1: fine approach by hand camera to a book on the first shelf, grasp.

        The coarse approach is the arm's: it brings the hand camera above the
        cart's first shelf (the cart anchor), whose overview shows the books
        standing there (if none, it looks above the row's two ends, where the
        last ones stand, and along the row: :meth:`_first_row`); the nearest one
        is looked at closely and grasped.
        """
        book = call.args[0]
        cart = position_of(call, "cart")
        pose = ctx.world.pose_belief()
        layout = self.state.layout
        centre = cart[:2] + (layout.offset if layout is not None else 0.0)
        # The row's height as the hand camera measured it (heights do not change
        # with the robot's parking); the head camera's cart height for the first.
        top = layout.top if layout is not None else cart[2] + self.config.book_top
        row, looks, near_level, refit = self._first_row(ctx, centre, top)
        if not row:
            why = first_shelf_empty(book, looks, near_level, layout, self.state.taken)
            return SkillResult(False, why)
        if layout is None or refit:
            percept = call.anchors["cart"].percept
            yaw = None if percept is None else percept.attributes.get("yaw")
            heading = None if yaw is None else float(yaw)
            self.state.layout = layout = self._fit_layout(ctx, row, cart, heading)
            self.state.layout_cov = planar_cov(call.anchors["cart"])
        self.state.relation.cart_seen(ctx)
        robot = np.array([pose.x, pose.y])
        chosen = min(row, key=lambda p: float(np.hypot(*(p[:2] - robot))))
        level = float(np.median([p[2] for p in row]))
        fine = self._fine_approach(
            ctx,
            chosen,
            lambda p: abs(p[2] - level) < self.config.level_tolerance,
            symbol=book,
        )
        if fine is None:
            return SkillResult(False, "the close look lost the book")
        result = self._grasp(ctx, book, fine)
        if result.success:
            if self.state.taken == 0:
                # The row's other end stays: books are taken from the near one.
                along = float((chosen[:2] - cart[:2] - layout.offset) @ layout.axis)
                self.state.far = -1 if along > 0.0 else 1
            self.state.taken += 1
        return result

    def _first_row(
        self, ctx: SkillContext, centre: np.ndarray, top: float
    ) -> tuple[list[np.ndarray], int, bool, bool]:
        """Look for the first shelf's row from above ``centre``, then its ends.

        Returns the top faces of the row seen (empty if none), how many
        overviews were taken, whether one showed a face near the shelf's level
        or above it (within ``GONE_LEVEL`` below it, or higher: the first shelf
        is the upper one), and whether the row was seen above the level the
        first look measured, before any book was taken (that look measured no
        book of the row: the layout is fitted again from this one).

        The overviews are a row search (:func:`search_row`): above the row's
        centre and its two ends (the last books stand there), then spread
        along the row, until one shows the row, up to :data:`GONE_LOOKS` in
        all. Before the first look measured the row there is no row to search
        along: one overview.
        """
        layout = self.state.layout
        first = [centre]
        if layout is not None:
            # The last books stand at the row's ends: look there if not in view.
            half = 0.5 * (layout.books - 1) * layout.spacing * layout.axis
            first += [centre + half, centre - half]
        near = False  # a face near the row's height or above it, off its level
        tolerance = self.config.level_tolerance

        def overview(point: np.ndarray) -> list[np.ndarray]:
            nonlocal near
            seen = self._look(ctx, (*point, top + self.config.overview_height))
            if layout is not None:
                near |= any(float(p[2]) > top - GONE_LEVEL for p in seen)
            return seen

        def above(seen: list[np.ndarray]) -> list[np.ndarray]:
            """The faces above the measured level, before any book is taken."""
            if layout is None or self.state.taken > 0:
                return []
            return [p for p in seen if float(p[2]) >= layout.top + tolerance]

        def shows_row(looks: list[list[np.ndarray]]) -> bool:
            level = None if layout is None else layout.top
            return bool(on_level(looks[-1], level, tolerance) or above(looks[-1]))

        def spread(_: list[list[np.ndarray]], left: int) -> list[np.ndarray]:
            if layout is None:
                return []
            reach = max(0.5 * (layout.books - 1) * layout.spacing, layout.spacing)
            return along_row(centre, layout.axis, reach, left)

        search = search_row(overview, first, spread, shows_row)
        if not search.found:
            return [], search.taken, near, False
        seen = search.last
        row = on_level(seen, None if layout is None else layout.top, tolerance)
        if row:
            return row, search.taken, True, False
        return on_level(above(seen), None, tolerance), search.taken, True, True

    def _fit_layout(
        self,
        ctx: SkillContext,
        row: list[np.ndarray],
        cart: np.ndarray,
        heading: float | None,
    ) -> CartLayout:
        """Fit the first shelf's row from the first overview, extended at its ends.

        A full row is about as long as one overview is wide: its end books may
        be cut off. When the row seen reaches past ``hand_view``, two more
        overviews above each half of it add the books beyond its ends
        (:func:`beyond_ends`).
        """
        layout = fit_row(row, cart, self.config.spacing, heading)
        centre = cart[:2] + layout.offset
        along = [float((p[:2] - centre) @ layout.axis) for p in row]
        if max(-min(along), max(along)) <= self.config.hand_view:
            return layout
        half = 0.25 * layout.books * layout.spacing * layout.axis
        faces = list(row)
        for point in (centre - half, centre + half):
            seen = self._look(ctx, (*point, layout.top + self.config.overview_height))
            level = on_level(seen, layout.top, self.config.level_tolerance)
            faces += beyond_ends(faces, level, centre, layout.axis, layout.spacing)
        return fit_row(faces, cart, self.config.spacing, heading)

    def place_on_holder(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """Task 2: place the held book on the holder (hand camera + force control).

        The hand camera measures the holder's top precisely; the measurement
        also refines the cart–holder relation (relative mode).
        """
        book = call.args[0]
        best = self._measure_holder(ctx, position_of(call, "holder"))
        if best is None:
            return SkillResult(False, "the hand camera does not see the holder")
        x, y, z = to_world_frame(best.position, ctx.world.pose_belief())
        return self._place(ctx, book, (x, y, z + self.config.place_height))

    def open_book(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """Task 3: the automated holder opens the book."""
        return _command(ctx, worlds.OperateHolder(True))

    def catalog_book(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """Task 3: the user catalogues the open book."""
        return _command(ctx, worlds.CatalogueBook())

    def close_book(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """Task 3: the holder closes the book."""
        return _command(ctx, worlds.OperateHolder(False))

    def take_from_holder(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """Task 4: coarse approach above the holder, fine approach to the book, grasp.

        The coarse approach looks at the holder first: a measurement of the holder
        itself, independent of Task 2's (the book lies where Task 2's put it, so
        the book is none), combined with it in the relation net.
        """
        book = call.args[0]
        holder = position_of(call, "holder")
        self._measure_holder(ctx, holder)
        top = holder[2] + self.config.book_top
        seen = self._look(ctx, (*holder[:2], top))
        # Only the book on the holder stands there (the holder is no book).
        on_it = [
            p
            for p in seen
            if np.hypot(*(p[:2] - holder[:2])) < self.config.holder_radius
        ]
        if not on_it:
            return SkillResult(False, "the hand camera sees no book on the holder")
        coarse = min(on_it, key=lambda p: float(np.hypot(*(p[:2] - holder[:2]))))
        fine = self._fine_approach(
            ctx,
            coarse,
            lambda p: abs(p[2] - coarse[2]) < self.config.level_tolerance,
            symbol=book,
        )
        if fine is None:
            return SkillResult(False, "the close look lost the book")
        return self._grasp(ctx, book, fine)

    def replace_cart(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """The finished cart is replaced; its anchor and relations no longer hold."""
        result = ctx.world.apply(worlds.ReplaceCart())
        if not result.success:
            return SkillResult(False, result.message or "the cart was not replaced")
        self.state.layout = None
        self.state.layout_cov = None
        self.state.far = 0
        self.state.taken = 0
        self.state.on_second_shelf = 0
        self.state.put = []
        self.state.relation.cart_replaced()
        return SkillResult(True, result.message, replaced=("cart",))

    def _measure_holder(
        self, ctx: SkillContext, holder: np.ndarray
    ) -> worlds.Percept | None:
        """Look at the holder from above its anchor; feed the measurement to the net.

        Returns:
            The holder's hand-camera percept (the region nearest the anchor), or
            None if the hand camera does not see it.
        """
        above = self._within_reach(ctx, (*holder[:2], holder[2] + 0.3))
        raw = hand_look(ctx, "holder", _point(above))
        if not raw:
            return None
        best = min(
            raw, key=lambda p: float(np.hypot(*(np.array(p.position[:2]) - above[:2])))
        )
        hand_anchored(ctx, "holder", best)
        self.state.relation.holder_measured(ctx, best)
        return best

    def _fine_approach(
        self,
        ctx: SkillContext,
        coarse: np.ndarray,
        accept: Callable[[np.ndarray], bool],
        symbol: str | None = None,
        faces: list[np.ndarray] | None = None,
    ) -> np.ndarray | None:
        """Visual servoing: centre the hand camera over the book until it settles.

        Each close look is taken from straight above the last estimate, the hand
        lowered by ``close_drop`` (closer is finer); it stops once the estimate
        moves less than ``settle`` or after ``close_looks`` looks, and once the
        estimate is fine enough for the gripper (:func:`fine_enough`, from the
        percepts' own covariances), at most after ``max_looks``. The first look
        is taken above the coarse estimate, off-centre (a book seen off-centre
        shows its top face partly); the estimate is the mean of the looks taken
        after it, straight above (independent measurements of one book), or the
        first look if there was only one. Each percept used is traced as
        ``symbol``'s, when given; ``faces``, when given, receives every accepted
        face of the last look (the book's neighbours in view).
        """
        estimate = coarse
        straight: list[np.ndarray] = []
        covs: list[np.ndarray] = []
        for look in range(self.config.max_looks):
            near = (*estimate[:2], estimate[2] - self.config.close_drop)
            seen = [(p, raw) for p, raw in self._faces(ctx, near) if accept(p)]
            if not seen:
                return None
            if faces is not None:
                faces[:] = [p for p, _ in seen]
            fine, percept = min(
                seen, key=lambda face: float(np.hypot(*(face[0][:2] - estimate[:2])))
            )
            moved = float(np.hypot(*(fine[:2] - estimate[:2])))
            if symbol is not None:
                hand_anchored(ctx, symbol, percept)
            if look > 0:
                straight.append(fine)
                covs.append(np.asarray(percept.position_cov, dtype=float)[:2, :2])
            estimate = np.mean(straight, axis=0) if straight else fine
            settled = moved < self.config.settle or look + 1 >= self.config.close_looks
            fine_now = bool(covs) and fine_enough(
                covs, self.config.grasp_tolerance, self.config.grasp_level
            )
            if settled and (fine_now or look == 0 and moved < self.config.settle):
                break
        return estimate

    def _look(
        self, ctx: SkillContext, point: tuple[float, ...] | np.ndarray
    ) -> list[np.ndarray]:
        """Return the book top faces the hand camera sees from above a world point.

        Positions are in the believed world frame.
        """
        return [position for position, _ in self._faces(ctx, point)]

    def _faces(
        self, ctx: SkillContext, point: tuple[float, ...] | np.ndarray
    ) -> list[tuple[np.ndarray, worlds.Percept]]:
        """Return the book top faces seen from above a point, with their percepts."""
        local = self._within_reach(ctx, point)
        pose = ctx.world.pose_belief()
        raw = hand_look(ctx, "book", _point(local))
        return [(to_world_frame(p.position, pose), p) for p in raw]

    def _grasp(self, ctx: SkillContext, book: str, top: np.ndarray) -> SkillResult:
        point = self._within_reach(ctx, (*top[:2], top[2] - self.config.grasp_depth))
        result = ctx.world.apply(worlds.Grasp(_point(point)))
        if not result.success:
            return SkillResult(False, result.message or f"{book} was not grasped")
        ctx.held[book] = _point(point)
        return SkillResult(True, manipulated=(book,))

    def _place(
        self, ctx: SkillContext, book: str, spot: tuple[float, ...]
    ) -> SkillResult:
        if book not in ctx.held:
            return SkillResult(False, f"the robot is not holding {book}")
        local = self._within_reach(ctx, spot)
        result = ctx.world.apply(worlds.Place(_point(local)))
        if not result.success:
            return SkillResult(False, result.message or f"{book} was not put down")
        del ctx.held[book]
        return SkillResult(True, manipulated=(book,))


def _point(v: np.ndarray | tuple[float, ...]) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _command(ctx: SkillContext, command: worlds.Command) -> SkillResult:
    result = ctx.world.apply(command)
    if not result.success:
        return SkillResult(False, result.message or f"{command} failed")
    return SkillResult(True, result.message)


def _friend() -> worlds.RobotConfig:
    """Return FRIEND's spec as the library's world publishes it."""
    from worlds.library import LibraryWorld  # loads the simulator: only here

    return LibraryWorld.default_robot()


def skill_set(robot: worlds.RobotConfig | None = None) -> SkillSet:
    """Return a fresh library skill set (its state starts clean every run).

    Args:
        robot: The spec the world publishes of its robot (the arm's reach);
            None: FRIEND's.
    """
    return LibrarySkills(robot=robot).skill_set()
