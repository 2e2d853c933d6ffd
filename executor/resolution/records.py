"""The trace record of an anchoring event: what a report draws of it.

Besides the operation, the symbol and the position, a record names the percept
the anchor rests on after the event (a veto names the percept it refused), the match degree
interval and the position covariance: a report labels the percept's box on the
image with them, and a recording draws the covariance.
"""

from __future__ import annotations

from typing import Any

import anchoring


def event_fields(event: anchoring.AnchorEvent) -> dict[str, Any]:
    """Return the fields of the ``anchoring`` trace record of one event."""
    anchor = event.anchor
    percept = getattr(event.detail, "percept_id", None)
    match = cov = None
    if anchor is not None:
        if anchor.percept is not None:
            percept = anchor.percept.id
        if anchor.match is not None:
            match = (anchor.match.necessity, anchor.match.possibility)
        if anchor.state is not None:
            cov = anchor.state.position_cov
    return {
        "operation": event.kind.value,
        "symbol": event.symbol,
        "position": None if anchor is None else anchor.position,
        "detail": None if event.detail is None else str(event.detail)[:200],
        "percept": percept,
        "match": match,
        "position_cov": cov,
    }


def related_symbols(relations: Any, symbol: str) -> list[str]:
    """Return the symbols related to ``symbol`` by ``relations`` (reference, target).

    >>> from types import SimpleNamespace as R
    >>> related_symbols([R(reference="cart", target="holder")], "holder")
    ['cart']
    """
    return sorted({x for r in relations for x in (r.reference, r.target)} - {symbol})
