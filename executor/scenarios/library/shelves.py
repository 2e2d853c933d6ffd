"""The cart's rows of books as the hand camera sees them (library, Tasks 1 and 5).

The first overview of a cart's first shelf shows the row of books standing there;
:func:`fit_row` fits its centre, direction and spacing (:class:`CartLayout`), from
which the later looks and the second shelf's row are placed. :func:`on_level`
keeps the top faces seen at a shelf's level.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(slots=True)
class CartLayout:
    """What the first look at a cart's first shelf showed (runtime state).

    Attributes:
        offset: Row centre minus the cart anchor's position (world x, y).
        axis: Unit vector along the row (world frame).
        spacing: Distance between neighbouring books (m).
        books: How many books stood in the row.
        top: Height of their top faces (m), the first shelf's level.
    """

    offset: np.ndarray
    axis: np.ndarray
    spacing: float
    books: int
    top: float


def fit_row(
    row: list[np.ndarray], cart: np.ndarray, spacing: float, yaw: float | None
) -> CartLayout:
    """Fit the row of books: centre, direction (principal axis), spacing and count.

    Faces off the row's line (more than ``_OFF_LINE``) are dropped and faces
    closer along it than ``_SAME_BOOK`` are one book seen twice (split regions),
    so the count and the spacing are the books'. With a single book the row
    shows no direction; the cart's own axis (the head camera's ``yaw`` of its
    marker board, degrees) stands in for it.
    """
    xy = np.array([p[:2] for p in row])
    angle = math.radians(yaw if yaw is not None else 0.0)
    axis = np.array([math.cos(angle), math.sin(angle)])
    for _ in range(2):
        if len(xy) < 2:
            break
        centre = xy.mean(axis=0)
        _, _, vt = np.linalg.svd(xy - centre)
        axis = vt[0] / np.linalg.norm(vt[0])
        across = (xy - centre) @ np.array([-axis[1], axis[0]])
        keep = np.abs(across - np.median(across)) < _OFF_LINE
        if keep.all() or keep.sum() < 2:
            break
        xy = xy[keep]
    centre = xy.mean(axis=0)
    along = np.sort((xy - centre) @ axis)
    books = [[along[0]]]
    for a in along[1:]:
        if a - books[-1][-1] < _SAME_BOOK:
            books[-1].append(a)
        else:
            books.append([a])
    positions = np.array([np.mean(b) for b in books])
    count = len(positions)
    if count >= 2:
        # A book missed inside the row (merged with a neighbour, or not seen)
        # neither shortens the row nor moves its centre: both come from its
        # two end books and the spacing.
        count = _grid_count(positions, float(np.median(np.diff(positions))))
        spacing = float(positions[-1] - positions[0]) / (count - 1)
        centre = centre + 0.5 * float(positions[0] + positions[-1]) * axis
    top = float(np.median([p[2] for p in row]))
    return CartLayout(centre - cart[:2], axis, spacing, count, top)


def _grid_count(positions: np.ndarray, spacing: float) -> int:
    """Return how many books stand from the row's first book to its last.

    ``positions`` are the books seen along the row (sorted), ``spacing`` a first
    estimate of their spacing (the median gap, which a top face split along
    the row or a book missed skews by some millimetres, a book over 20). The
    count taken is the one, of the nearest and its two neighbours, whose even
    grid from the first book to the last the books seen fit best.

    >>> _grid_count(np.arange(6) * 0.037, 0.046)  # round(0.185 / 0.046) + 1 = 5
    6
    """
    span = float(positions[-1] - positions[0])
    first = max(round(span / spacing) + 1, 2)

    def misfit(count: int) -> float:
        step = span / (count - 1)
        slots = (positions - positions[0]) / step
        return float(np.sum(((slots - np.round(slots)) * step) ** 2))

    return min((n for n in (first - 1, first, first + 1) if n >= 2), key=misfit)


#: A face farther than this (m) from the row's line is no book of the row: a
#: book's top face splits into regions across the shelf's depth, up to half
#: the book's depth (9 cm) from its line.
_OFF_LINE = 0.09
#: Faces closer than this (m) along the row are one book (half its thickness).
_SAME_BOOK = 0.015


def on_level(
    seen: list[np.ndarray], top: float | None, tolerance: float
) -> list[np.ndarray]:
    """Return the top faces of the books standing on the first shelf.

    A face is taken when it is within ``tolerance`` (m) of the shelf's known
    level ``top``, or, before the level is known, of the highest face seen (the
    first shelf is the upper one); a face seen lower is the side of a book whose
    top is hidden.
    """
    if not seen:
        return []
    level = top if top is not None else max(float(p[2]) for p in seen)
    return [p for p in seen if abs(float(p[2]) - level) < tolerance]


def stands_at(
    face: np.ndarray,
    hidden: bool,
    spot: np.ndarray,
    axis: np.ndarray,
    inward: np.ndarray,
    thickness: float,
    depth: float,
) -> bool:
    """Say whether a top face seen at a shelf's level is the book let go at ``spot``.

    A face within a book's ``thickness`` of the spot is. The first shelf hangs
    over the second one's back, so a book let go under its edge shows only
    its front part to the hand camera above: a face whose outline is partly
    ``hidden`` by a nearer surface has its centroid in front of the book's
    centre, by up to half the book's ``depth``, toward the robot (against
    ``inward``, which points from the robot into the shelf). Along the row
    (``axis``) its place is the book's, so it is the book let go only within
    half a thickness: a neighbour stands a full thickness away or more.

    >>> axis, inward = np.array([0.0, 1.0]), np.array([1.0, 0.0])
    >>> spot = np.zeros(2)
    >>> stands_at(np.array([-0.041, 0.005]), True, spot, axis, inward, 0.032, 0.18)
    True
    >>> stands_at(np.array([-0.041, 0.005]), False, spot, axis, inward, 0.032, 0.18)
    False
    >>> stands_at(np.array([-0.041, 0.033]), True, spot, axis, inward, 0.032, 0.18)
    False
    """
    offset = np.asarray(spot[:2], dtype=float) - np.asarray(face[:2], dtype=float)
    if float(np.hypot(*offset)) < thickness:
        return True
    along = abs(float(offset @ axis))
    behind = float(offset @ inward)  # the book's centre beyond the face seen
    return (
        hidden and along < 0.5 * thickness and -0.5 * thickness < behind < 0.5 * depth
    )


def beyond_ends(
    row: list[np.ndarray],
    seen: list[np.ndarray],
    centre: np.ndarray,
    axis: np.ndarray,
    spacing: float,
) -> list[np.ndarray]:
    """Return the faces of ``seen`` that extend ``row`` past its ends, each book once.

    A face is taken when it lies on the row's line (within half a spacing
    across it) and more than half a spacing beyond the row's ends along it, and
    is no book already taken (half a spacing apart along the row); the faces
    inside the row are left out, so its middle keeps the first measurements.

    >>> axis, row = np.array([1.0, 0.0]), [np.array([x, 0.0, 1.0]) for x in (-0.1, 0.1)]
    >>> seen = [np.array([x, 0.0, 1.0]) for x in (0.0, 0.14, 0.141, 0.3)]
    >>> [float(f[0]) for f in beyond_ends(row, seen, np.zeros(2), axis, 0.04)]
    [0.14, 0.3]
    """
    normal = np.array([-axis[1], axis[0]])
    gap = 0.5 * spacing
    along = [float((p[:2] - centre) @ axis) for p in row]
    low, high = min(along), max(along)
    out: list[np.ndarray] = []
    for p in seen:
        a = float((p[:2] - centre) @ axis)
        if abs(float((p[:2] - centre) @ normal)) > gap or low - gap <= a <= high + gap:
            continue
        if all(abs(a - float((q[:2] - centre) @ axis)) >= gap for q in out):
            out.append(p)
    return out


def next_in_row(
    face: np.ndarray, end: np.ndarray, spacing: float, axis: np.ndarray
) -> bool:
    """Say whether a book's top face stands where the row's next book would go.

    That is one ``spacing`` beyond ``end`` along the row (more than half a
    spacing, less than one and a half), and within half a spacing across it.

    >>> axis = np.array([1.0, 0.0])
    >>> next_in_row(np.array([0.035, 0.002]), np.zeros(2), 0.035, axis)
    True
    >>> next_in_row(np.array([0.004, 0.0]), np.zeros(2), 0.035, axis)
    False
    >>> next_in_row(np.array([-0.035, 0.0]), np.zeros(2), 0.035, axis)
    False
    """
    offset = np.asarray(face[:2], dtype=float) - np.asarray(end[:2], dtype=float)
    along = float(offset @ axis)
    across = abs(float(offset @ np.array([-axis[1], axis[0]])))
    return 0.5 * spacing < along < 1.5 * spacing and across < 0.5 * spacing


def row_end(
    approach: Callable[[np.ndarray, list[np.ndarray]], np.ndarray | None],
    end: np.ndarray,
    spacing: float,
    layout: CartLayout,
) -> np.ndarray | str:
    """Return the spot beside the second shelf row's end book, or why there is none.

    ``approach(start, faces)`` is the close looks' fine approach to the book
    at ``start``; it fills ``faces`` with the last look's book faces. The
    overview may miss the end book (its region merged with a neighbour's, or
    cut by the view's border): the close looks at the book taken for the end
    then show a book standing where the next one would go
    (:func:`next_in_row`), and that one is approached in turn, until the spot
    is free.
    """
    for _ in range(layout.books):
        faces: list[np.ndarray] = []
        fine = approach(end, faces)
        if fine is None:
            return "the close look lost the row's last book"
        spot = fine[:2] + spacing * layout.axis
        beyond = [q for q in faces if next_in_row(q, fine, spacing, layout.axis)]
        if not beyond:
            return spot
        end = min(beyond, key=lambda q: float(np.hypot(*(q[:2] - spot))))
    return "the close looks find no free spot at the second shelf row's end"


def _books_along(along: list[float]) -> list[float]:
    """Return the books' positions along a row from its faces', each book once."""
    books: list[list[float]] = []
    for a in sorted(along):
        if books and a - books[-1][-1] < _SAME_BOOK:
            books[-1].append(a)
        else:
            books.append([a])
    return [float(np.mean(b)) for b in books]


def row_count(looks: list[list[np.ndarray]], axis: np.ndarray) -> int:
    """Return how many books the look that shows most of a row shows.

    One look shows a book's faces within a centimetre along the row, however
    many regions its top face splits into across the shelf: faces closer
    along it than ``_SAME_BOOK`` are one book's. Two looks see a book with
    different biases and scales (two centimetres apart at a row's end), so
    their books are not added up: a book one look misses (merged with a
    neighbour, or beyond its view's border) is counted only if another look
    shows the whole row.

    >>> axis = np.array([1.0, 0.0])
    >>> a = [np.array([x, y, 1.0]) for x, y in ((0.0, 0.0), (0.004, 0.1), (0.035, 0.0))]
    >>> b = [np.array([x, 0.0, 1.0]) for x in (0.02, 0.055, 0.09)]
    >>> row_count([a, b], axis)
    3
    """
    return max(
        (
            len(_books_along([float(p[:2] @ axis) for p in faces]))
            for faces in looks
            if faces
        ),
        default=0,
    )


def row_gap(looks: list[list[np.ndarray]], axis: np.ndarray) -> float:
    """Return the widest gap (m) between neighbouring books one look shows along a row.

    Each look's faces are grouped into books along ``axis`` (faces closer than
    ``_SAME_BOOK`` are one book's); the gap is the largest distance between
    two neighbours in any one look (two looks see a row with different
    biases, so their faces are not put together). 0 when no look shows two
    books.

    >>> axis = np.array([1.0, 0.0])
    >>> a = [np.array([x, 0.0, 1.0]) for x in (0.0, 0.035, 0.105)]
    >>> round(row_gap([a, a[:1], []], axis), 3)
    0.07
    """
    gaps = [
        float(np.max(np.diff(books)))
        for books in (_books_along([float(p[:2] @ axis) for p in f]) for f in looks)
        if len(books) >= 2
    ]
    return max(gaps, default=0.0)


def gap_windows(
    faces: list[np.ndarray], axis: np.ndarray, width: float
) -> tuple[list[float], list[tuple[float, float]]]:
    """Return a look's books along a row and the stretches of its wide gaps.

    The books are grouped as :func:`row_count` groups them (positions along
    ``axis``); a stretch runs from the book before a gap at least ``width``
    wide to the book after it, neighbouring gaps joined into one (a merged
    pair's face leaves a wide gap on either side).

    >>> axis = np.array([1.0, 0.0])
    >>> faces = [np.array([x, 0.0, 1.0]) for x in (0.0, 0.035, 0.0875, 0.14, 0.175)]
    >>> books, windows = gap_windows(faces, axis, 0.044)
    >>> len(books), [tuple(round(v, 3) for v in w) for w in windows]
    (5, [(0.035, 0.14)])
    """
    books = _books_along([float(p[:2] @ axis) for p in faces])
    windows: list[tuple[float, float]] = []
    for a, b in zip(books, books[1:], strict=False):
        if b - a < width:
            continue
        if windows and windows[-1][1] == a:
            windows[-1] = (windows[-1][0], b)
        else:
            windows.append((a, b))
    return books, windows


def count_with_close_looks(
    books: list[float],
    windows: list[tuple[float, float]],
    close: list[list[np.ndarray]],
    axis: np.ndarray,
    spacing: float,
) -> int:
    """Return how many books a row holds, its wide gaps counted from close looks.

    ``books`` are an overview's books along the row and ``windows`` the
    stretches of its wide gaps (:func:`gap_windows`); ``close[k]`` are the
    faces of a close look above the middle of ``windows[k]``, near enough to
    tell neighbouring books apart. Each stretch counts the books its close
    look shows in it (a quarter spacing of margin at its ends, which hold the
    overview's books either side of the gap); the rest of the row counts the
    overview's books outside every stretch. No book is counted from both
    kinds of look: a book's place in the two differs by less than a quarter
    spacing near the middle of the view, where the close look is taken.

    >>> axis = np.array([1.0, 0.0])
    >>> books = [0.0, 0.035, 0.0875, 0.14, 0.175]  # the pair at 0.07, 0.105 merged
    >>> near = [np.array([x, 0.0, 1.0]) for x in (0.036, 0.071, 0.104, 0.139)]
    >>> count_with_close_looks(books, [(0.035, 0.14)], [near], axis, 0.035)
    6
    >>> count_with_close_looks(books, [(0.035, 0.14)], [near[:2]], axis, 0.035)
    4
    """
    margin = 0.25 * spacing
    spans = [(a - margin, b + margin) for a, b in windows]
    outside = [t for t in books if not any(lo <= t <= hi for lo, hi in spans)]
    inside = 0
    for (lo, hi), faces in zip(spans, close, strict=True):
        along = [float(p[:2] @ axis) for p in faces]
        inside += len(_books_along([t for t in along if lo <= t <= hi]))
    return len(outside) + inside


def row_middle(
    last: np.ndarray, middle: np.ndarray, axis: np.ndarray, put: int, spacing: float
) -> np.ndarray:
    """Return the middle of a row of ``put`` books that ends at ``last`` (x, y).

    The row runs back from ``last`` along ``-axis`` at ``spacing``; the middle
    is taken on the line through ``middle`` along ``axis`` (the shelf's middle
    as the cart anchor puts it: only the position along the row is the books').

    >>> axis = np.array([1.0, 0.0])
    >>> row_middle(np.array([0.4, 0.02]), np.zeros(2), axis, 3, 0.05).round(3).tolist()
    [0.35, 0.0]
    """
    along = float((np.asarray(last[:2]) - middle) @ axis) - 0.5 * (put - 1) * spacing
    return np.asarray(middle, dtype=float) + along * axis


def far_end(layout: CartLayout, side: int, cart: np.ndarray) -> np.ndarray:
    """Return where the first shelf row's end book on ``side`` stands (x, y).

    ``side`` is +1 for the end along ``layout.axis``, -1 for the other; the row
    is placed from the cart anchor ``cart``.

    >>> layout = CartLayout(np.array([0.1, 0.0]), np.array([1.0, 0.0]), 0.04, 5, 1.0)
    >>> far_end(layout, -1, np.zeros(3)).round(3).tolist()
    [0.02, 0.0]
    """
    half = 0.5 * (layout.books - 1) * layout.spacing
    return np.asarray(cart[:2], dtype=float) + layout.offset + side * half * layout.axis


def end_shift(
    seen: list[np.ndarray], end: np.ndarray, layout: CartLayout, side: int
) -> np.ndarray | None:
    """Return how far the row's end book on ``side`` stands from where it should.

    The seen faces are grouped into books along the row; from the book nearest
    ``end``, the row runs on while neighbours are less than 2.5 spacings apart
    (a book missed inside it leaves a gap of two), and its last book on
    ``side`` is the end book. The shift is that book's offset along the row
    and the row's median offset across it. None when no face is seen.

    >>> layout = CartLayout(np.zeros(2), np.array([1.0, 0.0]), 0.04, 5, 1.0)
    >>> seen = [np.array([x, 0.01, 1.0]) for x in (-0.01, 0.03, 0.11, 0.6)]
    >>> end_shift(seen, np.zeros(2), layout, -1).round(3).tolist()
    [-0.01, 0.01]
    >>> end_shift(seen, np.zeros(2), layout, 1).round(3).tolist()
    [0.11, 0.01]
    """
    if not seen:
        return None
    normal = np.array([-layout.axis[1], layout.axis[0]])
    books = _books_along([float((p[:2] - end) @ layout.axis) for p in seen])
    start = int(np.argmin(np.abs(books)))
    low = high = start
    while low > 0 and books[low] - books[low - 1] < 2.5 * layout.spacing:
        low -= 1
    while (
        high + 1 < len(books) and books[high + 1] - books[high] < 2.5 * layout.spacing
    ):
        high += 1
    along = books[high] if side > 0 else books[low]
    row = [
        float((p[:2] - end) @ normal)
        for p in seen
        if books[low] - _SAME_BOOK
        <= float((p[:2] - end) @ layout.axis)
        <= books[high] + _SAME_BOOK
    ]
    return along * layout.axis + float(np.median(row)) * normal
