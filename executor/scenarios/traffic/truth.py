"""The traffic run's truth: what ``followed car1 east`` claims, on the world's truth.

A traffic run reports success when the follow skill's anchor of ``car1`` reached
the east end of its road (within the skill's arrival tolerance). That claims two
things, both checked on the world's evaluator-only truth:

- the anchor still denotes car1: the last percept it was grounded on was produced
  by car1 (``world.percept_source``), not by car2 nor a spurious percept;
- car1 truly reached the east end: at the end of the run its true centre
  (``world.car_state``) is on the road into the east node (within
  :data:`REACHED` of its line) no more than :data:`REACHED` short of the node,
  or beyond it (the car drives on: a follow that saw it last past the node
  followed it there);
- car1 was followed all the way: no frame of the follow skill was grounded on
  another car's percept or a spurious one (``wrong_frames`` of the report's
  referential-correctness score, :mod:`executor.scenarios.traffic.metrics`).
  An anchor that held car2 for a moment and came back to car1 did not follow
  car1 over that stretch, so the claim is false.

A failure saying car1 is gone, or out of sight, is denied when car1 is still on
the road and in the camera's image (:func:`~executor.experiments.robustness.truth.gone_denied`).
"""

from __future__ import annotations

import math
from typing import Any

from executor.experiments.robustness.truth import Verdict, gone_denied
from executor.scenarios.traffic.metrics import world_id

#: The followed car and the node the task follows it to (``worlds/traffic``'s problem).
TARGET, END = "car1", "east"

#: car1 has truly reached the end node when its true centre is at most this far
#: short of it along the road, and this close to the road's line (m).
REACHED = 3.0


def reached(graph: dict[str, Any], end: str, xy: tuple[float, float]) -> float:
    """Return how far short of ``end`` a point is along the road into it (m).

    Zero when the point is at the node or beyond it; ``inf`` when the point is
    more than :data:`REACHED` off the line of every road into ``end``.

    >>> from worlds.traffic.scenario import ROAD_GRAPH
    >>> reached(ROAD_GRAPH, "east", (38.5, 0.4)), reached(ROAD_GRAPH, "east", (49.0, 0.0))
    (1.5, 0.0)
    >>> reached(ROAD_GRAPH, "east", (0.0, 30.0))
    inf
    """
    nodes = graph["nodes"]
    ex, ey = nodes[end]["xy"]
    short = math.inf
    for edge in graph["edges"]:
        if edge["to"] != end:
            continue
        sx, sy = nodes[edge["from"]]["xy"]
        length = math.hypot(ex - sx, ey - sy)
        ux, uy = (ex - sx) / length, (ey - sy) / length
        along = (xy[0] - sx) * ux + (xy[1] - sy) * uy
        across = abs(-(xy[0] - sx) * uy + (xy[1] - sy) * ux)
        if across <= REACHED and along >= 0.0:
            short = min(short, max(length - along, 0.0))
    return short


def last_grounding(trace: Any, symbol: str) -> str | None:
    """Return the percept id the anchor of ``symbol`` was last grounded on, or None.

    >>> from executor.trace import Trace
    >>> t = Trace()
    >>> _ = t.emit("anchoring", 0.1, operation="tracked", symbol="car1", percept="camera:7")
    >>> _ = t.emit("anchoring", 0.2, operation="predicted", symbol="car1", percept=None)
    >>> last_grounding(t, "car1"), last_grounding(t, "car2")
    ('camera:7', None)
    """
    for record in reversed(trace.of_kind("anchoring")):
        if record.get("symbol") == symbol and record.get("percept"):
            return str(record["percept"])
    return None


def truth(world: Any, trace: Any, report: Any) -> Verdict:
    """Return whether car1 was followed all the way to the east end.

    Args:
        world: The open traffic world (its evaluator-only truth).
        trace: The run's trace (its anchoring records name the percepts used).
        report: The run's report (its ``wrong_frames``, scored on the world's
            percept sources).
    """
    pid = world_id(last_grounding(trace, TARGET))
    source = None if pid is None else world.percept_source(pid)
    position, _ = world.car_state(TARGET, world.time)
    xy = (float(position[0]), float(position[1]))
    short = reached(world.road_graph(), END, xy)
    x, y = world.road_graph()["nodes"][END]["xy"]
    distance = math.hypot(xy[0] - x, xy[1] - y)
    where = (
        f"off the road into {END}, {distance:.1f} m from it"
        if math.isinf(short)
        else f"{short:.1f} m short of {END}"
        if short > 0.0
        else f"past {END} by {distance:.1f} m"
        if distance > REACHED
        else f"{distance:.1f} m from {END}"
    )
    wrong = int(report.extra.get("wrong_frames", 0))
    return Verdict(
        source == TARGET and short <= REACHED and wrong == 0,
        f"anchor last grounded on {source or 'no known car'}, {TARGET} truly "
        f"{where}, {wrong} frame(s) on another percept",
        denied="" if report.success else gone_denied(world, report.reason, [TARGET]),
    )
