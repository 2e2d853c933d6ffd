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
* nothing in it may be the object (:func:`empty_near`): no percept of the
  class within :func:`radius` of the place, matching the description or not (a
  noisy view of the object itself), unless another symbol's description fits
  it and the object's not at all (that other object beside its place), and
  none anywhere that matches it (the object moved), but the single one each
  other symbol's anchor claims (its own object). Such a percept breaks the
  count, and so does a percept matching the description within
  :func:`radius` of the place that another symbol's anchor claims
  (:func:`conflict`): the object may be there, and the claimant's anchor on it
  (its grounding wrong), so the image is no evidence of absence.

Only consecutive empty images count (:class:`Absences`), and only
:data:`GONE_LOOKS` of them make Find's message say that the object is
:data:`~executor.resolution.GONE`: with a miss rate of 0.5, the chance that an
object there is missed in all of them is 0.5¹² ≈ 2·10⁻⁴.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

import anchoring
import worlds
from executor.configuration import SearchParams
from executor.resolution.claims import LeftOut
from executor.resolution.explore import in_view
from executor.resolution.places import planar
from executor.resolution.viewpoints import around, bearing

#: Consecutive images of the expected place, each showing it empty, that make
#: Find say the object is gone, or out of sight.
GONE_LOOKS = 12

#: Empty images after which a failing Find takes further ones (up to
#: :data:`GONE_LOOKS`) before it says what it found: three Finds' looks.
GONE_AFTER = 6

#: A percept of the class this far (m) beyond three σ of the expected place is
#: still near it: a noisy detection of the object.
MARGIN = 0.15

#: How far (m) beyond the near range and its margin a robot too near an
#: expected place to show it backs off to look at it (:func:`backed_off`).
BACK_OFF_M = 0.5

#: The expected place counts as in an image this many degrees inside the field
#: of view's edge, and this far (m) inside its near and far ranges.
EDGE_DEG = 10.0
EDGE_M = 0.3


def radius(sigma: float) -> float:
    """Return how near (m) the expected place a percept of the class breaks the count.

    >>> radius(0.2)
    0.75
    """
    return round(3.0 * sigma + MARGIN, 6)


def shows_place(
    pose: worlds.Pose2D, place: Sequence[float], params: SearchParams
) -> bool:
    """Return True if an image taken at ``pose`` shows ``place`` (x, y).

    >>> p = SearchParams()
    >>> shows_place(worlds.Pose2D(0.0, 0.0, 0.0), (2.0, 0.3), p)
    True
    >>> shows_place(worlds.Pose2D(0.0, 0.0, np.pi), (2.0, 0.3), p)
    False
    >>> shows_place(worlds.Pose2D(0.0, 0.0, 0.0), (4.0, 0.0), p)
    False
    """
    point = np.array([[float(place[0]), float(place[1])]])
    shown = in_view(params, pose.x, pose.y, pose.yaw, point, EDGE_DEG, EDGE_M)
    return bool(shown[0])


def backed_off(
    pose: worlds.Pose2D, place: Sequence[float], params: SearchParams
) -> worlds.Pose2D | None:
    """Return where to stand to show ``place``, when standing at ``pose`` is too near it.

    Too near: the place lies within the head camera's near range and its
    margin (:data:`EDGE_M`), so no image from here shows it (an object there
    may stand below the image). The pose returned lies on the line from the
    place through the robot (straight back from its heading, on the place
    itself), :data:`BACK_OFF_M` beyond that range, facing the place
    (:func:`~executor.resolution.viewpoints.around`). None when
    the place is shown from ``pose``, or lies farther than that range (out of
    the field of view, or beyond its far range: a turn or a drive toward it,
    not a step back).

    >>> p = SearchParams()
    >>> backed_off(worlds.Pose2D(0.0, 0.0, 0.0), (0.5, 0.0), p)
    Pose2D(x=-0.7, y=0.0, yaw=0.0)
    >>> backed_off(worlds.Pose2D(0.0, 0.0, 0.0), (2.0, 0.0), p) is None
    True
    """
    if shows_place(pose, place, params):
        return None
    target = (float(place[0]), float(place[1]))
    if math.hypot(pose.x - target[0], pose.y - target[1]) >= params.near_m + EDGE_M:
        return None
    on = bearing(target, pose) if (pose.x, pose.y) != target else pose.yaw + math.pi
    back = around(target, params.near_m + EDGE_M + BACK_OFF_M, on)
    return worlds.Pose2D(round(back.x, 6), round(back.y, 6), round(back.yaw, 6) + 0.0)


def empty_near(
    place: Sequence[float],
    within: float,
    free: Sequence[anchoring.Percept],
    left: Sequence[LeftOut],
    fits: Callable[[anchoring.Percept], bool],
    other: Callable[[anchoring.Percept], bool] = lambda percept: False,
) -> bool:
    """Return True if no percept but other symbols' own objects may be the object.

    Args:
        place: The expected (x, y).
        within: How near the place a percept of the class may be the object (m).
        free: The image's percepts no other symbol's anchor claims.
        left: Those another symbol's anchor claims, with the claimant.
        fits: Whether a percept matches the object's description.
        other: Whether a percept is another described object's, not this one's
            (another symbol's description fits it, this one's not at all): near
            the place, it is no noisy view of the object.

    >>> p = lambda pid, x: anchoring.Percept(pid, "camera", 0.0, {"position": (x, 0.0, 0.2)})
    >>> never = lambda percept: False
    >>> empty_near((0.0, 0.0), 0.75, [p("c:1", 3.0)], [], never)
    True
    >>> empty_near((0.0, 0.0), 0.75, [p("c:1", 0.5)], [], never)
    False
    >>> empty_near((0.0, 0.0), 0.75, [p("c:1", 3.0)], [], lambda percept: True)
    False
    >>> empty_near((0.0, 0.0), 0.75, [p("c:1", 0.5)], [], never, lambda percept: True)
    True
    >>> b = [LeftOut(p("c:2", 0.6), "b")]
    >>> empty_near((0.0, 0.0), 0.75, [], b, never), empty_near((0.0, 0.0), 0.75, [], b + b, never)
    (True, False)
    >>> always = lambda percept: True
    >>> far = [LeftOut(p("c:3", 2.0), "b")]
    >>> empty_near((0.0, 0.0), 0.75, [], b, always), empty_near((0.0, 0.0), 0.75, [], far, always)
    (False, True)
    """

    def maybe(percept: anchoring.Percept) -> bool:
        xy = planar(percept)
        if xy is None:
            return True
        if fits(percept):
            return True
        near = float(np.hypot(*(xy - np.asarray(place[:2])))) <= within
        return near and not other(percept)

    if any(maybe(p) for p in free):
        return False
    if conflict(place, within, left, fits):
        return False
    # A claimant's own object is one percept; a second one may be ours.
    claimed = Counter(item.claimant for item in left if maybe(item.percept))
    return all(n <= 1 for n in claimed.values())


def conflict(
    place: Sequence[float],
    within: float,
    left: Sequence[LeftOut],
    fits: Callable[[anchoring.Percept], bool],
) -> tuple[LeftOut, ...]:
    """Return the claimed percepts that match the description near its place.

    Another symbol's anchor holds each (:mod:`.claims`), but it lies within
    ``within`` of where this object is expected and matches it: it may be this
    object, the claimant's anchor on it.

    >>> p = lambda pid, x: anchoring.Percept(pid, "camera", 0.0, {"position": (x, 0.0, 0.2)})
    >>> left = [LeftOut(p("c:1", 0.5), "b"), LeftOut(p("c:2", 2.0), "a")]
    >>> [item.claimant for item in conflict((0.0, 0.0), 0.75, left, lambda q: True)]
    ['b']
    >>> conflict((0.0, 0.0), 0.75, left, lambda q: False)
    ()
    """
    out = []
    for item in left:
        xy = planar(item.percept)
        if xy is None or not fits(item.percept):
            continue
        if float(np.hypot(*(xy - np.asarray(place[:2])))) <= within:
            out.append(item)
    return tuple(out)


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
