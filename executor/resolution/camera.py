"""The head camera as the resolver uses it: images of one object class, the current one kept.

An image is taken of one class at a time (the detector to run) and converted to
the believed world frame; a failed detection (an empty image) is repeated up to
the configured retries. The last image of each class is the current one while
the robot has not moved and no time has passed: the resolver reuses it instead
of taking another.
"""

from __future__ import annotations

from dataclasses import dataclass

import anchoring
import worlds
from executor.percepts import VectorAttribute, convert_all
from executor.port import WorldPort
from executor.trace import Trace


@dataclass(frozen=True, slots=True)
class Acquisition:
    """One head-camera cycle, in the believed world frame."""

    category: str
    time: float
    pose: worlds.Pose2D
    percepts: tuple[anchoring.Percept, ...]


class HeadCamera:
    """Takes head-camera images and keeps the current one of each class.

    Args:
        world: The world port.
        trace: Where each acquisition is recorded.
        vectors: Vector attributes the percept adapter assembles.
        retries: Acquisitions repeated after one returned nothing.
    """

    def __init__(
        self,
        world: WorldPort,
        trace: Trace,
        vectors: tuple[VectorAttribute, ...],
        retries: int,
    ) -> None:
        self.world = world
        self.trace = trace
        self.vectors = vectors
        self.retries = retries
        #: Images taken per class (failed ones included): the run's numbering
        #: of its images of one class, which a stated cause may cite.
        self.taken: dict[str, int] = {}
        self._latest: dict[str, Acquisition] = {}

    def image(self, category: str) -> Acquisition:
        """Take one new image of ``category`` and record it in the trace.

        A failed detection (an empty image) is repeated up to ``retries`` times.
        The image is not kept as the current one (:meth:`keep` does that).
        """
        pose, now = self.world.pose_belief(), self.world.time
        raw = self.world.sense(worlds.CameraRequest(category))
        self._count(category)
        for _ in range(self.retries):
            if raw:
                break
            self.trace.emit(
                "acquisition",
                now,
                sensor="camera",
                category=category,
                percepts=0,
                failed=True,
            )
            raw = self.world.sense(worlds.CameraRequest(category))
            self._count(category)
        percepts = convert_all(raw, pose, self.vectors)
        self.trace.emit(
            "acquisition", now, sensor="camera", category=category, percepts=len(raw)
        )
        return Acquisition(category, now, pose, percepts)

    @property
    def images(self) -> int:
        """Return the images taken of every class (failed ones included)."""
        return sum(self.taken.values())

    def images_of(self, category: str) -> int:
        """Return the images of ``category`` taken (failed ones included).

        The run's images of one class are numbered 1, 2, ... in the order taken.
        """
        return self.taken.get(category, 0)

    def _count(self, category: str) -> None:
        self.taken[category] = self.taken.get(category, 0) + 1

    def current(
        self, category: str, pose: worlds.Pose2D, now: float
    ) -> Acquisition | None:
        """Return the kept image of ``category`` if taken at ``pose`` and ``now``."""
        last = self._latest.get(category)
        if last is not None and last.time == now and last.pose == pose:
            return last
        return None

    def keep(self, acquisition: Acquisition) -> None:
        """Keep ``acquisition`` as the current image of its class."""
        self._latest[acquisition.category] = acquisition

    def forget(self) -> None:
        """Drop the current images (they show an old view)."""
        self._latest.clear()
