"""Looking along the second shelf's whole length for books a person moved there.

A person may move a book the robot put on the second shelf while it fetches the
next one: the book then stands elsewhere on the shelf, beyond the views of the
row search's overviews (:mod:`executor.scenarios.library.row_search`), which
keep near the row. A row search that comes short is followed by overviews
along the shelf from one end to the other (:func:`along_shelf`); a face that
two of them show (:func:`seen_twice`) is a book standing there, and one well
beyond the row's ends is a book moved off it (:func:`moved_books`). Faces are
in the believed world frame (x, y, z); ``axis`` is the row's unit direction and
distances along it are from the row's ``middle``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["along_shelf", "moved_books", "seen_twice"]


def along_shelf(length: float, step: float, covered: float = 0.0) -> list[float]:
    """Return where along a shelf overviews cover it, ``step`` apart, ``length`` either side.

    Those within half a step of ``covered`` (where the row's own looks were
    taken) are left out.

    >>> along_shelf(0.4, 0.2)
    [-0.4, -0.2, 0.2, 0.4]
    >>> along_shelf(0.4, 0.2, covered=0.2)
    [-0.4, -0.2, 0.0, 0.4]
    """
    count = int(np.ceil(2.0 * length / step)) + 1
    return [
        round(float(t), 12)
        for t in np.linspace(-length, length, count)
        if abs(t - covered) >= 0.5 * step
    ]


def seen_twice(
    looks: list[list[np.ndarray]],
    middle: np.ndarray,
    axis: np.ndarray,
    length: float,
    tolerance: float,
) -> list[np.ndarray]:
    """Return the faces of some overviews that another of them shows too.

    A face within ``length`` of ``middle`` along the shelf counts when another
    overview shows one within ``tolerance`` of it along the shelf: a spurious
    detection, at a fresh place in every image, is not seen twice. Across the
    shelf a face seen at a view's border is off by up to half a book's depth,
    so only the position along it is compared.

    >>> looks = [[np.array([0.3, 0.0, 1.0])], [np.array([0.31, 0.05, 1.0])],
    ...     [np.array([-0.2, 0.0, 1.0])]]
    >>> [float(p[0]) for p in seen_twice(looks, np.zeros(2), np.array([1.0, 0.0]), 0.4, 0.06)]
    [0.3, 0.31]
    """
    ts = [[float((p[:2] - middle) @ axis) for p in look] for look in looks]
    return [
        p
        for i, look in enumerate(looks)
        for p, t in zip(look, ts[i], strict=True)
        if abs(t) <= length
        and any(
            abs(t - u) < tolerance
            for j, other in enumerate(ts)
            if j != i
            for u in other
        )
    ]


def moved_books(
    row: list[np.ndarray],
    faces: list[np.ndarray],
    middle: np.ndarray,
    axis: np.ndarray,
    margin: float,
    depth: float,
) -> int:
    """Return how many books ``faces`` show off the row whose faces are ``row``.

    ``faces`` are faces standing on the shelf (:func:`seen_twice`); one more
    than ``margin`` beyond the row's ends along ``axis`` (not a face of the
    row seen off by its noise) is a book moved there. Faces within ``depth``
    (a book's) of each other are one book's: a moved book may stand at any
    angle, its face split, so books standing close together count as one and
    no more are counted than stand there.

    >>> row = [np.array([t, 0.0, 1.0]) for t in (-0.02, 0.02)]
    >>> faces = [np.array([0.3, 0.0, 1.0]), np.array([0.32, 0.06, 1.0]),
    ...     np.array([0.04, 0.0, 1.0])]
    >>> moved_books(row, faces, np.zeros(2), np.array([1.0, 0.0]), 0.18, 0.18)
    1
    """
    along = [float((p[:2] - middle) @ axis) for p in row]
    low = min(along, default=0.0) - margin
    high = max(along, default=0.0) + margin
    books: list[np.ndarray] = []
    for p in faces:
        if low <= float((p[:2] - middle) @ axis) <= high:
            continue
        if all(np.hypot(*(p[:2] - q[:2])) >= depth for q in books):
            books.append(p)
    return len(books)
