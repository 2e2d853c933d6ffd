"""Looking for a symbol out of view that has no expected position.

Find looks in the current image, then in fresh ones (misses happen); a symbol
with an expected position is looked for there (:mod:`executor.resolution.find`).
One without is looked for, within a budget (:class:`SearchParams`):

1. where a percept matching its description was seen before: every head-camera
   image's percepts are remembered (:class:`Sightings`), so what the robot saw
   of one object while it looked for another is a candidate place for it;
2. around the robot: it turns on the spot, one image every ``turn_deg``,
   toward each heading whose sector holds space that no image of this search
   has covered;
3. from elsewhere: it drives ``hop_m`` to the viewpoint that sees the most
   unexplored space (within ``area_m`` of where the search began; of equal ones
   the nearest the heading the search began with) and looks around there.

What an image covers is the sector of the head camera's horizontal field of
view between ``near_m`` and ``range_m`` (:class:`Coverage`, a grid of cells
over the searched disc). The search stops at the first image in which Find
answers (an anchor or an ambiguity).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

import anchoring
import worlds
from executor.configuration import SearchParams
from executor.resolution.places import SAME_PLACE, planar


@dataclass
class Sightings:
    """Every percept the head camera saw, per object class (believed world frame).

    Attributes:
        limit: Percepts kept per class (the oldest go first).
        seen: Class -> its percepts, oldest first.
    """

    limit: int = 400
    seen: dict[str, list[anchoring.Percept]] = field(default_factory=dict)

    def remember(self, category: str, percepts: Sequence[anchoring.Percept]) -> None:
        """Keep the percepts of one image of ``category``."""
        kept = self.seen.setdefault(category, [])
        kept.extend(percepts)
        del kept[: max(len(kept) - self.limit, 0)]

    def places(
        self,
        category: str,
        fits: Callable[[anchoring.Percept], float],
        min_degree: float,
    ) -> list[np.ndarray]:
        """Return where a percept of ``category`` fitting at least ``min_degree`` was seen.

        Best fit first, then the latest; one place per object (percepts within
        :data:`~executor.resolution.places.SAME_PLACE` of a place listed are
        that place).

        >>> memory = Sightings()
        >>> def box(pid, x, hue, t):
        ...     return anchoring.Percept(pid, "camera", t, {"position": (x, 0.0, 0.5),
        ...                                               "hue": hue})
        >>> memory.remember("box", [box("c:1", 1.0, 120.0, 0.0), box("c:2", 2.0, 0.0, 0.0)])
        >>> memory.remember("box", [box("c:3", 1.05, 118.0, 1.0)])
        >>> green = lambda p: float(100.0 < p.attributes["hue"] < 140.0)
        >>> [place.tolist() for place in memory.places("box", green, 0.5)]
        [[1.05, 0.0]]
        """
        scored = []
        for percept in self.seen.get(category, ()):
            place = planar(percept)
            if place is None:
                continue
            degree = fits(percept)
            if degree >= min_degree:
                scored.append((-degree, -percept.timestamp, place))
        scored.sort(key=lambda item: (item[0], item[1]))
        out: list[np.ndarray] = []
        for _, _, place in scored:
            if all(float(np.hypot(*(place - p))) >= SAME_PLACE for p in out):
                out.append(place)
        return out


def in_view(
    params: SearchParams,
    x: float,
    y: float,
    yaw: float | None,
    points: np.ndarray,
    edge_deg: float = 0.0,
    edge_m: float = 0.0,
) -> np.ndarray:
    """Return which ``points`` (n, 2) an image from (x, y) toward ``yaw`` shows.

    A point is shown within the search's near and far ranges and inside the
    field of view (``yaw`` None: all round); ``edge_deg`` and ``edge_m`` shrink
    the field and the ranges by a margin.

    >>> p = SearchParams()
    >>> in_view(p, 0.0, 0.0, 0.0, np.array([[2.0, 0.3], [-2.0, 0.0]])).tolist()
    [True, False]
    >>> in_view(p, 0.0, 0.0, None, np.array([[-2.0, 0.0]])).tolist()
    [True]
    """
    d = np.asarray(points, dtype=float) - (x, y)
    distance = np.hypot(d[:, 0], d[:, 1])
    within = (distance >= params.near_m + edge_m) & (
        distance <= params.range_m - edge_m
    )
    if yaw is None:
        return within
    bearing = np.arctan2(d[:, 1], d[:, 0])
    off = np.abs(np.remainder(bearing - yaw + math.pi, math.tau) - math.pi)
    return within & (off <= math.radians(params.field_deg / 2.0 - edge_deg))


class Coverage:
    """Which cells of the searched disc some image of a search has covered.

    Args:
        params: The search's parameters.
        centre: Where the search began (x, y; believed world frame).
    """

    def __init__(self, params: SearchParams, centre: tuple[float, float]) -> None:
        self.params = params
        n = int(math.ceil(params.area_m / params.cell_m))
        offsets = (np.arange(-n, n + 1) + 0.0) * params.cell_m
        gx, gy = np.meshgrid(offsets, offsets)
        inside = np.hypot(gx, gy) <= params.area_m
        self.cells = np.stack(
            [gx[inside] + centre[0], gy[inside] + centre[1]], axis=1
        )  # (n, 2)
        self.centre = np.asarray(centre, dtype=float)
        self.seen = np.zeros(len(self.cells), dtype=bool)

    def _in_view(self, x: float, y: float, yaw: float | None) -> np.ndarray:
        """Return which cells an image from (x, y) toward ``yaw`` covers (None: all round)."""
        return in_view(self.params, x, y, yaw, self.cells)

    def mark(self, pose: worlds.Pose2D) -> None:
        """Mark what one image taken at ``pose`` covers."""
        self.seen |= self._in_view(pose.x, pose.y, pose.yaw)

    def unseen(self, x: float, y: float, yaw: float | None = None) -> int:
        """Return how many uncovered cells an image from (x, y) toward ``yaw`` would cover.

        >>> cover = Coverage(SearchParams(area_m=2.0, cell_m=0.5), (0.0, 0.0))
        >>> before = cover.unseen(0.0, 0.0, 0.0)
        >>> cover.mark(worlds.Pose2D(0.0, 0.0, 0.0))
        >>> before > 0, cover.unseen(0.0, 0.0, 0.0), cover.unseen(0.0, 0.0, math.pi) > 0
        (True, 0, True)
        """
        return int(np.count_nonzero(self._in_view(x, y, yaw) & ~self.seen))

    def viewpoint(
        self, pose: worlds.Pose2D, ahead: float | None = None
    ) -> worlds.Pose2D | None:
        """Return the viewpoint ``hop_m`` away that sees the most uncovered cells.

        Of eight bearings around the robot, those inside the searched disc; of
        viewpoints seeing as many, the one nearest the bearing ``ahead`` (rad;
        default the robot's heading). The pose faces the middle of the uncovered
        cells it sees. None when no viewpoint sees any.
        """
        ahead = pose.yaw if ahead is None else ahead
        bearings = sorted(
            (ahead + k * math.tau / 8.0 for k in range(8)),
            key=lambda b: abs(math.remainder(b - ahead, math.tau)),
        )
        best, best_score = None, 0
        for bearing in bearings:
            x = pose.x + self.params.hop_m * math.cos(bearing)
            y = pose.y + self.params.hop_m * math.sin(bearing)
            centre = self.centre
            if float(np.hypot(x - centre[0], y - centre[1])) > self.params.area_m:
                continue
            score = self.unseen(x, y)
            if score > best_score:
                best, best_score = (x, y), score
        if best is None:
            return None
        x, y = best
        fresh = self.cells[self._in_view(x, y, None) & ~self.seen]
        cx, cy = fresh.mean(axis=0)
        return worlds.Pose2D(x, y, math.atan2(cy - y, cx - x))


#: What Find answers for one image.
Answer = anchoring.Anchor | anchoring.Ambiguous | anchoring.NotFound


class Moves(Protocol):
    """What a search needs of the resolver: images, turns and drives."""

    def pose(self) -> worlds.Pose2D:
        """Return where the robot believes it is."""

    def look(self, category: str) -> worlds.Pose2D:
        """Take a fresh image of ``category`` (the current one after); its pose."""

    def turn_to(self, yaw: float, symbol: str, why: str) -> None:
        """Turn on the spot to heading ``yaw`` (rad) and trace why."""

    def drive_to(self, pose: worlds.Pose2D, symbol: str, why: str) -> None:
        """Drive to ``pose`` and trace why."""


def search(
    params: SearchParams,
    moves: Moves,
    symbol: str,
    category: str,
    attempt: Callable[[], Answer],
    places: Sequence[np.ndarray] = (),
) -> tuple[Answer, str]:
    """Look for ``symbol`` at remembered places, around, then from elsewhere.

    Args:
        params: The search's parameters and budget.
        moves: The resolver's images, turns and drives.
        symbol: The symbol looked for (for the trace).
        category: Its object class.
        attempt: Find on the current image (taken by ``moves.look``).
        places: Where a percept fitting it was seen before, best first.

    Returns:
        The last answer (NotFound when the budget ran out) and what the search
        did, for a message.
    """
    start = moves.pose()
    cover = Coverage(params, (start.x, start.y))
    cover.mark(start)  # the image Find looked at already
    images = drives = 0
    answer: Answer = anchoring.NotFound(symbol, 0.0)

    def look() -> Answer:
        nonlocal images
        images += 1
        cover.mark(moves.look(category))
        return attempt()

    for place in places:
        if images >= params.images:
            break
        pose = moves.pose()
        yaw = math.atan2(place[1] - pose.y, place[0] - pose.x)
        moves.turn_to(yaw, symbol, f"toward where it was seen ({_xy(place)})")
        answer = look()
        if not isinstance(answer, anchoring.NotFound):
            return answer, _done(images, drives)
    while True:
        pose = moves.pose()
        for heading in params.headings(math.degrees(pose.yaw)):
            if images >= params.images:
                return answer, _done(images, drives)
            yaw = math.radians(heading)
            if cover.unseen(pose.x, pose.y, yaw) == 0:
                continue
            moves.turn_to(yaw, symbol, f"looking around at {heading % 360.0:.0f} deg")
            answer = look()
            if not isinstance(answer, anchoring.NotFound):
                return answer, _done(images, drives)
        target = cover.viewpoint(moves.pose(), ahead=start.yaw)
        if target is None or drives >= params.moves or images >= params.images:
            return answer, _done(images, drives)
        drives += 1
        moves.drive_to(
            target,
            symbol,
            f"to unexplored space from ({target.x:.2f}, {target.y:.2f})",
        )
        answer = look()
        if not isinstance(answer, anchoring.NotFound):
            return answer, _done(images, drives)


def _xy(place: np.ndarray) -> str:
    """Return a planar place for a message.

    >>> _xy(np.array([1.0, -0.25]))
    '1.00, -0.25'
    """
    return f"{float(place[0]):.2f}, {float(place[1]):.2f}"


def _done(images: int, drives: int) -> str:
    """Return what a search did, for a message.

    >>> _done(5, 1)
    'searched: 5 image(s), 1 drive(s) to unexplored space'
    """
    return f"searched: {images} image(s), {drives} drive(s) to unexplored space"
