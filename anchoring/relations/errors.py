"""The errors of the relation net: a refused relation or operation, a contradiction."""

from __future__ import annotations


class RelationError(ValueError):
    """A relation or a net operation is refused; the message names the cause."""


class ContradictionError(RelationError):
    """Relations of a cycle disagree beyond the gate (an object moved unseen)."""

    def __init__(self, symbol: str, sources: tuple[str, ...], distance: float) -> None:
        super().__init__(
            f"estimates of {symbol!r} through relations with "
            f"{', '.join(repr(s) for s in sources)} contradict each other "
            f"(Mahalanobis d² = {distance:.1f}); an object moved unseen: re-detect it "
            "and drop its relations (RelationNet.unseen_movement)"
        )
        self.symbol = symbol
        self.sources = sources
        self.distance = distance
