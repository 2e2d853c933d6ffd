"""The sweep's markdown report (what ``docs/robustness.md`` is made from).

The table, the honest failures by cause, every false success with the command
that replays it, the errors, and a footer: the command line, the commit, the
date, the load and the wall times (the only times the sweep reports).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from executor.experiments.robustness.summary import COLUMNS, cells, condition_of
from executor.experiments.robustness.truth import ERROR, FALSE_SUCCESS
from executor.experiments.runs import table


def replay(row: Mapping[str, Any], books: int | None = None) -> str:
    """Return the ``anchorplan run`` command that replays a row's run.

    >>> replay({"scenario": "coffee", "seed": 4, "noise_scale": 2.0, "miss": 0.3,
    ...         "detection_failure": 0.0, "false_positives": 0.0})
    'anchorplan run coffee --seed 4 --noise-scale 2 --miss 0.3'
    """
    words = ["anchorplan run", row["scenario"], f"--seed {row['seed']}"]
    if books is not None:
        words.append(f"--books {books}")
    flags = condition_of(row).flags()
    return " ".join([*words, flags] if flags else words)


def _causes(summary: Sequence[Mapping[str, Any]]) -> list[str]:
    lines = []
    for entry in summary:
        for reason, n in entry["failure_causes"].items():
            lines.append(f"- {entry['scenario']}, {entry['condition']}: {n} × {reason}")
    return lines or ["None."]


def _listed(
    rows: Sequence[Mapping[str, Any]], outcome: str, books: Mapping[str, int]
) -> list[str]:
    lines = []
    for row in rows:
        if row["outcome"] != outcome:
            continue
        what = row["truth_detail"] if outcome == FALSE_SUCCESS else row["reason"]
        lines.append(f"- `{replay(row, books.get(row['scenario']))}` — {what}")
    return lines or ["None."]


def markdown(
    rows: Sequence[Mapping[str, Any]],
    summary: Sequence[Mapping[str, Any]],
    *,
    command: str,
    books: Mapping[str, int],
    when: str,
    commit: str | None,
    timing: str,
) -> str:
    """Return the report.

    Args:
        rows: Every run's row, in order.
        summary: The summary entries.
        command: The command line that made the sweep.
        books: Scenario -> the books per cart it ran with (for the replays).
        when: The date (UTC).
        commit: The git commit, or None when unknown.
        timing: One line of wall times and load (the only times reported).
    """
    false = sum(e["false_success"] for e in summary)
    errors = sum(e["errors"] for e in summary)
    seeds = sorted({r["seed"] for r in rows})
    lines = [
        "# Robustness sweep",
        "",
        f"{len(rows)} runs: {len(summary)} scenario × condition cells, seeds "
        f"{seeds[0]}–{seeds[-1]} ({len(seeds)} per cell). Each run is scored "
        "against its world's evaluator-only truth (each scenario's `truth` "
        "scorer): a *true success* reported success and the truth agrees, a "
        "*false success* reported success and the truth says no, an *honest "
        "failure* reported failure. "
        f"False successes: **{false}**. Errors (runs that raised): {errors}.",
        "",
        table([h for h, _ in COLUMNS], [cells(e) for e in summary]),
        "",
        "## Honest failures by cause",
        "",
        *_causes(summary),
        "",
        "## False successes (each replays with the command shown)",
        "",
        *_listed(rows, FALSE_SUCCESS, books),
        "",
        "## Errors",
        "",
        *_listed(rows, ERROR, books),
        "",
        "---",
        "",
        f"Made by `{command}` at commit {commit or 'unknown'}, {when}.",
        "",
        f"{timing}.",
        "",
    ]
    return "\n".join(lines)
