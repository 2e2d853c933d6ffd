"""Why the first shelf shows no book to take, in what the robot knows (library, Task 1).

The sweep's truth (:mod:`executor.scenarios.library.truth`) checks each claim
against the books a person took away and the books each hand-camera image
showed or the detector gave.
"""

from __future__ import annotations

from executor.core.outcome import GONE
from executor.scenarios.library.second_shelf import NOT_DETECTED
from executor.scenarios.library.shelves import CartLayout


def first_shelf_empty(
    book: str, looks: int, near_level: bool, layout: CartLayout | None, taken: int
) -> str:
    """Return why the first shelf shows no book to take, and what that says.

    With nothing near the shelf's level in any of the ``looks`` overviews:
    the books the first look showed (``layout``) and no grasp took yet
    (``taken`` so far) should still stand there (gone, or out of sight); once
    every one of them was taken, ``book`` is one the first look did not show,
    and the hand camera has not detected it since (gone, moved out of view, or
    missed by the detector). Nothing more is said with a face near the level,
    or before the first look.

    >>> import numpy as np
    >>> row = CartLayout(np.zeros(2), np.array([1.0, 0.0]), 0.06, 2, 0.9)
    >>> first_shelf_empty("book3", 12, False, row, 1).endswith(f"stand: book3 {GONE}")
    True
    >>> first_shelf_empty("book3", 12, False, row, 2).endswith(f"taken: book3 {NOT_DETECTED}")
    True
    >>> first_shelf_empty("book3", 12, True, row, 2)
    'the hand camera sees no book on the first shelf'
    """
    why = "the hand camera sees no book on the first shelf"
    if layout is None or near_level:
        return why
    left = layout.books - taken
    if left > 0:
        # Where the first look saw the row, the books not taken yet stand
        # still: none near the shelf's level in every overview.
        return why + (
            f": none near its level in {looks} hand-camera overviews, "
            f"where {left} of the {layout.books} books the first look showed "
            f"should still stand: {book}{_more(left)} {GONE}"
        )
    shown = f"{layout.books} book{'s' if layout.books != 1 else ''}"
    return why + (
        f": none near its level in {looks} hand-camera overviews, and the "
        f"{shown} the first look showed are taken: {book} {NOT_DETECTED}"
    )


def _more(left: int) -> str:
    """Return the books still to take besides the current one, in words.

    >>> _more(1), _more(3)
    ('', ' and 2 more')
    """
    return "" if left <= 1 else f" and {left - 1} more"
