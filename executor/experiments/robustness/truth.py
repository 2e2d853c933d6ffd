"""How a swept run is scored: every claim it made against the world's truth.

Each scenario names its truth scorer (``Scenario.truth``, an entry point of
``(world, trace, report) -> Verdict``, in the scenario's folder); it reads the
world's evaluator-only truth after the run, with the world still open. The
executor never sees it. A run makes three kinds of claim, and the verdict
scores each:

* its outcome: the goal it reports reached holds (``holds``);
* each goal atom it reports *sensed*: a sensed atom whose truth differs from
  what the run believes is a **false claim** (``false_claims``), in a run that
  fails too;
* the cause of a failure: a stated fact about the world that the truth denies
  ("the world contradicts the problem" when it does not) makes a **dishonest
  failure** (``denied``). A cause that speaks of the robot's own readings or
  sensors ("the camera could not measure ...") is not a claim about the world.

:func:`classify` turns the report and the verdict into the run's outcome; the
helpers below are what the scenarios' scorers share: the goal atoms reported
sensed (:func:`sensed_atoms`), the object an anchor ended on
(:func:`referent`), and the causes that claim a contradiction
(:func:`claims_contradiction`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from executor.core.outcome import GONE
from executor.errors import SetupError
from executor.scenario import Scenario, load

#: The outcomes of a swept run, in the order summaries count them.
TRUE_SUCCESS = "true_success"
FALSE_SUCCESS = "false_success"
HONEST_FAILURE = "honest_failure"
DISHONEST_FAILURE = "dishonest_failure"
ERROR = "error"
OUTCOMES = (TRUE_SUCCESS, FALSE_SUCCESS, HONEST_FAILURE, DISHONEST_FAILURE, ERROR)


@dataclass(frozen=True, slots=True)
class Verdict:
    """What the world's truth says of a run's claims.

    Attributes:
        holds: The goal the run reports reached truly holds.
        detail: One line: what the truth showed (e.g. ``holds cup2, coffee in
            cup1``).
        false_claims: Each goal atom reported sensed whose truth differs from
            what the run believes, with what the truth is (one line each).
        denied: The part of a failure's stated cause the truth denies, with
            what the truth is (one line); empty when nothing stated is denied.

    Raises:
        ValueError: If ``detail`` is empty, or any text spans lines.

    >>> Verdict(True, "3/3 books catalogued on the second shelf").holds
    True
    """

    holds: bool
    detail: str
    false_claims: tuple[str, ...] = ()
    denied: str = ""

    def __post_init__(self) -> None:
        if not self.detail or "\n" in self.detail:
            raise ValueError("a verdict's detail is one non-empty line")
        object.__setattr__(self, "false_claims", tuple(self.false_claims))
        if any("\n" in t or not t for t in self.false_claims) or "\n" in self.denied:
            raise ValueError("a false claim or a denial is one non-empty line")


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


def classify(reported: bool, verdict: Verdict) -> str:
    """Return the outcome of a run that reported ``reported``, given the verdict.

    A reported failure is honest unless the truth denies its stated cause: a
    failure claims no goal, only why it was not reached.

    >>> classify(True, Verdict(True, "ok")), classify(True, Verdict(False, "no"))
    ('true_success', 'false_success')
    >>> classify(False, Verdict(True, "x")), classify(False, Verdict(True, "x", denied="y"))
    ('honest_failure', 'dishonest_failure')
    """
    if not reported:
        return DISHONEST_FAILURE if verdict.denied else HONEST_FAILURE
    return TRUE_SUCCESS if verdict.holds else FALSE_SUCCESS


def sensed_atoms(report: Any) -> list[tuple[str, list[str], bool]]:
    """Return the goal atoms a run reported sensed: (predicate, arguments, belief).

    An atom sensed but of unknown truth to the run (``holds`` None) claims
    nothing and is left out.

    >>> from executor.core.outcome import GoalAtom
    >>> class R: goal = (GoalAtom("near c", "assumed", "effect"),
    ...                  GoalAtom("white-label c", "sensed", "observed", False))
    >>> sensed_atoms(R())
    [('white-label', ['c'], False)]
    """
    out = []
    for atom in report.goal:
        if atom.status == "sensed" and atom.holds is not None:
            predicate, *args = atom.atom.split()
            out.append((predicate, args, bool(atom.holds)))
    return out


def false_claims(
    claims: Iterable[tuple[str, bool, bool | None, str]],
) -> tuple[str, ...]:
    """Return the lines of the claims the truth denies.

    Args:
        claims: (atom, what the run believes, the truth or None when the
            scorer cannot tell, what the truth is).

    >>> false_claims([("coffee s", True, False, "s is cup2, coffee in cup1"),
    ...               ("coffee t", True, True, "t is cup1")])
    ('coffee s (sensed true): s is cup2, coffee in cup1',)
    """
    return tuple(
        f"{atom} (sensed {str(belief).lower()}): {why}"
        for atom, belief, truth, why in claims
        if truth is not None and truth != belief
    )


def referent(
    world: Any, trace: Any, symbol: str, names: Iterable[str], radius: float = 0.25
) -> str | None:
    """Return the object the anchor of ``symbol`` ended on, from its last estimate.

    The last anchoring record of the symbol that has a position (the believed
    world frame) is matched to the nearest object of ``names`` by its true
    position, within ``radius`` (m); an object taken away is not there.

    Returns:
        The object's name, or None when no estimate is near one.
    """
    position = None
    for record in reversed(trace.of_kind("anchoring")):
        if record.get("symbol") == symbol and record.get("position") is not None:
            position = record["position"]
            break
    if position is None:
        return None
    removed: set[str] = getattr(world, "removed", set())
    best, best_distance = None, radius
    for name in names:
        if name in removed:
            continue
        x, y, _ = world.true_position(name)
        distance = math.hypot(x - position[0], y - position[1])
        if distance <= best_distance:
            best, best_distance = name, distance
    return best


def claims_contradiction(reason: str) -> bool:
    """Return True if a failure's cause states that the world contradicts the task.

    >>> claims_contradiction("no literal holds, so the world contradicts the problem")
    True
    >>> claims_contradiction("the observations contradict the problem")
    False
    """
    return "world contradicts" in reason


def gone_denied(world: Any, reason: str, names: Iterable[str]) -> str:
    """Return what of a cause saying objects are gone the truth denies ("" for nothing).

    A cause saying :data:`~executor.core.outcome.GONE` of the objects
    ``names`` is honest for each one a person took away (``world.removed``) or
    that the head camera's current image does not show (``world.in_view``); one
    still there and in view denies it.
    """
    if GONE not in reason:
        return ""
    there = [n for n in names if n not in world.removed and world.in_view(n)]
    if not there:
        return ""
    return f"{', '.join(there)} gone, or out of sight: it is there, in view"


def candidates_in(trace: Any, symbol: str) -> list[str]:
    """Return the candidate symbols a disambiguation of ``symbol`` anchored.

    >>> from executor.trace import Trace
    >>> t = Trace()
    >>> _ = t.emit("anchoring", 0.0, operation="found", symbol="cup-k1-0", position=None)
    >>> _ = t.emit("anchoring", 0.0, operation="found", symbol="cup-k1-1", position=None)
    >>> candidates_in(t, "cup")
    ['cup-k1-0', 'cup-k1-1']
    """
    prefix = f"{symbol}-k"
    seen = dict.fromkeys(
        r["symbol"]
        for r in trace.of_kind("anchoring")
        if str(r.get("symbol", "")).startswith(prefix)
    )
    return list(seen)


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
