"""What Find needs of the resolver: images, unclaimed percepts, turns, drives.

:class:`~executor.resolution.find.Finder` looks through this interface only;
:class:`~executor.resolution.resolver.Resolver` provides it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol

import anchoring
import worlds
from executor.resolution.camera import Acquisition
from executor.resolution.claims import LeftOut


class Looks(Protocol):
    """What Find needs of the resolver: images, unclaimed percepts, turns, drives."""

    def acquire(self, category: str, fresh: bool = False) -> Acquisition:
        """Return the current image of ``category`` (a new one if ``fresh``)."""

    def partition(
        self, symbol: str, percepts: Sequence[anchoring.Percept]
    ) -> tuple[tuple[anchoring.Percept, ...], tuple[LeftOut, ...]]:
        """Return the percepts ``symbol`` may take, and those another anchor claims."""

    def turn_toward(self, point: object) -> None:
        """Turn the robot toward ``point`` (None: stay)."""

    def wait(self, seconds: float, symbol: str) -> None:
        """Let ``seconds`` pass before looking for ``symbol`` again."""

    @property
    def descriptions(self) -> Mapping[str, anchoring.SymbolicDescription]:
        """Return every symbol's description (the candidates described so far too)."""

    def pose(self) -> worlds.Pose2D:
        """Return where the robot believes it is."""

    def look(self, category: str) -> worlds.Pose2D:
        """Take a fresh image of ``category``; the pose it was taken at."""

    def turn_to(self, yaw: float, symbol: str, why: str) -> None:
        """Turn on the spot to heading ``yaw`` (rad) and trace why."""

    def drive_to(self, pose: worlds.Pose2D, symbol: str, why: str) -> None:
        """Drive to ``pose`` and trace why."""
