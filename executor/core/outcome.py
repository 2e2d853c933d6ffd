"""What a run ends with: its status, its failures and how each goal atom is known.

The bottom of the executor core: the step runner, the verification phases and the
reports all speak these types, and this module imports none of them.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from executor.resolution import GONE

#: How a goal atom is known, as reported.
STATUSES = ("sensed", "inferred", "assumed")

__all__ = [
    "GONE",
    "STATUSES",
    "GoalAtom",
    "GoalContradicted",
    "Outcome",
    "PlanFailed",
    "Status",
    "StepFailure",
]


class Status(enum.Enum):
    """How a run ended."""

    SUCCEEDED = "succeeded"
    FAILED = "failed"


class StepFailure(RuntimeError):
    """A step could not be carried out; the reason says why."""


class PlanFailed(StepFailure):
    """The plan's own ``(:fail)`` leaf, put where no plan exists: never replanned."""


class GoalContradicted(RuntimeError):
    """A goal atom was sensed false at the end; ``final`` if replanning cannot help."""

    def __init__(self, message: str, final: bool) -> None:
        super().__init__(message)
        self.final = final


@dataclass(frozen=True, slots=True)
class GoalAtom:
    """One atom of the goal and how the run knows it.

    Attributes:
        atom: The atom (``"holding the-coffee-cup"``).
        status: One of :data:`STATUSES`.
        source: How, in a few words (``"init"``, ``"effect"``, ``"observed"``,
            ``"inferred"``, ``"checked at the end"``).
        holds: What the run believes of it at the end (None: unknown); False
            only in a run that did not reach its goal.

    Raises:
        ValueError: If ``status`` is not one of :data:`STATUSES`.

    >>> GoalAtom("near me b", "assumed", "effect").to_json()["status"]
    'assumed'
    """

    atom: str
    status: str
    source: str
    holds: bool | None = True

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {self.status!r}")

    def to_json(self) -> dict[str, Any]:
        """Return the atom as JSON."""
        return {
            "atom": self.atom,
            "status": self.status,
            "source": self.source,
            "holds": self.holds,
        }


@dataclass(frozen=True, slots=True)
class Outcome:
    """The result of executing a plan.

    Attributes:
        status: Succeeded or failed.
        steps: Plan actions carried out (sub-plans included; the steps of
            verification are counted apart, in ``verification``).
        reason: Why the run failed (empty on success).
        observations: Atom -> observed truth value.
        replans: Plans made from the knowledge base after a failure.
        goal: How each atom of the goal's witness is known (sensed, inferred
            or assumed; empty for a plan run without a knowledge base).
        verification: What verifying cost, counted apart from the plan's:
            ``acquisitions`` (head-camera images taken to verify partial
            matches and to check the goal), ``steps`` (actions run for it) and
            ``sensing`` (candidates and goal atoms sensed).

    >>> Outcome(Status.FAILED, 2, "lost b").success
    False
    """

    status: Status
    steps: int
    reason: str = ""
    observations: Mapping[str, bool] = field(default_factory=dict)
    replans: int = 0
    goal: tuple[GoalAtom, ...] = ()
    verification: Mapping[str, int] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """Return True if the goal was reached."""
        return self.status is Status.SUCCEEDED
