"""The suitcase experiment (seed 001, Sec. 4.1): near the small black labelled case.

The world draws, per seed, where the three suitcases stand and which of the two
small black ones carries the white label (``SuitcaseWorld._build``: after the
bearings and their jitter, one uniform draw; below 0.5 the label is on ``b``,
otherwise on ``c``). The world model knows nothing of labels, and ``b`` and ``c``
look alike: Find tells them apart by the world model's expected positions, so the
plan's symbol ``b`` denotes the case near ``b``'s, and the label is found at the
first visit when it is on ``b``, at the second when it is on ``c``. The
evaluator reads the label's placement from the world's truth (``labelled``) and
checks, from the robot's true pose, that the run ended in front of that case (a run
the executor believes successful may still end before the wrong one).
"""

from __future__ import annotations

import math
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
from executor.scenarios.suitcase import SCENARIO
from executor.trace import Trace

#: The plan printed in the seed paper (Sec. 4.1), for comparison with ours.
SEED_PLAN = """((gonear C) (observe C)
  (if ((white-mark C . true)) (:success))
  (if ((white-mark C . false))
    ((gonear B) (observe B)
      (if ((white-mark B . true)) (:success))
      (if ((white-mark B . false)) (:fail))))))"""

#: The robot is *before* a suitcase when its true centre is this close (m, planar)
#: and within :data:`FACING` of the robot's true heading: 0.3 m beyond the
#: stand-off (1.15 m), still within the 1.5 m from which labels are read.
NEAR = SCENARIO.standoff["suitcase"] + 0.3
FACING = math.radians(20.0)


def faced(world: Any) -> str | None:
    """Return the suitcase the robot truly stands before at the end, or None.

    Evaluator-only: reads the world's true pose and true positions (a case a
    person took away is not there).
    """
    pose = world.true_pose()
    best: tuple[float, str] | None = None
    for name in sorted(set("abc") - set(getattr(world, "removed", ()))):
        x, y, _ = world.true_position(name)
        distance = math.hypot(x - pose.x, y - pose.y)
        off = abs(
            math.remainder(math.atan2(y - pose.y, x - pose.x) - pose.yaw, math.tau)
        )
        if distance < NEAR and off < FACING and (best is None or off < best[0]):
            best = (off, name)
    return best[1] if best is not None else None


@dataclass(frozen=True, slots=True)
class SuitcaseRun:
    """One seed in one mode, scored against the truth.

    Attributes:
        seed: The world seed.
        mode: The anchoring mode.
        labelled: World truth: the case that carries the label (``b`` or ``c``).
        found_first: The first label observation was true (from the trace).
        ends_before: World truth: the case the robot stands before at the end
            (:func:`faced`), or None.
        report: The executor's report.
    """

    seed: int
    mode: str
    labelled: str
    found_first: bool
    ends_before: str | None
    report: RunReport

    @property
    def success(self) -> bool:
        """Return whether the executor succeeded and the truth agrees."""
        return self.report.success and self.ends_before == self.labelled


def evaluate(
    world: Any, trace: Trace, report: RunReport
) -> tuple[str, bool, str | None]:
    """Return (labelled case, label found at first visit, case the robot ends before)."""
    branches = trace.of_kind("branch")
    found_first = bool(branches) and any(branches[0]["observed"].values())
    return world.labelled, found_first, faced(world)


@dataclass(frozen=True, slots=True)
class SuitcaseResult(ModeRuns[SuitcaseRun]):
    """The suitcase experiment over seeds and modes (:class:`ModeRuns`)."""

    title: ClassVar[str] = "Suitcase (seed 001, Sec. 4.1)"
    claim: ClassVar[str] = (
        "near the small black labelled suitcase on every seed, either placement"
    )

    @property
    def plans(self) -> tuple[str, ...]:
        """Return the distinct plans the runs executed (one when all agree)."""
        return tuple(dict.fromkeys(r.report.plan for r in self.runs))

    def placements(self, mode: str) -> dict[str, tuple[int, int]]:
        """Return labelled case -> (successes, occurrences) in ``mode``."""
        out: dict[str, tuple[int, int]] = {}
        for case in ("b", "c"):
            runs = [r for r in self.of_mode(mode) if r.labelled == case]
            out[case] = (sum(r.success for r in runs), len(runs))
        return out

    @property
    def met(self) -> bool:
        """Return whether every run succeeded and both placements occurred."""
        both = all(n > 0 for _, n in self.placements(self.modes[0]).values())
        return both and all(r.success for r in self.runs)

    def measured(self) -> str:
        """Return the headline figures in one line."""
        placed = self.placements(self.modes[0])
        return (
            f"success {self.successes()}; label on b in {placed['b'][1]} seeds, "
            f"on c in {placed['c'][1]}"
        )

    def _failures(self) -> str:
        """Describe the failed runs in one or two sentences."""
        failed = [r for r in self.runs if not r.success]
        if not failed:
            return ""
        believed = [r for r in failed if r.report.success]
        seeds = sorted({r.seed for r in failed})
        text = (
            f"{len(failed)} of {len(self.runs)} runs fail (seeds "
            f"{', '.join(map(str, seeds))})"
        )
        if believed:
            wrong = {r.seed: r.ends_before or "none" for r in believed}
            where = ", ".join(
                f"seed {k} before `{v}`" for k, v in sorted(wrong.items())
            )
            text += (
                f"; in {len(believed)} of them the executor reports success while "
                f"the robot truly stands before an unlabelled case ({where})"
            )
        reported = {r.seed: r.report.reason for r in failed if not r.report.success}
        if reported:
            why = "; ".join(f"seed {k}: {v}" for k, v in sorted(reported.items()))
            text += f"; the executor itself reports the failure of the others ({why})"
        return text + "."

    def markdown(self) -> str:
        """Render the section: plan, per-mode table, per-seed table, verdict."""
        first = self.modes[0]
        summaries = self.summaries()
        placement_rows = []
        for mode in self.modes:
            placed = self.placements(mode)
            at_first = sum(r.found_first for r in self.of_mode(mode))
            placement_rows.append(
                [
                    mode,
                    f"{placed['b'][0]}/{placed['b'][1]}",
                    f"{placed['c'][0]}/{placed['c'][1]}",
                    f"{at_first}/{len(self.seeds)}",
                ]
            )
        seed_rows = []
        for i, seed in enumerate(self.seeds):
            runs = [self.of_mode(m)[i] for m in self.modes]
            seed_rows.append(
                [
                    seed,
                    runs[0].labelled,
                    "first" if runs[0].found_first else "second",
                    *(
                        f"{tick(r.success)} before {r.ends_before or 'none'}, "
                        f"{r.report.steps} st., "
                        f"{r.report.mv_operations} acq."
                        for r in runs
                    ),
                ]
            )
        plans = self.plans
        plan_text = "\n".join(plans)
        n = len(self.seeds)
        ok_all = all(r.success for r in self.runs)
        placed = self.placements(first)
        verdict = (
            f"Measured: {'every' if ok_all else 'not every'} run ends in front of the "
            f"labelled case ({self.measured()}). The label was on `b` in "
            f"{placed['b'][1]} and on `c` in {placed['c'][1]} of the {n} seeds, "
            f"and both placements succeed."
            if ok_all and all(k > 0 for _, k in placed.values())
            else f"Measured: {self.measured()}. {self._failures()}"
        )
        plan_note = (
            "Our planner's plan differs from the seed's in one place: on the "
            "false branch it goes near the other case without observing it, "
            "because the problem states that exactly one of them is labelled "
            "(`oneof`), so the label is known to be there."
            if len(plans) == 1 and plans[0].count("observe") == 1
            else "The runs executed the plan(s) above."
        )
        return "\n\n".join(
            [
                f"## {self.title}",
                "The seed claims: the robot, told to be near a small black suitcase "
                "with a white label, anchors `C` to the best-matching percept, goes "
                "near it and looks for the label; if there is none it anchors `B` "
                "from its expected position and goes there (Fig. 8). " + verdict,
                "The plan, the same on every seed and mode (the planner's, Lisp form):",
                f"```lisp\n{plan_text}\n```",
                f"The seed's plan:\n\n```lisp\n{SEED_PLAN}\n```",
                plan_note,
                table(MODE_HEADERS, [s.row() for s in summaries]),
                "Label placement (world truth) and success; *first visit* is how "
                "often the first case Find chose carried the label:",
                table(
                    [
                        "mode",
                        "label on b: success",
                        "label on c: success",
                        "label at first visit",
                    ],
                    placement_rows,
                ),
                "Per seed (*before* = the case the robot truly stands before at the "
                f"end: within {NEAR:.2f} m and {math.degrees(FACING):.0f}° of its heading; "
                "st. = plan steps, acq. = camera acquisitions):",
                table(
                    ["seed", "label on", "found at visit", *self.modes],
                    seed_rows,
                ),
            ]
        )


def run(settings: Settings, plans: PlanCache) -> SuitcaseResult:
    """Run the suitcase scenario on every seed in every mode and score it.

    Args:
        settings: Seeds and modes.
        plans: The shared plan cache.

    Returns:
        The scored runs.
    """
    runs = []
    for mode in settings.modes:
        for seed_run in run_seeds(
            SCENARIO, settings.seeds, mode, plans, evaluate, settings.world()
        ):
            labelled, found_first, before = seed_run.evidence
            runs.append(
                SuitcaseRun(
                    seed=seed_run.report.seed,
                    mode=mode,
                    labelled=labelled,
                    found_first=found_first,
                    ends_before=before,
                    report=seed_run.report,
                )
            )
    return SuitcaseResult(tuple(runs), settings.seeds, settings.modes)
