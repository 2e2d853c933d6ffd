"""What changes while a plan runs: the run's state, apart from its configuration.

One :class:`RunState` per executor: steps taken, observations, what the hand
holds, replans and recoveries, and what verification learned and cost
(:class:`Verification`, written by the verification phases and reported in the
outcome, counted apart from the plan's own steps and images).
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(slots=True)
class Verification:
    """What verification learned in one run, and what it cost.

    Attributes:
        verified: Symbols whose partial match was verified (or searched).
        assumed: Atoms a symbol was grounded with, unobserved (no sensor for them).
        inferred: Atoms of a symbol singled out by elimination (a disambiguation
            whose chosen candidate was not itself sensed) or by comparison.
        compared: Those of them inferred by comparing the candidates' readings.
        failed: Symbol -> why it could not be verified or disambiguated (not
            tried again before a replan finds it anew).
        checked: Goal atoms sensed by the goal check.
        measured: Goal atoms of the last approach (``near c``) its final images'
            range supports (:mod:`executor.verification.settle`).
        checked_before: Those of them checked before a step that took their
            object into the hand: atom -> that step's action.
        acquisitions: Head-camera images taken to verify (counted apart).
        sensed: Candidates sensed to verify partial matches.
        steps: Plan steps run to verify (counted apart from the plan's).
        looks: Of ``acquisitions``, the fresh images taken to see candidates
            again at their places before declaring a description ambiguous.
        transient: Candidates ruled out so (not seen again: spurious percepts).
        rechecks: Identities established again because what established them
            may have changed unseen (:mod:`executor.resolution.unseen`); their
            images and steps are among ``acquisitions`` and ``steps``.
        regrounded: Symbols found anew because their anchor held, away from
            their own expected place, a percept matching another symbol at its
            place (:class:`~executor.resolution.AnchorConflict`; once each).
        contradicted: Description atoms (``coffee the-coffee-cup``) that two
            objects, told apart by place, both read true in this run, or whose
            readings the comparison did not tell apart: the
            sensor's verdicts do not single the referent out, so an object not
            sensed since cannot be ruled out (kept when the symbol is found
            anew).
    """

    verified: set[str] = field(default_factory=set)
    assumed: set[str] = field(default_factory=set)
    inferred: set[str] = field(default_factory=set)
    compared: set[str] = field(default_factory=set)
    failed: dict[str, str] = field(default_factory=dict)
    checked: set[str] = field(default_factory=set)
    checked_before: dict[str, str] = field(default_factory=dict)
    measured: set[str] = field(default_factory=set)
    regrounded: set[str] = field(default_factory=set)
    contradicted: set[str] = field(default_factory=set)
    acquisitions: int = 0
    sensed: int = 0
    steps: int = 0
    looks: int = 0
    transient: int = 0
    rechecks: int = 0

    def spent(self, acquisitions: int = 0, steps: int = 0, looks: int = 0) -> None:
        """Count images and steps taken for verification, apart from the plan's.

        >>> record = Verification()
        >>> record.spent(acquisitions=2, steps=1)
        >>> record.acquisitions, record.steps, record.looks
        (2, 1, 0)
        """
        self.acquisitions += acquisitions
        self.steps += steps
        self.looks += looks

    def sense(self) -> int:
        """Count one candidate or atom sensed to verify; return how many so far."""
        self.sensed += 1
        return self.sensed

    def rule_out(self) -> None:
        """Count one candidate ruled out as a spurious percept."""
        self.transient += 1

    def recheck(self) -> None:
        """Count one identity or observation established again (see ``rechecks``)."""
        self.rechecks += 1

    def costs(self) -> dict[str, int]:
        """Return what verifying cost, as an outcome reports it.

        >>> Verification(checked={"near me b"}, sensed=1, looks=3).costs()
        {'acquisitions': 0, 'steps': 0, 'sensing': 2, 'looks': 3, 'rechecks': 0}
        """
        return {
            "acquisitions": self.acquisitions,
            "steps": self.steps,
            "sensing": self.sensed + len(self.checked),
            "looks": self.looks,
            "rechecks": self.rechecks,
        }


@dataclass(slots=True)
class RunState:
    """What one executor's runs changed so far.

    Attributes:
        held: Symbol -> robot-frame point of each object in the hand (a grasp
            adds to it, a release removes from it).
        observations: Atom -> the truth value last observed.
        verification: What verification learned and cost.
        steps: Plan steps carried out (verification's included).
        replans: Plans made from the knowledge base after a failure.
        recoveries: Skills run again after a skipped acquisition proved needed
            (``--mode accuracy``).
        subproblems: Disambiguation sub-problems stated so far (names their
            candidates).
        evidence: Symbol -> when the sensing that established its identity
            began (a verification or a disambiguation): evidence from before
            an interval in which it may have changed unseen is not relied on.
        observed_at: Atom -> when a plan's sensing step or the goal check
            observed it.
        missing: Targets a committing skill found not there, not seen since.
    """

    held: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    observations: dict[str, bool] = field(default_factory=dict)
    evidence: dict[str, float] = field(default_factory=dict)
    observed_at: dict[str, float] = field(default_factory=dict)
    missing: set[str] = field(default_factory=set)
    verification: Verification = field(default_factory=Verification)
    steps: int = 0
    replans: int = 0
    recoveries: int = 0
    subproblems: int = 0

    def step(self) -> None:
        """Count one step carried out."""
        self.steps += 1

    def replan(self) -> int:
        """Count one replan; return how many so far."""
        self.replans += 1
        return self.replans

    def recover(self) -> None:
        """Count one recovery."""
        self.recoveries += 1

    def subproblem(self) -> int:
        """Count one disambiguation sub-problem; return its number."""
        self.subproblems += 1
        return self.subproblems
