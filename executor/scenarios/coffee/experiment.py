"""The coffee experiment (seed 001, Sec. 1): fetch the coffee, never the chocolate.

Two white cups stand on the table; the world draws per seed which one holds coffee
(``CoffeeWorld._build``: one uniform draw, below 0.5 ``cup1``, otherwise ``cup2``).
"The cup of coffee" is a definite description the camera cannot settle, so Find is
Ambiguous and the executor plans and runs the information gathering with the
electronic nose. After each run the evaluator asks the world's evaluator-only truth
which object the gripper holds (``held_object``) and compares it with where the
coffee is; the disambiguation itself is read from the trace.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from executor.experiments.runs import (
    MODE_HEADERS,
    ModeRuns,
    Settings,
    run_seeds,
    table,
    tick,
)
from executor.runner import PlanCache, RunReport
from executor.scenarios.coffee import SCENARIO
from executor.trace import Trace

#: The task's symbol for the cup to fetch (``executor.scenarios.coffee.TASK``).
SYMBOL = "the-coffee-cup"


@dataclass(frozen=True, slots=True)
class CoffeeEvidence:
    """What the evaluator measured after one run.

    Attributes:
        coffee_in: World truth: the cup that holds coffee.
        held: World truth: the object the gripper holds at the end, or None.
        ambiguous: Find on the task's symbol was Ambiguous (trace).
        distinguishing: The predicates the sub-plan observes to disambiguate.
        disambiguated: The sub-plan settled the symbol on a candidate (trace).
        smells: Nose readings taken (the world's counter).
    """

    coffee_in: str
    held: str | None
    ambiguous: bool
    distinguishing: tuple[str, ...]
    disambiguated: bool
    smells: int


def evaluate(world: Any, trace: Trace, report: RunReport) -> CoffeeEvidence:
    """Score a coffee run from the world's truth and the trace."""
    ambiguity = [r for r in trace.of_kind("ambiguity") if r["symbol"] == SYMBOL]
    settled = [
        r
        for r in trace.of_kind("anchoring")
        if r["operation"] == "disambiguated" and r["symbol"] == SYMBOL
    ]
    return CoffeeEvidence(
        coffee_in=world.coffee_in,
        held=world.held_object(),
        ambiguous=bool(ambiguity),
        distinguishing=tuple(ambiguity[0]["distinguishing"]) if ambiguity else (),
        disambiguated=bool(settled),
        smells=world.counters.nose,
    )


@dataclass(frozen=True, slots=True)
class CoffeeRun:
    """One seed in one mode, scored.

    Attributes:
        seed: The world seed.
        mode: The anchoring mode.
        evidence: The evaluator's measurements.
        report: The executor's report.
    """

    seed: int
    mode: str
    evidence: CoffeeEvidence
    report: RunReport

    @property
    def success(self) -> bool:
        """Return whether the executor succeeded and truly holds the coffee."""
        return self.report.success and self.evidence.held == self.evidence.coffee_in

    @property
    def chocolate(self) -> bool:
        """Return whether the gripper truly holds the chocolate cup."""
        held = self.evidence.held
        return held is not None and held != self.evidence.coffee_in

    @property
    def nose_disambiguated(self) -> bool:
        """Return whether Find was Ambiguous and the nose settled it."""
        e = self.evidence
        return e.ambiguous and e.disambiguated and e.smells > 0


@dataclass(frozen=True, slots=True)
class CoffeeResult(ModeRuns[CoffeeRun]):
    """The coffee experiment over seeds and modes (:class:`ModeRuns`)."""

    title: ClassVar[str] = "Coffee (seed 001, Sec. 1)"
    claim: ClassVar[str] = (
        "Find is Ambiguous, the nose disambiguates, the coffee is grasped on every "
        "seed, the chocolate never"
    )

    @property
    def chocolate_grasps(self) -> int:
        """Return how many runs ended holding the chocolate cup."""
        return sum(r.chocolate for r in self.runs)

    @property
    def met(self) -> bool:
        """Return whether every run succeeded through the nose, never chocolate."""
        return all(r.success and r.nose_disambiguated for r in self.runs) and (
            self.chocolate_grasps == 0
        )

    def measured(self) -> str:
        """Return the headline figures in one line."""
        nosed = sum(r.nose_disambiguated for r in self.runs)
        return (
            f"success {self.successes()}; chocolate held in {self.chocolate_grasps} "
            f"of {len(self.runs)} runs; Ambiguous and settled by the nose in "
            f"{nosed}/{len(self.runs)}"
        )

    def _failures(self) -> str:
        """Describe the failed runs in one sentence per mode."""
        sentences = []
        for mode in self.modes:
            failed = [r for r in self.of_mode(mode) if not r.success]
            if not failed:
                continue
            chocolate = [r.seed for r in failed if r.chocolate]
            believed = sum(r.report.success for r in failed)
            text = (
                f"In mode `{mode}`, {len(failed)} run(s) fail (seeds "
                f"{', '.join(str(r.seed) for r in failed)})"
            )
            if chocolate:
                text += (
                    f"; the gripper truly holds the chocolate on seeds "
                    f"{', '.join(map(str, chocolate))}"
                )
            sentences.append(
                f"{text}, and the executor reports success in {believed} of them. "
            )
        return "".join(sentences)

    def _smell_note(self) -> str:
        smells = [r.evidence.smells for r in self.runs]
        if all(n == 1 for n in smells):
            return (
                "Every run smelled once: when the first cup is not coffee the "
                "planner knows the other one is (the candidates are a `oneof`) and "
                "goes to it without smelling it, where the seed's robot smelled both."
            )
        once = sum(n == 1 for n in smells)
        return f"{once} of {len(smells)} runs smelled once, the others up to {max(smells)}."

    def markdown(self) -> str:
        """Render the section: per-mode table, per-seed table, verdict."""
        summaries = self.summaries()
        nose_rows = []
        for mode in self.modes:
            runs = self.of_mode(mode)
            smells = [r.evidence.smells for r in runs]
            nose_rows.append(
                [
                    mode,
                    f"{sum(r.evidence.ambiguous for r in runs)}/{len(runs)}",
                    f"{sum(r.nose_disambiguated for r in runs)}/{len(runs)}",
                    f"{sum(smells) / len(smells):.2f}",
                    f"{min(smells)}–{max(smells)}",
                    sum(r.chocolate for r in runs),
                ]
            )
        seed_rows = []
        for i, seed in enumerate(self.seeds):
            of_seed = [self.of_mode(m)[i] for m in self.modes]
            seed_rows.append(
                [
                    seed,
                    of_seed[0].evidence.coffee_in,
                    *(
                        f"{tick(r.success)} holds {r.evidence.held}, "
                        f"{r.evidence.smells} smell(s)"
                        for r in of_seed
                    ),
                ]
            )
        distinguishing = sorted(
            {p for r in self.runs for p in r.evidence.distinguishing}
        )
        return "\n\n".join(
            [
                f"## {self.title}",
                'The seed claims (the opening scenario): both cups match "cup of '
                'coffee" in the camera image, so the robot gathers information with '
                "its electronic nose, smells the first cup (not coffee), then the "
                "second (coffee), and grasps it. "
                f"Measured: {self.measured()}. {self._failures()}"
                "The sub-plan observes "
                f"{', '.join(f'`{p}`' for p in distinguishing) or 'nothing'}. "
                + self._smell_note(),
                table(MODE_HEADERS, [s.row() for s in summaries]),
                "Disambiguation (trace) and the grasped cup (world truth):",
                table(
                    [
                        "mode",
                        "Find Ambiguous",
                        "settled by the nose",
                        "mean smells",
                        "smells range",
                        "chocolate held",
                    ],
                    nose_rows,
                ),
                "Per seed (coffee in = world truth; holds = what the gripper truly "
                "holds after the run):",
                table(["seed", "coffee in", *self.modes], seed_rows),
            ]
        )


def run(settings: Settings, plans: PlanCache) -> CoffeeResult:
    """Run the coffee scenario on every seed in every mode and score it.

    Args:
        settings: Seeds and modes.
        plans: The shared plan cache (the sub-plans of the nose are cached too).

    Returns:
        The scored runs.
    """
    runs = [
        CoffeeRun(seed_run.report.seed, mode, seed_run.evidence, seed_run.report)
        for mode in settings.modes
        for seed_run in run_seeds(
            SCENARIO, settings.seeds, mode, plans, evaluate, settings.world()
        )
    ]
    return CoffeeResult(tuple(runs), settings.seeds, settings.modes)
