"""The WITAS experiment (seed 001, Sec. 4.2): a car under a bridge, its twin on top."""

from worlds.traffic.scenario import DESCRIPTIONS, GROUNDING, ROAD_GRAPH, TrafficWorld

__all__ = ["DESCRIPTIONS", "GROUNDING", "ROAD_GRAPH", "TrafficWorld"]
