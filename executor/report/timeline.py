"""The anchor timeline: per symbol, each anchoring operation at its time, as SVG."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from html import escape
from typing import Any

#: Trace operation -> (the operation that did it, marker colour).
OPERATIONS: dict[str, tuple[str, str]] = {
    "found": ("Find", "#2e7d32"),
    "tracked": ("Track", "#1565c0"),
    "reacquired": ("Reacquire", "#6a1b9a"),
    "relative": ("relative", "#00838f"),
    "disambiguated": ("disambiguated", "#558b2f"),
    "predicted": ("predicted", "#9e9e9e"),
    "hand": ("hand camera", "#795548"),
    "obsolete": ("obsolete", "#ef6c00"),
    "vetoed": ("vetoed", "#c62828"),
    "ambiguous": ("ambiguous", "#f9a825"),
    "not_found": ("not found", "#424242"),
}

LEFT = 190
WIDTH = 900
ROW = 26


def events_by_symbol(
    records: Iterable[Mapping[str, Any]],
) -> dict[str, list[tuple[float, str]]]:
    """Return symbol -> [(time, operation)] from the anchoring records, in order.

    >>> events_by_symbol([{"kind": "anchoring", "time": 1.0, "symbol": "b",
    ...                    "operation": "found"}, {"kind": "step", "time": 2.0}])
    {'b': [(1.0, 'found')]}
    """
    out: dict[str, list[tuple[float, str]]] = {}
    for record in records:
        if record.get("kind") == "anchoring":
            out.setdefault(str(record["symbol"]), []).append(
                (float(record["time"]), str(record["operation"]))
            )
    return out


def counts(events: Mapping[str, list[tuple[float, str]]]) -> dict[str, int]:
    """Return how often each operation occurred, over all symbols."""
    total: dict[str, int] = {}
    for items in events.values():
        for _, operation in items:
            total[operation] = total.get(operation, 0) + 1
    return total


def timeline_svg(records: Iterable[Mapping[str, Any]]) -> str:
    """Return the timeline (one row a symbol, time across) as an inline SVG."""
    events = events_by_symbol(records)
    if not events:
        return '<p class="empty">No anchoring operation was recorded.</p>'
    end = max(t for items in events.values() for t, _ in items)
    scale = (WIDTH - LEFT - 20) / max(end, 1e-6)
    height = ROW * len(events) + 60
    parts = [
        f'<svg class="timeline" xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" '
        f'height="{height}" viewBox="0 0 {WIDTH} {height}">'
    ]
    for row, (symbol, items) in enumerate(events.items()):
        y = 20 + row * ROW
        parts.append(
            f'<text x="{LEFT - 8}" y="{y + 4}" text-anchor="end" font-size="11">'
            f"{escape(symbol)}</text>"
            f'<line x1="{LEFT}" y1="{y}" x2="{WIDTH - 20}" y2="{y}" stroke="#eee"/>'
        )
        for time, operation in items:
            name, colour = OPERATIONS.get(operation, (operation, "#000"))
            x = LEFT + time * scale
            parts.append(
                f'<circle cx="{x:.1f}" cy="{y}" r="5" fill="{colour}" '
                f'fill-opacity="0.8"><title>{escape(symbol)}: {escape(name)} '
                f"at t={time:.2f} s</title></circle>"
            )
    y = 20 + len(events) * ROW
    parts.append(
        f'<text x="{LEFT}" y="{y}" font-size="10">0 s</text>'
        f'<text x="{WIDTH - 20}" y="{y}" font-size="10" text-anchor="end">'
        f"{end:.1f} s</text>"
    )
    seen = counts(events)
    x = 10.0
    for operation, (name, colour) in OPERATIONS.items():
        if operation not in seen:
            continue
        label = f"{name} ({seen[operation]})"
        parts.append(
            f'<circle cx="{x + 5:.0f}" cy="{y + 22}" r="5" fill="{colour}"/>'
            f'<text x="{x + 14:.0f}" y="{y + 26}" font-size="11">{escape(label)}</text>'
        )
        x += 22 + 7 * len(label)
    parts.append("</svg>")
    return "".join(parts)
