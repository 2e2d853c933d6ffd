"""The suitcase experiment (seed 001, Sec. 4.1): the small black labelled one."""

from worlds.suitcase.scenario import (
    DESCRIPTIONS,
    GROUNDING,
    SuitcaseWorld,
)

__all__ = ["DESCRIPTIONS", "GROUNDING", "SuitcaseWorld"]
