"""The run's trace: JSON lines of steps, branches, anchoring and events.

One record for every plan step, branch taken, anchoring operation, camera
acquisition, context event and replan; the library adds relation refinements and
the holder's variance per book. Positions in records (an anchor's, a step's
anchors, where a search looked from) are in the robot's believed world frame (m).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from typing import Any, Protocol

import numpy as np

#: Record kinds, in the order they usually appear.
KINDS = (
    "plan",
    "step",
    "branch",
    "anchoring",
    "acquisition",
    "event",
    "skill",
    "ambiguity",
    "hypothesis",
    "verify",
    "recheck",
    "replan",
    "recovery",
    "refine",
    "holder_variance",
    "outcome",
    "follow",
    "parking",
)


def _plain(value: Any) -> Any:
    """Return ``value`` made JSON-serialisable (arrays and tuples as lists)."""
    kind = type(value)
    if kind is float:  # the common leaves first: the trace is written every cycle
        return round(value, 4)
    if kind is str or kind is int or kind is bool or value is None:
        return value
    if isinstance(value, np.ndarray):
        # tolist() makes Python floats in one call (a numpy scalar each is slow)
        return [round(v, 4) for v in np.asarray(value, dtype=float).ravel().tolist()]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (tuple, list, set, frozenset)):
        items = sorted(value) if isinstance(value, (set, frozenset)) else value
        return [_plain(v) for v in items]
    if isinstance(value, float):
        return round(value, 4)
    return value


class Sink(Protocol):
    """Where a trace writes its JSON lines (a text stream)."""

    def write(self, text: str, /) -> int:
        """Write ``text``."""


class Trace:
    """Collects records in memory and, optionally, writes them as JSON lines.

    Args:
        sink: A text stream to write each record to as it happens, or None.
        on_record: Called with each record as it happens (e.g. a progress
            bar), or None.
    """

    def __init__(
        self,
        sink: Sink | None = None,
        on_record: Callable[[dict[str, Any]], None] | None = None,
    ) -> None:
        self.records: list[dict[str, Any]] = []
        self._sink = sink
        self._on_record = on_record

    def emit(self, kind: str, time: float, **fields: Any) -> dict[str, Any]:
        """Record one entry of ``kind`` at world time ``time``.

        Raises:
            ValueError: If ``kind`` is not one of :data:`KINDS`.
        """
        if kind not in KINDS:
            raise ValueError(f"unknown trace kind {kind!r}")
        record = {"kind": kind, "time": round(float(time), 4), **_plain(fields)}
        self.records.append(record)
        if self._sink is not None:
            self._sink.write(json.dumps(record) + "\n")
        if self._on_record is not None:
            self._on_record(record)
        return record

    def of_kind(self, kind: str) -> list[dict[str, Any]]:
        """Return the records of one kind, in order."""
        return [r for r in self.records if r["kind"] == kind]
