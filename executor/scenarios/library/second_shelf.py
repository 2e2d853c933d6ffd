"""Task 5 of the library: a book goes on the cart's second shelf (seed 000, Sec. III).

:class:`SecondShelf` holds the skill and what it needs: where the second shelf's
row is (from the cart anchor and the first shelf's layout, corrected by the hand
camera when the anchor is less accurate than the row needs), the spot beside the
row's end book, the check that a book let go stands, and the last look at the
whole row once a cart's last book is on it. :class:`LibrarySkills
<executor.scenarios.library.skills.LibrarySkills>` mixes it in; the hand camera's
looks, the fine approach and the place command are its.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

import worlds
from anchoring.accuracy import AccuracyRequirement
from executor.resolution.accuracy import LEVEL
from executor.scenarios.library.along_shelf import along_shelf, moved_books, seen_twice
from executor.scenarios.library.config import LibraryConfig, needs
from executor.scenarios.library.row_search import along_row, search_row
from executor.scenarios.library.shelves import (
    CartLayout,
    count_with_close_looks,
    end_shift,
    far_end,
    gap_windows,
    on_level,
    row_count,
    row_end,
    row_gap,
    row_middle,
    stands_at,
)
from executor.scenarios.library.state import LibraryState, planar_cov
from executor.skills import SkillCall, SkillContext, SkillResult, position_of

__all__ = ["GONE_LEVEL", "NOT_DETECTED", "SecondShelf"]

#: A gap between neighbouring books seen on the second shelf this many
#: spacings wide may hold a book the overviews did not tell apart: a merged
#: pair's face lies 1.5 spacings from its neighbours, a missing book leaves 2.
GAP = 1.25

#: What the second shelf's looks say of a book they do not show: only that the
#: detector gave no percept of it (the library truth checks that against the
#: books each image's percepts were).
NOT_DETECTED = "not detected (gone, moved out of view, or missed by the detector)"

#: A hand-camera face within this height (m) of a shelf's level, though off the
#: level's tolerance, may be a book there: no overview showing one says a book
#: is gone (the second shelf is 0.35 m below the first).
GONE_LEVEL = 0.12


class SecondShelf:
    """Task 5 and its checks, mixed into the library's skills.

    Attributes:
        config: The robot's knowledge of the furniture and its look heights.
        state: The run's state of the skills.
    """

    config: LibraryConfig
    state: LibraryState

    if TYPE_CHECKING:  # the library's skills provide the hand camera and the arm

        def _look(
            self, ctx: SkillContext, point: tuple[float, ...] | np.ndarray
        ) -> list[np.ndarray]: ...

        def _faces(
            self, ctx: SkillContext, point: tuple[float, ...] | np.ndarray
        ) -> list[tuple[np.ndarray, worlds.Percept]]: ...

        def _fine_approach(
            self,
            ctx: SkillContext,
            coarse: np.ndarray,
            accept: Callable[[np.ndarray], bool],
            symbol: str | None = None,
            faces: list[np.ndarray] | None = None,
        ) -> np.ndarray | None: ...

        def _place(
            self, ctx: SkillContext, book: str, spot: tuple[float, ...]
        ) -> SkillResult: ...

    def put_on_cart_tolerances(self, args: tuple[str, ...]) -> dict[str, float]:
        """Return what Task 5 needs of the cart in the skill's present state.

        Only the row's first book is placed from the cart anchor (``NEEDS``'
        shelf margin). The next ones are placed beside the row's end book, which
        must be seen: the overview is taken above where it should stand
        (``hand_view``), and a book counts as on the shelf within
        ``shelf_length`` of the shelf's middle (from the cart anchor), so the
        cart may be off by the end book's margin to the shelf's end, minus half
        a book.
        """
        layout, done = self.state.layout, self.state.on_second_shelf
        if done == 0 or layout is None:
            return {}
        spacing = self._shelf2_spacing(layout)
        end = abs((done - 1 - 0.5 * (layout.books - 1)) * spacing)
        margin = self.config.shelf_length - end - 0.5 * self.config.min_spacing
        return {"cart": max(min(self.config.hand_view, margin), 1e-3)}

    def _shelf2_spacing(self, layout: CartLayout) -> float:
        """Return the spacing of the books put on the second shelf (m)."""
        return min(
            max(layout.spacing, self.config.min_spacing), self.config.shelf2_spacing
        )

    def put_on_cart(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """Task 5: put the book on the cart's second shelf, next to the ones there.

        The hand camera's overview of the second shelf shows the books already
        put there; a close look at the last of their row places the new one
        beside it. The first goes where the row must start to end up centred on
        the shelf (from the cart anchor and the first shelf's layout).
        """
        book = call.args[0]
        if book in self.state.lost and book not in ctx.held:
            return SkillResult(False, self.state.lost[book])
        cart = position_of(call, "cart")
        layout = self.state.layout
        if layout is None:
            return SkillResult(False, "the cart's shelves were never looked at")
        done = self.state.on_second_shelf
        if book in self.state.put and done >= layout.books and book not in ctx.held:
            # Put there already, the row's last look failed: it looks again.
            middle, normal, level = self._second_row(ctx, cart, layout)
            return self._row_done(ctx, middle, normal, layout, level, SkillResult(True))
        self.state.relation.cart_seen(ctx)
        self.state.relation.record_holder(ctx, book, call.anchors["holder"])
        if not self._cart_fine(call):
            cart = self._cart_from_row(ctx, cart, layout)
        middle, normal, level = self._second_row(ctx, cart, layout)
        shelf = level - self.config.book_top
        spacing = self._shelf2_spacing(layout)
        first = middle - 0.5 * (layout.books - 1) * spacing * layout.axis
        # Above where the row's end book should stand: it is then in view whatever
        # the row's length (a full row is nearly as long as the overview is wide).
        view = first + max(done - 1, 0) * spacing * layout.axis if done else middle
        placed, looks, near = self._row_seen(ctx, view, middle, normal, level, done)
        if done and not placed:
            # The row must be in view: the cart anchor is off (a recovery
            # detects it and tries again), the book is still in the hand.
            why = "the hand camera sees no book of the second shelf's row"
            if not near:
                end_book = self.state.put[-1]
                why += (
                    f": none near its level in {looks} hand-camera overviews "
                    f"above the row's end and along the shelf's length, where "
                    f"{end_book} was put: {end_book} {NOT_DETECTED}"
                )
            return SkillResult(False, why)
        if placed and done:
            # Next to the row's end book, looked at closely: seen from afar a
            # book's position is biased toward the middle of the view.
            end = max(placed, key=lambda p: float((p[:2] - middle) @ layout.axis))
            found = self._row_end(ctx, end, level, spacing, layout)
            if isinstance(found, SkillResult):
                return found
            # Where the hand camera sees the end book, less its offset from
            # the arm, is where the arm put it.
            spot = found - self.state.hand_offset() * layout.axis
            # The row's end book, looked at closely, stands a spacing back.
            beside: np.ndarray | None = spot - spacing * layout.axis
        else:
            spot, beside = first, None
        result = self._place(ctx, book, (*spot, shelf + self.config.place_height))
        if not result.success:
            return result
        if not self._stands(ctx, spot, beside, level, normal, layout.axis):
            # The book is out of the hand: say where it went, for every attempt.
            self.state.lost[book] = (
                f"{book} was let go on the second shelf, and the hand camera does "
                "not see it standing there (it may have fallen off the shelf)"
            )
            return SkillResult(False, self.state.lost[book])
        self.state.on_second_shelf += 1
        self.state.put.append(book)
        if self.state.on_second_shelf >= layout.books:
            # The row ends at the book just put (seen standing there), and runs
            # back along the axis: its middle as the books stand, not as the
            # cart anchor puts it (a cart seen with its first shelf emptied is
            # off by centimetres, and would shift the last looks off the row).
            books = row_middle(
                spot, middle, layout.axis, self.state.on_second_shelf, spacing
            )
            return self._row_done(ctx, books, normal, layout, level, result)
        return result

    def _stands(
        self,
        ctx: SkillContext,
        spot: np.ndarray,
        beside: np.ndarray | None,
        level: float,
        normal: np.ndarray,
        axis: np.ndarray,
    ) -> bool:
        """Say whether the book just let go at ``spot`` is seen standing there.

        Let go is no proof: a book let go beyond the shelf's end falls. A top
        face at the shelf's level within a book's thickness of the spot shows
        it stands (a face seen close up is biased by up to about half that),
        or, its far part hidden under the first shelf, one in front of the
        spot where the row puts it (:func:`stands_at`); no face nearer the
        row's end book (``beside``) than the spot, which is the end book's. A
        close look that shows none (the face not segmented apart from its
        neighbour's) is followed by one from the overview's height. A face the
        close look, straight above the spot, shows is one measurement of the
        hand camera's offset from the arm along the row (``axis``).
        """
        for height in (-self.config.close_drop, self.config.overview_height):
            standing = [
                p
                for p in self._standing(ctx, (*spot, level + height), spot, normal)
                if abs(p[2] - level) < self.config.level_tolerance
                and (
                    beside is None
                    or np.hypot(*(p[:2] - spot)) < np.hypot(*(p[:2] - beside))
                )
            ]
            if standing:
                if height < 0.0:
                    seen = min(standing, key=lambda p: float(np.hypot(*(p[:2] - spot))))
                    self.state.hand_offsets.append(float((seen[:2] - spot) @ axis))
                return True
        return False

    def _standing(
        self,
        ctx: SkillContext,
        point: tuple[float, ...],
        spot: np.ndarray,
        normal: np.ndarray,
    ) -> list[np.ndarray]:
        """Return the faces seen from above ``point`` that may be the book at ``spot``.

        ``normal`` points from the row toward the robot; a face's outline is
        hidden when less than all of it is visible (``visible_fraction``).
        """
        axis = self.state.layout.axis if self.state.layout is not None else normal
        return [
            p
            for p, percept in self._faces(ctx, point)
            if stands_at(
                p,
                percept.attributes.get("visible_fraction", 1.0) < 1.0,
                spot,
                axis,
                -normal,
                self.config.min_spacing,
                self.config.book_depth,
            )
        ]

    def _row_seen(
        self,
        ctx: SkillContext,
        view: np.ndarray,
        middle: np.ndarray,
        normal: np.ndarray,
        level: float,
        done: int,
    ) -> tuple[list[np.ndarray], int, bool]:
        """Return the second shelf's faces seen from above ``view``, and how.

        Returns the faces at the second shelf's level, depth and length, how
        many overviews were taken and whether one showed a face near the level
        (within ``GONE_LEVEL``). Once books stand there (``done``), the
        overviews are a row search (:func:`search_row`): above ``view``, then
        spread along the row within ``hand_view`` of it, until one shows a
        face there, up to :data:`GONE_LOOKS` in all; a search that found none
        is followed by overviews along the shelf's whole length
        (:meth:`_along_shelf`), and the faces two of those show
        (:meth:`_seen_twice`) are the row's, moved there. Before, one overview.
        """
        axis = self.state.layout.axis if self.state.layout is not None else normal
        near = False

        def overview(point: np.ndarray) -> list[np.ndarray]:
            nonlocal near
            seen = self._look(ctx, (*point, level + self.config.overview_height))
            near |= bool(on_level(seen, level, GONE_LEVEL))
            return [
                p
                for p in seen
                if abs(p[2] - level) < self.config.level_tolerance
                and abs(float((p[:2] - middle) @ normal)) < self.config.shelf_depth
                and abs(float((p[:2] - middle) @ axis)) < self.config.shelf_length
            ]

        def shows_row(looks: list[list[np.ndarray]]) -> bool:
            return bool(looks[-1]) or not done

        def spread(_: list[list[np.ndarray]], left: int) -> list[np.ndarray]:
            return along_row(view, axis, 0.5 * self.config.hand_view, left)

        search = search_row(overview, [view], spread, shows_row)
        if search.found:
            return search.last, search.taken, True
        # None where the row should stand: a person may have moved the row's
        # books along the shelf. Overviews along its whole length; books seen
        # there twice are the row now.
        covered = float((view - middle) @ axis)
        wide = [overview(middle + t * axis) for t in self._along_shelf(covered)]
        found = self._seen_twice(wide, middle, axis)
        return found, search.taken + len(wide), near or bool(found)

    def _second_row(
        self, ctx: SkillContext, cart: np.ndarray, layout: CartLayout
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """Return the second shelf row's middle, its normal toward the robot, its level.

        The level is the height of the book tops standing there.
        """
        pose = ctx.world.pose_belief()
        normal = np.array([-layout.axis[1], layout.axis[0]])
        row = cart[:2] + layout.offset
        if float(normal @ (np.array([pose.x, pose.y]) - row)) < 0.0:
            normal = -normal
        middle = row + self.config.shelf_step * normal
        return middle, normal, layout.top - self.config.shelf_drop

    def _cart_fine(self, call: SkillCall) -> bool:
        """Say whether the cart anchor places the shelves' rows as Task 5 needs.

        The rows are placed from the cart anchor plus the layout's offset,
        which carries the error of the cart anchor it was measured from: their
        covariances add. Eq. 1 of the sum at the tolerance the skill states in
        its present state (:meth:`put_on_cart_tolerances`, else ``NEEDS``'),
        against the accuracy mode's level.
        """
        cov = planar_cov(call.anchors["cart"])
        if cov is None or self.state.layout_cov is None:
            return False
        eps = {
            **needs(self.config)["put-on-cart"].tolerance_of(call.args),
            **self.put_on_cart_tolerances(call.args),
        }["cart"]
        cov = cov + self.state.layout_cov
        return AccuracyRequirement((eps, eps), LEVEL).accuracy(cov) >= LEVEL

    def _cart_from_row(
        self, ctx: SkillContext, cart: np.ndarray, layout: CartLayout
    ) -> np.ndarray:
        """Return the cart's position from the first shelf's row, by hand camera.

        Books are taken from the row's end nearest the robot, so its other end
        book stands where the first look saw it, in the cart's frame. One
        overview above where the cart anchor puts it finds it
        (:func:`end_shift`) and moves the cart by as much. The cart anchor as it
        is when no book is left there or none is seen.
        """
        state = self.state
        if state.taken >= layout.books or state.far == 0:
            return cart
        end = far_end(layout, state.far, cart)
        seen = self._look(ctx, (*end, layout.top + self.config.overview_height))
        row = on_level(seen, layout.top, self.config.level_tolerance)
        shift = end_shift(row, end, layout, state.far)
        if shift is None:
            return cart
        moved = np.array(cart, dtype=float)
        moved[:2] += shift
        ctx.trace.emit(
            "anchoring",
            ctx.world.time,
            operation="hand",
            symbol="cart",
            position=moved.tolist(),
            detail="from the first shelf's end book",
        )
        return moved

    def _row_end(
        self,
        ctx: SkillContext,
        end: np.ndarray,
        level: float,
        spacing: float,
        layout: CartLayout,
    ) -> np.ndarray | SkillResult:
        """Return the spot beside the row's end book (:func:`row_end`), or why not."""

        def approach(start: np.ndarray, faces: list[np.ndarray]) -> np.ndarray | None:
            near = lambda p: abs(p[2] - level) < self.config.level_tolerance  # noqa: E731
            return self._fine_approach(ctx, start, near, faces=faces)

        spot = row_end(approach, end, spacing, layout)
        return SkillResult(False, spot) if isinstance(spot, str) else spot

    def _row_done(
        self,
        ctx: SkillContext,
        middle: np.ndarray,
        normal: np.ndarray,
        layout: CartLayout,
        level: float,
        result: SkillResult,
    ) -> SkillResult:
        """Look at the whole second-shelf row once the cart's last book is on it.

        ``middle`` is the row's middle (:func:`row_middle`, from where its last
        book stands). The books put there earlier were out of the robot's sight since (a
        person may have moved one, or taken it away), so the claim that they all
        stand on the second shelf rests on this last look at the row (a row
        search of hand-camera overviews, :func:`search_row`), not on each
        book's own check look. A search that spent its budget short of the
        books put is followed by overviews along the shelf's whole length
        (:meth:`_along_shelf`): a book moved along it stands off the row, and
        counts where it stands (:func:`moved_books`). Books still not seen
        are said not detected only then, and when no face near the level lay
        off the shelf.
        """
        # Faces near the shelf's level off it, or at its level beyond its
        # depth (the row placed from a cart anchor off by decimetres): a book
        # may stand there, so none is said gone.
        off: list[np.ndarray] = []

        def overview(along: float, height: float | None = None) -> list[np.ndarray]:
            """The second shelf's faces seen from above the row, ``along`` it.

            From the overview's height above the level, or ``height``.
            """
            centre = middle + along * layout.axis
            if height is None:
                height = self.config.overview_height
            seen = self._look(ctx, (*centre, level + height))
            on: list[np.ndarray] = []
            for p in seen:
                at_level = abs(p[2] - level) < self.config.level_tolerance
                # At the second shelf's level and depth, not along it: a cart
                # predicted off by centimetres (accuracy mode) shifts its ends.
                deep = abs(float((p[:2] - middle) @ normal)) < self.config.shelf_depth
                if at_level and deep:
                    on.append(p)
                elif abs(p[2] - level) < GONE_LEVEL:
                    off.append(p)
            return on

        # Two overviews, above each half of the row: one, above its middle,
        # may cut off a full row's end books. An end book may be cut off by
        # both views' borders: one more overview above each end of the row
        # seen, and the books counted again over all. Then more, spread along
        # the row, until every book put there is seen (:func:`search_row`).
        spacing = self._shelf2_spacing(layout)
        quarter = 0.25 * layout.books * spacing
        put = self.state.on_second_shelf
        # The books are counted once both overviews of a pair are taken (the
        # halves', the ends'): the looks after a pair's first are listed here.
        pending = {1}
        ends_taken = False

        def every_book(looks: list[list[np.ndarray]]) -> bool:
            if len(looks) in pending:
                return False
            return self._books_seen(looks, layout.axis) >= put

        def more(looks: list[list[np.ndarray]], left: int) -> list[float]:
            nonlocal ends_taken
            faces = [p for look in looks for p in look]
            if not ends_taken and faces:
                ends_taken = True
                pending.add(len(looks) + 1)
                along = [float((p[:2] - middle) @ layout.axis) for p in faces]
                return [min(along), max(along)]
            ends_taken = True
            return [float(t) * 2.0 * quarter for t in np.linspace(-1.0, 1.0, left)]

        search = search_row(overview, [-quarter, quarter], more, every_book)
        looks = [list(look) for look in search.looks]
        seen = self._books_seen(looks, layout.axis)
        gap = seen < put and row_gap(looks, layout.axis) >= GAP * spacing
        if gap:
            counted = self._count_gaps(looks, layout.axis, middle, spacing, overview)
            seen = max(seen, min(counted, put))
        taken = len(looks)
        if seen < put and search.spent:
            # The row comes short: a book moved along the shelf may stand
            # beyond the row's looks. Overviews along the shelf's whole length.
            row = [p for look in looks for p in look]
            wide = [overview(t) for t in self._along_shelf()]
            taken += len(wide)
            faces = self._seen_twice(wide, middle, layout.axis)
            depth = self.config.book_depth
            margin = max(spacing, depth)
            seen += moved_books(row, faces, middle, layout.axis, margin, depth)
        if seen < put:
            gone = not gap and not off and search.spent
            return SkillResult(False, self._row_short(seen, put, gap, gone, taken))
        return result

    def _along_shelf(self, covered: float = 0.0) -> list[float]:
        """Return where along the second shelf, from its row's middle, overviews cover it.

        :func:`along_shelf`, ``hand_view`` apart, none within half that of
        ``covered``.
        """
        return along_shelf(self.config.shelf_length, self.config.hand_view, covered)

    def _seen_twice(
        self, wide: list[list[np.ndarray]], middle: np.ndarray, axis: np.ndarray
    ) -> list[np.ndarray]:
        """Return the faces on the shelf two overviews along it show (:func:`seen_twice`).

        Within two books' thicknesses of each other along the shelf.
        """
        length, thickness = self.config.shelf_length, self.config.min_spacing
        return seen_twice(wide, middle, axis, length, 2.0 * thickness)

    def _row_short(self, seen: int, put: int, gap: bool, gone: bool, looks: int) -> str:
        """Say why the row's last look fails: ``seen`` of the ``put`` books.

        With a ``gap`` neither the overviews nor the close looks tell apart a
        book the gap may hold, so nothing is said of the others; with
        ``gone``, every face near the shelf's level was on it after ``looks``
        overviews (the row search's whole budget and those along the shelf's
        length), and the books not seen are said not detected: gone, moved
        out of view or missed by the detector, which the robot cannot tell
        apart.
        """
        why = (
            f"the hand camera's overviews of the second shelf show {seen} "
            f"of the {put} books put there"
        )
        if gap:
            return why + (
                ": the overviews show a gap between books of the row, where "
                "one may stand unseen, and the close looks there do not show it"
            )
        if gone:
            names = ", ".join(self.state.put)
            why += (
                f": in {looks} hand-camera overviews of the row and along the "
                f"shelf's length, {put - seen} of {names} {NOT_DETECTED}"
            )
        return why

    def _count_gaps(
        self,
        looks: list[list[np.ndarray]],
        axis: np.ndarray,
        middle: np.ndarray,
        spacing: float,
        overview: Callable[[float, float], list[np.ndarray]],
    ) -> int:
        """Return how many books a row holds, its wide gaps counted by close looks.

        A gap between two books seen, wider than the spacing they were put at:
        a book there may be seen merged with a neighbour (one face between the
        two books' places) or missed in every image. A close look above each
        such stretch of the look that shows most books (``overview(along,
        height)``, ``along`` the row from ``middle``) tells neighbours apart
        (:func:`count_with_close_looks`).
        """
        best = max(looks, key=lambda f: row_count([f], axis))
        books, windows = gap_windows(best, axis, GAP * spacing)
        base = float(middle @ axis)
        close = [
            overview(0.5 * (a + b) - base, -self.config.close_drop) for a, b in windows
        ]
        return count_with_close_looks(books, windows, close, axis, spacing)

    def _books_seen(self, looks: list[list[np.ndarray]], axis: np.ndarray) -> int:
        """Return how many books some overviews of a row show.

        Faces closer than half a book's thickness are one book's (a book seen
        twice, or a split region); a book's top face may also split into
        regions across the shelf's depth, so no more books stand there than
        one look shows along the row (:func:`row_count`).
        """
        row: list[np.ndarray] = []
        for p in (p for look in looks for p in look):
            if all(
                np.hypot(*(p[:2] - q[:2])) >= 0.5 * self.config.min_spacing for q in row
            ):
                row.append(p)
        return min(len(row), row_count(looks, axis))
