"""How a swept run is scored: the scenario's truth verdict against what it reported.

Each scenario names its truth scorer (``Scenario.truth``, an entry point of
``(world, trace, report) -> Verdict``, in the scenario's folder); it reads the
world's evaluator-only truth after the run, with the world still open. The
executor never sees it. :func:`classify` turns the report and the verdict into
the run's outcome.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from executor.errors import SetupError
from executor.scenario import Scenario, load

#: The outcomes of a swept run, in the order summaries count them.
TRUE_SUCCESS = "true_success"
FALSE_SUCCESS = "false_success"
HONEST_FAILURE = "honest_failure"
ERROR = "error"
OUTCOMES = (TRUE_SUCCESS, FALSE_SUCCESS, HONEST_FAILURE, ERROR)


@dataclass(frozen=True, slots=True)
class Verdict:
    """What the world's truth says of a run's claim.

    Attributes:
        holds: The goal the run reports reached truly holds.
        detail: One line: what the truth showed (e.g. ``holds cup2, coffee in
            cup1``).

    Raises:
        ValueError: If ``detail`` is empty or spans lines.

    >>> Verdict(True, "3/3 books catalogued on the second shelf").holds
    True
    """

    holds: bool
    detail: str

    def __post_init__(self) -> None:
        if not self.detail or "\n" in self.detail:
            raise ValueError("a verdict's detail is one non-empty line")


#: A scenario's truth scorer: (open world, trace, report) -> verdict.
TruthScorer = Callable[[Any, Any, Any], Verdict]


def truth_scorer(spec: Scenario) -> TruthScorer:
    """Return the truth scorer a scenario names.

    Raises:
        SetupError: If the scenario names none (it cannot be swept).
    """
    if spec.truth is None:
        raise SetupError(
            f"scenario {spec.name!r} has no truth scorer (Scenario.truth): it "
            "cannot be swept"
        )
    scorer: TruthScorer = load(spec.truth)
    return scorer


def classify(reported: bool, holds: bool) -> str:
    """Return the outcome of a run that reported ``reported`` and whose truth ``holds``.

    A reported failure is honest whatever the truth says: the run claimed
    nothing.

    >>> classify(True, True), classify(True, False), classify(False, True)
    ('true_success', 'false_success', 'honest_failure')
    """
    if not reported:
        return HONEST_FAILURE
    return TRUE_SUCCESS if holds else FALSE_SUCCESS


def cause(reason: str) -> str:
    """Return a failure reason reduced to its cause: its numbers dropped.

    >>> cause("gave up after 3 replans: cup2 unseen for 1.5 s")
    'gave up after N replans: cupN unseen for N s'
    >>> cause("nothing near (2.6, -0.5)") == cause("nothing near (1.3, 0.4)")
    True
    >>> cause("")
    'no reason given'
    """
    first = reason.strip().splitlines()[0] if reason.strip() else ""
    text = re.sub(r"-?\d+(\.\d+)?", "N", first)
    return re.sub(r"\s+", " ", text).strip() or "no reason given"


def error_line(error: BaseException) -> str:
    r"""Return an exception as one line: its type and its message's first line.

    >>> error_line(ValueError("bad\nmore"))
    'ValueError: bad'
    """
    message = str(error).strip().splitlines()
    return f"{type(error).__name__}: {message[0]}" if message else type(error).__name__
