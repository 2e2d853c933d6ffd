"""What the library's skills know of the furniture, and what each task needs anchored.

:class:`LibraryConfig` holds the robot's knowledge of the furniture and its look
heights; :func:`needs` derives from it, per action, the objects the head camera must
anchor and the accuracy (``ε``, m) each must have (``--mode accuracy``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from executor.skills import Needs
from worlds.library import MAX_BOOKS


@dataclass(frozen=True, slots=True)
class LibraryConfig:
    """What the robot knows of the library's furniture, and how it looks.

    Attributes:
        overview_height: Height (m) above a shelf from which the hand camera
            takes an overview (it sees a whole row of books from there).
        shelf_step: How far the second shelf stands out from the first toward
            the robot (m), and ``shelf_drop`` how much lower it is (m).
        book_top: Height (m) of a standing book's top above its shelf.
        book_depth: A standing book's depth (m), across its row.
        level_tolerance: A top face seen within this height (m) of where a
            standing book's top would be counts as a book on that shelf.
        shelf_depth: Half the second shelf's depth (m), across the row.
        shelf_length: Half the second shelf's length (m), along the row.
        holder_radius: A book seen this close (m) to the holder lies on it.
        grasp_depth: The gripper closes this far below a book's top face (m).
        close_looks: Most close looks of one fine approach, unless its estimate
            is not yet fine enough for the gripper (then up to ``max_looks``).
        max_looks: Most close looks of one fine approach in any case.
        settle: The fine approach stops when its estimate moves less (m).
        grasp_tolerance: How far (m) from a book's axis the gripper may close
            and still hold it (the arm's specification); the fine approach looks
            again until its estimate is within it at ``grasp_level``.
        grasp_level: The probability a fine approach's estimate must reach.
        close_drop: A close look is taken this much nearer (m) than the hand
            camera's standard height above the book's top.
        place_height: A book is let go this far above the surface (m).
        spacing: Distance (m) between books when the first shelf's row did not
            show it (a cart of one book).
        shelf2_spacing: Largest distance (m) between books put on the second
            shelf: a full row then leaves room at both ends for the error of
            where the first one goes (it is placed from the cart anchor).
        min_spacing: Smallest distance (m) between them (a book's thickness).
        move_sd: How precisely the user parks the robot at a station (m, rad),
            as the robot believes it.
        hand_view: How far (m) from where the hand camera looks an object may
            lie and still be seen whole: half the smallest half-view of its
            looks (±0.36 m from 0.62 m above the holder, 60° over 72 rows), the
            rest left to the object's own extent.
        clearance: How far off (m) an obstacle's anchor may be for the arm to
            keep clear of it (the cart's shelves and the holder stand over
            0.5 m apart at either station).
        reach_margin: A point beyond the arm's reach moves the base until the
            point lies this far (m) inside it: the close looks' estimate and
            the grasp point move by centimetres from the overview's.

    Raises:
        ValueError: If a length is not positive and finite.
    """

    overview_height: float = 0.5
    shelf_step: float = 0.32
    shelf_drop: float = 0.35
    book_top: float = 0.22
    book_depth: float = 0.18
    level_tolerance: float = 0.06
    shelf_depth: float = 0.2
    shelf_length: float = 0.40
    holder_radius: float = 0.2
    grasp_depth: float = 0.05
    close_looks: int = 3
    max_looks: int = 6
    settle: float = 0.003
    grasp_tolerance: float = 0.01
    grasp_level: float = 0.999
    close_drop: float = 0.15
    place_height: float = 0.12
    spacing: float = 0.05
    shelf2_spacing: float = 0.035
    min_spacing: float = 0.032
    move_sd: tuple[float, float] = (0.03, 0.03)
    hand_view: float = 0.2
    clearance: float = 0.3
    reach_margin: float = 0.05

    def __post_init__(self) -> None:
        values = (
            self.overview_height,
            self.shelf_step,
            self.shelf_drop,
            self.book_top,
            self.book_depth,
            self.level_tolerance,
            self.shelf_depth,
            self.shelf_length,
            self.holder_radius,
            self.grasp_depth,
            self.place_height,
            self.spacing,
            self.shelf2_spacing,
            self.min_spacing,
            self.close_drop,
            self.settle,
            self.grasp_tolerance,
            *self.move_sd,
            self.hand_view,
            self.clearance,
            self.reach_margin,
        )
        if not all(math.isfinite(v) and v > 0.0 for v in values):
            raise ValueError(f"library lengths must be finite and > 0, got {values}")
        if not 1 <= self.close_looks <= self.max_looks:
            raise ValueError(
                f"close_looks must be in [1, max_looks], got {self.close_looks}"
            )
        if not 0.0 < self.grasp_level < 1.0:
            raise ValueError(f"grasp_level must be in (0, 1), got {self.grasp_level}")


def needs(config: LibraryConfig) -> dict[str, Needs]:
    """Return action -> the objects it needs anchored, each with its tolerance.

    The tolerances (m) follow from the skills' own: the hand camera must see
    the cart's row or the holder (``hand_view``); a book is looked for on the
    holder within ``holder_radius``; the first book on the second shelf is put
    from the cart anchor, and a full row (:data:`worlds.library.MAX_BOOKS` at
    ``shelf2_spacing``) leaves ``shelf_length`` minus its half length and half a
    book at either end; an obstacle is kept clear within ``clearance``.

    >>> needs(LibraryConfig())["put-on-cart"].tolerance_of(("book1", "cart1"))
    {'cart': 0.0515, 'holder': 0.3}
    """
    shelf = config.shelf_length - 0.5 * (
        (MAX_BOOKS - 1) * config.shelf2_spacing + config.min_spacing
    )
    view, clear = config.hand_view, config.clearance
    return {
        "take-from-cart": Needs(
            ("cart",), ("holder",), (("cart", view), ("holder", clear))
        ),
        "user-moves-robot": Needs(),
        "place-on-holder": Needs(
            ("holder",), ("cart",), (("holder", view), ("cart", clear))
        ),
        "open-book": Needs(("holder",), (), (("holder", clear),)),
        "catalog-book": Needs(),
        "close-book": Needs(),
        "take-from-holder": Needs(("holder",), (), (("holder", config.holder_radius),)),
        "put-on-cart": Needs(
            ("cart",), ("holder",), (("cart", round(shelf, 6)), ("holder", clear))
        ),
        "replace-cart": Needs(),
    }


#: Action -> the objects it needs anchored (targets first, then obstacles) and
#: the accuracy it needs of each, for the default :class:`LibraryConfig`.
NEEDS: dict[str, Needs] = needs(LibraryConfig())
