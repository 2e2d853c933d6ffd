"""Looking at a row of books until every book is seen or the search budget is spent.

A hand-camera overview that misses a book is no evidence that the book is gone:
the segmenter may have merged its top face with a neighbour's, the view's border
cut it, or the detector simply missed it. Every look at a cart's row that may
end with "gone" (the first shelf's books before Task 1's grasp, the second
shelf's end book before Task 5's placing, the whole second-shelf row once a
cart's last book is on it) runs :func:`search_row`: overviews from the points
the task plans first, then more spread along the row, until the looks show what
was looked for or :data:`~executor.resolution.absence.GONE_LOOKS` overviews
were taken (a book missed with probability 0.5 in each image is missed in all
of them about twice in 10 000). Only a search that spent its budget
(:attr:`RowSearch.spent`) lets a task say that books are gone.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from executor.resolution.absence import GONE_LOOKS

__all__ = ["RowSearch", "along_row", "search_row"]

#: The faces one overview shows (believed world frame, x, y, z).
Faces = list[np.ndarray]
#: Where an overview is taken from, as the task names it (a point, a distance
#: along the row).
Point = TypeVar("Point")


@dataclass(frozen=True, slots=True)
class RowSearch:
    """What the overviews of a row showed.

    Attributes:
        looks: The faces each overview showed, in the order taken.
        found: The last overview completed what was looked for.
        budget: The most overviews the search could take.
    """

    looks: tuple[tuple[np.ndarray, ...], ...]
    found: bool
    budget: int = GONE_LOOKS

    def __post_init__(self) -> None:
        if not 1 <= len(self.looks) <= self.budget:
            raise ValueError(
                f"a row search takes 1 to {self.budget} overviews, "
                f"got {len(self.looks)}"
            )

    @property
    def spent(self) -> bool:
        """Return True if the search took its whole budget without finding it."""
        return not self.found and len(self.looks) >= self.budget

    @property
    def taken(self) -> int:
        """Return how many overviews were taken."""
        return len(self.looks)

    @property
    def last(self) -> Faces:
        """Return the faces the last overview showed."""
        return list(self.looks[-1])


def search_row(
    overview: Callable[[Point], Faces],
    first: Sequence[Point],
    more: Callable[[list[Faces], int], Sequence[Point]],
    found: Callable[[list[Faces]], bool],
    budget: int = GONE_LOOKS,
) -> RowSearch:
    """Look at a row from above ``first``, then from ``more``, until ``found``.

    Args:
        overview: One overview from above a point: the faces it shows.
        first: The points the task looks from first, in order.
        more: Given the looks so far and how many the budget leaves, the
            next points (asked again once those are used; none ends the search).
        found: Whether the looks so far show what is looked for.
        budget: The most overviews taken.

    Returns:
        The looks taken, and whether they found it.

    Raises:
        ValueError: If there is no first point or the budget is below 1.

    >>> row = [np.array([x, 0.0, 1.0]) for x in (0.0, 0.5)]
    >>> view = lambda p: [f for f in row if abs(f[0] - p[0]) < 0.2]
    >>> spread = lambda looks, left: along_row(np.zeros(2), np.array([1.0, 0.0]),
    ...     0.5, left)
    >>> seen = lambda looks: len(looks[-1]) > 0
    >>> search = search_row(view, [np.array([0.25, 0.0])], spread, seen, budget=4)
    >>> search.found, search.taken, search.spent
    (True, 3, False)
    >>> row = []
    >>> search = search_row(view, [np.array([0.25, 0.0])], spread, seen, budget=4)
    >>> search.found, search.taken, search.spent
    (False, 4, True)
    """
    if not first or budget < 1:
        raise ValueError("a row search needs a first point and a budget of 1 or more")
    queue = list(first)
    looks: list[Faces] = []
    while len(looks) < budget:
        if not queue:
            queue = list(more(looks, budget - len(looks)))[: budget - len(looks)]
            if not queue:
                break
        looks.append(overview(queue.pop(0)))
        if found(looks):
            return RowSearch(tuple(tuple(f) for f in looks), True, budget)
    return RowSearch(tuple(tuple(f) for f in looks), False, budget)


def along_row(
    centre: np.ndarray, axis: np.ndarray, half: float, count: int
) -> list[np.ndarray]:
    """Return ``count`` points evenly spread along a row, ``half`` either side of its centre.

    >>> [p.round(2).tolist() for p in along_row(np.zeros(2), np.array([1.0, 0.0]),
    ...     0.3, 3)]
    [[-0.3, 0.0], [0.0, 0.0], [0.3, 0.0]]
    """
    return [
        np.asarray(centre, dtype=float) + t * half * np.asarray(axis, dtype=float)
        for t in np.linspace(-1.0, 1.0, count)
    ]
