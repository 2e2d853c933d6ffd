"""Where a class's objects are expected, shown with none of them: for a symbol without a place.

A definite description with no expected place of its own ("the cup of
coffee") denotes one of the world model's objects of its class, and those have
expected places (the two cups "on the kitchen table"). When Find fails on it,
an image that shows those places (:func:`~executor.resolution.absence.shows_place`)
with no percept of the class at all is evidence that none of them is there; a
detector that has shown nothing of the class yet says nothing of it. The
images are counted per object in a row (:class:`~executor.resolution.absence.Absences`,
``Finder.vacant``); :data:`~executor.resolution.absence.GONE_LOOKS` of them make
Find's message say that the objects are :data:`~executor.resolution.GONE`.

Standing beside the place (after an approach to one of its objects), the
camera cannot show it: a Find that failed before, with nothing of the class in
the current image, backs away to :data:`VIEW_M`, facing the place, before it
looks (:func:`view_from`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import anchoring
import worlds
from executor.configuration import SearchParams
from executor.resolution import GONE
from executor.resolution.absence import EDGE_M, Absences, shows_place
from executor.resolution.camera import Acquisition
from executor.resolution.priors import Expected
from executor.resolution.viewpoints import around, bearing

#: How far (m) from the class's expected place the robot stands to look at it
#: when it stood too near for an image to show it: inside the near range's
#: margin, and the 75-degree field still spans some 1.5 m of table there.
VIEW_M = 1.2


def candidate_of(symbol: str, other: str) -> bool:
    """Return True if one symbol is a disambiguation candidate of the other.

    >>> candidate_of("cup", "cup-k1-0"), candidate_of("cup-k1-0", "cup")
    (True, True)
    >>> candidate_of("cup-k1-0", "cup-k1-1")
    False
    """
    return other.startswith((f"{symbol}-k", f"{symbol}-h")) or symbol.startswith(
        (f"{other}-k", f"{other}-h")
    )


def kin_places(
    symbol: str,
    description: anchoring.SymbolicDescription,
    expected: Mapping[str, Expected],
    descriptions: Mapping[str, anchoring.SymbolicDescription],
) -> list[tuple[str, Expected]]:
    """Return the world model's objects of ``symbol``'s class, with their expected places.

    Not ``symbol`` itself, nor its disambiguation candidates
    (:func:`candidate_of`): the objects a definite description without a place
    of its own may denote.

    >>> cup = anchoring.SymbolicDescription(frozenset({"white"}), object_type="cup")
    >>> table = anchoring.SymbolicDescription(frozenset({"big"}), object_type="table")
    >>> places = {n: Expected.of((1.0, 0.0)) for n in ("cup1", "the-cup-k1-0", "table")}
    >>> names = {"cup1": cup, "the-cup-k1-0": cup, "table": table}
    >>> [n for n, _ in kin_places("the-cup", cup, places, names)]
    ['cup1']
    """
    return [
        (name, where)
        for name, where in sorted(expected.items())
        if name != symbol
        and not candidate_of(symbol, name)
        and (theirs := descriptions.get(name)) is not None
        and theirs.object_type == description.object_type
    ]


def note_vacant(
    vacant: Absences,
    kin: Sequence[tuple[str, Expected]],
    image: Acquisition,
    detects: bool,
    params: SearchParams,
) -> None:
    """Count ``image`` for each object of ``kin`` whose place it showed, empty if no percept.

    ``detects``: the detector has shown something of the class in the run.
    An image that does not show an object's place leaves its count as it is.
    """
    for name, where in kin:
        shown = detects and shows_place(image.pose, where.mean, params)
        vacant.note(name, image, shown, not image.percepts)


def vacancy(vacant: Absences, kin: Sequence[tuple[str, Expected]]) -> int:
    """Return the fewest images in a row that showed a place of ``kin``, none of the class."""
    return min(vacant.of(name) for name, _ in kin)


def view_from(
    pose: worlds.Pose2D, place: Sequence[float], params: SearchParams
) -> worlds.Pose2D | None:
    """Return where to stand to show ``place``, when ``pose`` stands too near (else None).

    :data:`VIEW_M` from the place, on the robot's bearing from it, facing it.

    >>> p = SearchParams()
    >>> view_from(worlds.Pose2D(0.5, 0.0, 0.0), (1.0, 0.0), p)
    Pose2D(x=-0.2, y=0.0, yaw=0.0)
    >>> view_from(worlds.Pose2D(-0.5, 0.0, 0.0), (1.0, 0.0), p) is None
    True
    """
    target = (float(place[0]), float(place[1]))
    if math.hypot(target[0] - pose.x, target[1] - pose.y) >= params.near_m + EDGE_M:
        return None
    standing = around(target, VIEW_M, bearing(target, pose))
    return worlds.Pose2D(
        round(standing.x, 6), round(standing.y, 6), round(standing.yaw, 6)
    )


def vacant_clause(category: str | None, kin: Sequence[object], count: int) -> str:
    """Return the failure's clause for ``count`` images showing the class's places empty.

    >>> vacant_clause("cup", ["cup1", "cup2"], 12)[:62]
    '2 of the 2 objects of class cup the world model has: 12 images'
    """
    return (
        f"{len(kin)} of the {len(kin)} objects of class {category} the world model "
        f"has: {count} images in a row showed where they are expected and nothing "
        f"of the class {GONE}"
    )
