"""The FRIEND library (seed 000, Sec. III): book cart, book holder, table, n books."""

from worlds.library.scenario import (
    CART_NOISE,
    HOLDER_NOISE,
    MAX_BOOKS,
    MAX_CARTS,
    USER_MOVES,
    LibraryWorld,
    descriptions,
    grounding,
)

__all__ = [
    "CART_NOISE",
    "HOLDER_NOISE",
    "MAX_BOOKS",
    "MAX_CARTS",
    "USER_MOVES",
    "LibraryWorld",
    "descriptions",
    "grounding",
]
