"""The sweep's markdown report (what ``docs/robustness.md`` is made from).

The table, the honest failures by cause, every false success, false claim,
dishonest failure and error with the command that replays it, the
disturbances made, and a footer: the command line, the commit, the date, the
load and the wall times (the only times the sweep reports).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from executor.arguments import flag_of
from executor.experiments.robustness.summary import COLUMNS, cells, condition_of
from executor.experiments.robustness.truth import (
    DISHONEST_FAILURE,
    ERROR,
    FALSE_SUCCESS,
)
from executor.experiments.runs import table


def replay(row: Mapping[str, Any]) -> str:
    """Return the ``anchorplan run`` command that replays a row's run.

    >>> replay({"scenario": "coffee", "seed": 4, "noise_scale": 2.0, "miss": 0.3})
    'anchorplan run coffee --seed 4 --noise-scale 2 --miss 0.3'
    >>> replay({"scenario": "library", "seed": 7, "disturb": "swap",
    ...         "options": {"books": 3}})
    'anchorplan run library --seed 7 --books 3 --disturb swap'
    """
    words = ["anchorplan run", row["scenario"], f"--seed {row['seed']}"]
    for name, value in row.get("options", {}).items():
        words.append(f"{flag_of(name)} {value}")
    flags = condition_of(row).flags()
    return " ".join([*words, flags] if flags else words)


def detector_sentence(rows: Sequence[Mapping[str, Any]]) -> str:
    """Return the sentence that names the rows' camera detector(s).

    >>> detector_sentence([{"options": {"detector": "pixels"}}])
    'The camera detector: `pixels`.'
    >>> detector_sentence([{"seed": 1}])
    "The camera detector: each world's default (pixels in the scenario worlds)."
    """
    named = sorted({r.get("options", {}).get("detector") or "" for r in rows})
    if named in ([], [""]):
        return (
            "The camera detector: each world's default (pixels in the scenario worlds)."
        )
    words = ", ".join(f"`{n}`" if n else "each world's default" for n in named)
    return f"The camera detector: {words}."


def _causes(summary: Sequence[Mapping[str, Any]]) -> list[str]:
    lines = []
    for entry in summary:
        for reason, n in entry["failure_causes"].items():
            lines.append(f"- {entry['scenario']}, {entry['condition']}: {n} × {reason}")
    return lines or ["None."]


def _listed(rows: Sequence[Mapping[str, Any]], outcome: str) -> list[str]:
    lines = []
    for row in rows:
        if row["outcome"] != outcome:
            continue
        if outcome == FALSE_SUCCESS:
            what = row["truth_detail"]
        elif outcome == DISHONEST_FAILURE:
            what = f"{row['reason']} — denied: {row['denied']}"
        else:
            what = row["reason"]
        lines.append(f"- `{replay(row)}` — {what}")
    return lines or ["None."]


def _claims(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    lines = []
    for row in rows:
        for claim in row.get("false_claims", ()):
            lines.append(f"- `{replay(row)}` — {claim}")
    return lines or ["None."]


def _disturbed(summary: Sequence[Mapping[str, Any]]) -> list[str]:
    lines = [
        f"- {e['scenario']}, {e['condition']}: {e['disturbances']} in {e['runs']} runs"
        for e in summary
        if e["condition"] != "default" and e.get("disturb", "none") != "none"
    ]
    return lines or ["None."]


def markdown(
    rows: Sequence[Mapping[str, Any]],
    summary: Sequence[Mapping[str, Any]],
    *,
    command: str,
    when: str,
    commit: str | None,
    timing: str,
) -> str:
    """Return the report.

    Args:
        rows: Every run's row, in order.
        summary: The summary entries.
        command: The command line that made the sweep.
        when: The date (UTC).
        commit: The git commit, or None when unknown.
        timing: One line of wall times and load (the only times reported).
    """
    false = sum(e["false_success"] for e in summary)
    claims = sum(e["false_claims"] for e in summary)
    dishonest = sum(e["dishonest_failures"] for e in summary)
    errors = sum(e["errors"] for e in summary)
    seeds = sorted({r["seed"] for r in rows})
    lines = [
        "# Robustness sweep",
        "",
        f"{len(rows)} runs: {len(summary)} scenario × condition cells, seeds "
        f"{seeds[0]}–{seeds[-1]} ({len(seeds)} per cell). Each run is scored "
        "against its world's evaluator-only truth (each scenario's `truth` "
        "scorer): a *true success* reported success and the truth agrees, a "
        "*false success* reported success and the truth says no; a *false "
        "claim* is a goal atom reported sensed whose truth differs, in any run; "
        "a *dishonest failure* reported failure with a stated cause the truth "
        "denies, an *honest failure* any other; an *error* raised. "
        f"{detector_sentence(rows)} "
        f"False successes: **{false}**. False claims: **{claims}**. Dishonest "
        f"failures: **{dishonest}**. Errors: **{errors}**.",
        "",
        table([h for h, _ in COLUMNS], [cells(e) for e in summary]),
        "",
        "## Honest failures by cause",
        "",
        *_causes(summary),
        "",
        "## False successes (each replays with the command shown)",
        "",
        *_listed(rows, FALSE_SUCCESS),
        "",
        "## False claims",
        "",
        *_claims(rows),
        "",
        "## Dishonest failures",
        "",
        *_listed(rows, DISHONEST_FAILURE),
        "",
        "## Errors",
        "",
        *_listed(rows, ERROR),
        "",
        "## Disturbances made (a person's changes, from the worlds' record)",
        "",
        *_disturbed(summary),
        "",
        "---",
        "",
        f"Made by `{command}` at commit {commit or 'unknown'}, {when}.",
        "",
        f"{timing}.",
        "",
    ]
    return "\n".join(lines)
