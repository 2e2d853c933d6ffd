"""What a library run adds to the account ``anchorplan run`` prints.

The holder's variance as used at the cart, one line per book, in the order of
the trace (the seed's Fig. 7, see :mod:`executor.scenarios.library.skills`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from executor.scenario import SummaryLines


def holder_variance_line(record: Mapping[str, Any]) -> str | None:
    """Return the line of a ``holder_variance`` record, None for another kind.

    >>> holder_variance_line({"kind": "holder_variance", "book": "book1",
    ...     "source": "relative", "variance": (0.0015, 0.0009), "accuracy": 0.25})
    '           holder for book1 (relative): σ² x 0.001500 y 0.000900 m², accuracy 0.250'
    """
    if record["kind"] != "holder_variance":
        return None
    vx, vy = record["variance"]
    return (
        f"           holder for {record['book']} ({record['source']}): "
        f"σ² x {vx:.6f} y {vy:.6f} m², accuracy {record['accuracy']:.3f}"
    )


#: The library record's ``summary``.
SUMMARY = SummaryLines(record=holder_variance_line)
