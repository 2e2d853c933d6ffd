"""What a traffic run adds to the account ``anchorplan run`` prints.

Each ``follow`` action's summary in the order of the trace, and after the
outcome the referential correctness scored after the run (see
:mod:`executor.scenarios.traffic.metrics`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from executor.scenario import SummaryLines

if TYPE_CHECKING:
    from executor.runner import RunReport


def follow_line(record: Mapping[str, Any]) -> str | None:
    """Return the line of a ``follow`` record, None for another kind.

    >>> follow_line({"kind": "follow", "start": 1.5, "summary": "car1 followed"})
    '  t=  1.50    car1 followed'
    >>> follow_line({"kind": "step"}) is None
    True
    """
    if record["kind"] != "follow":
        return None
    return f"  t={record['start']:6.2f}    {record['summary']}"


def correctness_lines(report: RunReport) -> list[str]:
    """Return the referential-correctness line of a run's report (none without it)."""
    x = report.extra
    if "referential_correctness" not in x:
        return []
    value = x["referential_correctness"]
    shown = "undefined (no frame followed)" if value is None else f"{value:.1%}"
    return [
        f"referential correctness {shown} over "
        f"{x['frames']} frames (constraint {'on' if x['constraint'] else 'off'}): "
        f"{x['wrong_switches']} wrong switches, {x['vetoed']} vetoes, "
        f"{x['reacquired']} reacquisitions"
    ]


#: The traffic record's ``summary``.
SUMMARY = SummaryLines(record=follow_line, outcome=correctness_lines)
