"""The library skills' runtime state over one run, and the cart anchor's planar covariance.

:class:`LibraryState` is what the skills learn and record as a run goes on (the
cart's layout, the books taken and put, the hand camera's offset from the
arm); the skills' configuration stays in :mod:`executor.scenarios.library.config`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import anchoring
from executor.scenarios.library.relation import HolderRelation
from executor.scenarios.library.shelves import CartLayout

__all__ = ["LibraryState", "planar_cov"]


@dataclass(slots=True)
class LibraryState:
    """Runtime state of the library skills over one run.

    ``lost`` maps a book let go on the second shelf that the check looks did
    not show standing there to why: it is no longer in the hand, and a later
    attempt to put it there says so. ``parked`` says whether the base moved
    closer during the current skill to keep a point within the arm's reach.
    ``hand_offsets`` are, for each book seen standing by a close look straight
    above where it was let go, how far along the row the hand camera saw it
    from where the arm let it go (m): the hand camera's offset from the arm
    (:meth:`hand_offset`).
    """

    layout: CartLayout | None = None
    layout_cov: np.ndarray | None = None
    far: int = 0
    taken: int = 0
    on_second_shelf: int = 0
    relation: HolderRelation = field(default_factory=HolderRelation)
    #: The books put on the cart's second shelf, in the order of the row.
    put: list[str] = field(default_factory=list)
    lost: dict[str, str] = field(default_factory=dict)
    parked: bool = False
    hand_offsets: list[float] = field(default_factory=list)

    def hand_offset(self) -> float:
        """Return the hand camera's offset from the arm along the second shelf's row (m).

        The mean of the measured offsets and one of zero (none assumed before
        any is measured), so one noisy look moves a spot by half its error.
        The spot beside the row's end book takes it off: a close look that
        sees books a few millimetres off where the arm puts them would
        otherwise lengthen the row by as much at every book, and its last
        books would be let go beyond the shelf's end.

        >>> state = LibraryState(hand_offsets=[0.004, 0.002])
        >>> round(state.hand_offset(), 4)
        0.002
        """
        return sum(self.hand_offsets) / (len(self.hand_offsets) + 1)


def planar_cov(anchor: anchoring.Anchor) -> np.ndarray | None:
    """Return the anchor's planar position covariance, or None without a state."""
    if anchor.state is None:
        return None
    return np.asarray(anchor.state.position_cov, dtype=float)[:2, :2]
