"""The narrow port through which the executor reaches a world.

Only these five members are used; any :class:`worlds.World` satisfies the port, and so
does the scripted double in :mod:`executor.double`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import worlds


@runtime_checkable
class WorldPort(Protocol):
    """Commands in, percepts out, the pose belief, the clock and the counters."""

    counters: worlds.AcquisitionCounter

    def apply(self, command: worlds.Command) -> worlds.CommandResult:
        """Carry out one command."""

    def sense(self, request: worlds.SenseRequest) -> tuple[worlds.Percept, ...]:
        """Acquire once from a sensor."""

    def pose_belief(self) -> worlds.Pose2D:
        """Return where the robot believes it is."""

    @property
    def time(self) -> float:
        """World time in seconds."""
