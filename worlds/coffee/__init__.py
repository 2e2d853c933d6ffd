"""Two look-alike cups on a kitchen table; only the electronic nose tells them apart."""

from worlds.coffee.scenario import (
    DESCRIPTIONS,
    GROUNDING,
    ODOURS,
    SMELL_MODEL,
    CoffeeWorld,
)

__all__ = ["DESCRIPTIONS", "GROUNDING", "ODOURS", "SMELL_MODEL", "CoffeeWorld"]
