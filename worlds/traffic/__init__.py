"""The WITAS experiment (seed 001, Sec. 4.2): a car under a bridge, its twin on top."""

from worlds.traffic.scenario import (
    DESCRIPTIONS,
    GROUNDING,
    ROAD_GRAPH,
    ROADS,
    TrafficWorld,
)

__all__ = ["DESCRIPTIONS", "GROUNDING", "ROADS", "ROAD_GRAPH", "TrafficWorld"]
