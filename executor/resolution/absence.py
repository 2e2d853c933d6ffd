"""Evidence that an object is not at its expected place: images that showed the place empty.

Find fails when nothing in view matches a symbol; that alone says nothing of the
world (a miss, a noisy percept, a look away). An image is evidence of absence
only when

* it showed the place: the expected point inside the head camera's field of
  view, within the ranges a search counts as covered
  (:class:`~executor.configuration.SearchParams`), with a margin
  (:func:`shows_place`);
* the detector works: an image with no percept at all counts only once the
  run's images have shown something of the class (a detector that never fires
  says nothing of the place);
* nothing of the object's class lay near the place (:func:`empty_near`): no
  percept of the class within :func:`radius` of it but the single one each
  other symbol's anchor claims there (its own object). A percept of the class
  near the place, matching the description or not (a noisy view of the object
  itself), breaks the count.

Only consecutive empty images count (:class:`Absences`), and only
:data:`GONE_LOOKS` of them make Find's message say that the object is
:data:`~executor.resolution.GONE`: with a miss rate of 0.5, the chance that an
object there is missed in all of them is 0.5¹² ≈ 2·10⁻⁴.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

import anchoring
import worlds
from executor.configuration import SearchParams
from executor.resolution.claims import LeftOut
from executor.resolution.places import planar

#: Consecutive images of the expected place, each showing it empty, that make
#: Find say the object is gone, or out of sight.
GONE_LOOKS = 12

#: Empty images after which a failing Find takes further ones (up to
#: :data:`GONE_LOOKS`) before it says what it found: three Finds' looks.
GONE_AFTER = 6

#: A percept of the class this far (m) beyond three σ of the expected place is
#: still near it: a noisy detection of the object, or the object a little moved.
MARGIN = 0.3

#: The expected place counts as in an image this many degrees inside the field
#: of view's edge, and this far (m) inside its near and far ranges.
EDGE_DEG = 10.0
EDGE_M = 0.3


def radius(sigma: float) -> float:
    """Return how near (m) the expected place a percept of the class breaks the count.

    >>> radius(0.2)
    0.9
    """
    return round(3.0 * sigma + MARGIN, 6)


def shows_place(
    pose: worlds.Pose2D, place: Sequence[float], params: SearchParams
) -> bool:
    """Return True if an image taken at ``pose`` shows ``place`` (x, y).

    >>> p = SearchParams()
    >>> shows_place(worlds.Pose2D(0.0, 0.0, 0.0), (2.0, 0.3), p)
    True
    >>> shows_place(worlds.Pose2D(0.0, 0.0, math.pi), (2.0, 0.3), p)
    False
    >>> shows_place(worlds.Pose2D(0.0, 0.0, 0.0), (4.0, 0.0), p)
    False
    """
    dx, dy = float(place[0]) - pose.x, float(place[1]) - pose.y
    distance = math.hypot(dx, dy)
    if not params.near_m + EDGE_M <= distance <= params.range_m - EDGE_M:
        return False
    off = abs(math.remainder(math.atan2(dy, dx) - pose.yaw, math.tau))
    return off <= math.radians(params.field_deg / 2.0 - EDGE_DEG)


def empty_near(
    place: Sequence[float],
    within: float,
    free: Sequence[anchoring.Percept],
    left: Sequence[LeftOut],
) -> bool:
    """Return True if nothing of the class but other symbols' own objects is near ``place``.

    Args:
        place: The expected (x, y).
        within: How near counts (m).
        free: The image's percepts no other symbol's anchor claims.
        left: Those another symbol's anchor claims, with the claimant.

    >>> p = lambda pid, x: anchoring.Percept(pid, "camera", 0.0, {"position": (x, 0.0, 0.2)})
    >>> empty_near((0.0, 0.0), 0.9, [p("c:1", 3.0)], [])
    True
    >>> empty_near((0.0, 0.0), 0.9, [p("c:1", 0.5)], [])
    False
    >>> b = [LeftOut(p("c:2", 0.6), "b")]
    >>> empty_near((0.0, 0.0), 0.9, [], b), empty_near((0.0, 0.0), 0.9, [], b + b)
    (True, False)
    """

    def near(percept: anchoring.Percept) -> bool:
        xy = planar(percept)
        return xy is None or float(np.hypot(*(xy - np.asarray(place[:2])))) <= within

    if any(near(p) for p in free):
        return False
    # A claimant's own object is one percept; a second one near it may be ours.
    claimed = Counter(item.claimant for item in left if near(item.percept))
    return all(n <= 1 for n in claimed.values())


@dataclass
class Absences:
    """Per symbol, the consecutive images that showed its expected place empty.

    Attributes:
        counts: Symbol -> consecutive empty images of its place.
        last: Symbol -> the last image noted, so that the current image,
            looked at again, counts once.
    """

    counts: dict[str, int] = field(default_factory=dict)
    last: dict[str, object] = field(default_factory=dict)

    def note(self, symbol: str, image: object, shown: bool, empty: bool) -> None:
        """Note one image: whether it ``shown`` the place, and showed it ``empty``.

        An image that showed something of the class near the place breaks the
        count; one that did not show the place leaves it as it is.

        >>> a = Absences()
        >>> for image, shown, empty in ((1, True, True), (1, True, True), (2, False, False),
        ...                             (3, True, True)):
        ...     a.note("c", image, shown, empty)
        >>> a.of("c")
        2
        >>> a.note("c", 4, True, False); a.of("c")
        0
        """
        if self.last.get(symbol) is image or not shown:
            return
        self.last[symbol] = image
        self.counts[symbol] = self.counts.get(symbol, 0) + 1 if empty else 0

    def clear(self, symbol: str) -> None:
        """Forget the count of ``symbol`` (it was found)."""
        self.counts.pop(symbol, None)
        self.last.pop(symbol, None)

    def of(self, symbol: str) -> int:
        """Return the consecutive empty images of ``symbol``'s place."""
        return self.counts.get(symbol, 0)
