"""The sweep's summary: per scenario and condition, the outcomes counted.

Pure functions of the rows (:func:`executor.experiments.robustness.sweep.run_task`),
so the same rows give the same summary: no wall times here.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from executor.experiments.robustness.conditions import KNOBS, Condition
from executor.experiments.robustness.truth import (
    DISHONEST_FAILURE,
    ERROR,
    FALSE_SUCCESS,
    HONEST_FAILURE,
    TRUE_SUCCESS,
    cause,
)


def condition_of(row: Mapping[str, Any]) -> Condition:
    """Return the condition a row ran in (a knob it does not name: its default)."""
    return Condition(**{k: row[k] for k in KNOBS if k in row})


def _mean(values: Iterable[float | None]) -> float | None:
    """Return the mean of the values that are not None, rounded; None for none.

    >>> _mean([1, 2, None]), _mean([None])
    (1.5, None)
    """
    known = [v for v in values if v is not None]
    return round(sum(known) / len(known), 3) if known else None


def summarise_group(
    scenario: str, condition: Condition, rows: Sequence[Mapping[str, Any]]
) -> dict[str, Any]:
    """Return the summary entry of one scenario and condition.

    The keys, in order: scenario, every knob, runs, true_success,
    false_success, honest_failure, dishonest_failures, false_claims (sensed
    goal atoms the truth denies, over all runs), errors, mv_operations (mean),
    replans (mean), disturbances (what a person changed, over all runs),
    condition (its label), failure_causes (honest failures by cause, most
    frequent first), and the seeds of the false successes, false claims,
    dishonest failures and errors.

    >>> row = {"scenario": "coffee", "seed": 4, "miss": 0.3,
    ...        "outcome": "false_success", "reason": "", "mv_operations": 3,
    ...        "replans": 0, "false_claims": ["coffee s (sensed true): ..."]}
    >>> s = summarise_group("coffee", Condition(miss=0.3), [row])
    >>> s["false_success"], s["false_success_seeds"], s["condition"]
    (1, [4], 'miss 0.3')
    >>> s["false_claims"], s["false_claim_seeds"], s["dishonest_failures"]
    (1, [4], 0)
    """
    counts = Counter(r["outcome"] for r in rows)
    causes = Counter(cause(r["reason"]) for r in rows if r["outcome"] == HONEST_FAILURE)
    return {
        "scenario": scenario,
        **condition.knobs(),
        "runs": len(rows),
        "true_success": counts[TRUE_SUCCESS],
        "false_success": counts[FALSE_SUCCESS],
        "honest_failure": counts[HONEST_FAILURE],
        "dishonest_failures": counts[DISHONEST_FAILURE],
        "false_claims": sum(len(r.get("false_claims", ())) for r in rows),
        "errors": counts[ERROR],
        "mv_operations": _mean(r["mv_operations"] for r in rows),
        "replans": _mean(r["replans"] for r in rows),
        "disturbances": sum(len(r.get("disturbances", ())) for r in rows),
        "condition": condition.label,
        "failure_causes": dict(sorted(causes.items(), key=lambda kv: (-kv[1], kv[0]))),
        "false_success_seeds": _seeds(rows, lambda r: r["outcome"] == FALSE_SUCCESS),
        "false_claim_seeds": _seeds(rows, lambda r: bool(r.get("false_claims"))),
        "dishonest_failure_seeds": _seeds(
            rows, lambda r: r["outcome"] == DISHONEST_FAILURE
        ),
        "error_seeds": _seeds(rows, lambda r: r["outcome"] == ERROR),
    }


def _seeds(
    rows: Sequence[Mapping[str, Any]], keep: Callable[[Mapping[str, Any]], bool]
) -> list[int]:
    """Return the seeds of the rows ``keep`` selects."""
    return [r["seed"] for r in rows if keep(r)]


def summarise(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Return one entry per (scenario, condition), in the rows' order."""
    groups: dict[tuple[str, Condition], list[Mapping[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["scenario"], condition_of(row)), []).append(row)
    return [summarise_group(s, c, g) for (s, c), g in groups.items()]


#: Columns of the summary table: header -> summary key.
COLUMNS = (
    ("scenario", "scenario"),
    ("condition", "condition"),
    ("runs", "runs"),
    ("true success", "true_success"),
    ("false success", "false_success"),
    ("false claims", "false_claims"),
    ("honest failure", "honest_failure"),
    ("dishonest failure", "dishonest_failures"),
    ("errors", "errors"),
    ("disturbances", "disturbances"),
    ("MV ops (mean)", "mv_operations"),
    ("replans (mean)", "replans"),
)


def cells(entry: Mapping[str, Any]) -> list[str]:
    """Return the cells of one summary entry, as :data:`COLUMNS` orders them."""
    out = []
    for _, key in COLUMNS:
        value = entry[key]
        if value is None:
            out.append("—")
        elif isinstance(value, float):
            out.append(f"{value:.2f}")
        else:
            out.append(str(value))
    return out


def text_table(summary: Sequence[Mapping[str, Any]]) -> str:
    """Return the summary as an aligned plain-text table, causes below each row.

    >>> entry = {"scenario": "coffee", "condition": "default", "runs": 1,
    ...          "true_success": 1, "false_success": 0, "false_claims": 0,
    ...          "honest_failure": 0, "dishonest_failures": 0, "errors": 0,
    ...          "disturbances": 0, "mv_operations": 3.0, "replans": 0.0,
    ...          "failure_causes": {}}
    >>> print(text_table([entry]).splitlines()[2].split())
    ['coffee', 'default', '1', '1', '0', '0', '0', '0', '0', '0', '3.00', '0.00']
    """
    headers = [h for h, _ in COLUMNS]
    body = [cells(e) for e in summary]
    widths = [max(len(r[i]) for r in [headers, *body]) for i in range(len(headers))]
    lines = ["  ".join(h.ljust(w) for h, w in zip(headers, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    for entry, row in zip(summary, body, strict=True):
        lines.append(
            "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip()
        )
        for reason, n in entry["failure_causes"].items():
            lines.append(f"    honest failure ×{n}: {reason}")
    return "\n".join(lines)
