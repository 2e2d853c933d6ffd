"""The car under the bridge (seed 001, Sec. 4.2): referential correctness, veto on and off.

Car 1 is followed by Track; under the bridge its anchor is updated by prediction only;
car 2 on the bridge shows (monocular) where car 1 would be and is vetoed by the
road-topology constraint; car 1 is reacquired at the far end. Every run is scored
afterwards against the world's evaluator-only percept sources
(:mod:`executor.scenarios.traffic.metrics`); the second arm switches the constraint off.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

from executor.experiments.runs import Settings, table
from executor.runner import PlanCache, run_scenario
from executor.scenarios.traffic import SCENARIO
from executor.scenarios.traffic.seeds import summarise


@dataclass(frozen=True, slots=True)
class TrafficResult:
    """Both arms' summaries (see :func:`executor.scenarios.traffic.seeds.summarise`).

    Attributes:
        on: Summary with the road-topology constraint.
        off: Summary without it.
    """

    on: Mapping[str, Any]
    off: Mapping[str, Any]

    title: ClassVar[str] = "Car under the bridge (seed 001, Sec. 4.2)"
    claim: ClassVar[str] = (
        "with the road constraint, car 1's anchor is never grounded on car 2 "
        "(referential correctness 100%)"
    )

    def __post_init__(self) -> None:
        for arm in (self.on, self.off):
            if not arm.get("seeds"):
                raise ValueError("an arm of the traffic experiment has no seeds")
        object.__setattr__(self, "on", MappingProxyType(dict(self.on)))
        object.__setattr__(self, "off", MappingProxyType(dict(self.off)))

    @property
    def met(self) -> bool:
        """Return whether every frame of every run with the constraint was correct."""
        return (
            self.on["referential_correctness"] == 1.0
            and self.on["seeds_with_wrong_switch"] == 0
            and self.on["successes"] == self.on["seeds"]
        )

    def measured(self) -> str:
        """Return the headline figures (runs with no followed frame said apart)."""
        on, off = self.on, self.off
        text = (
            f"correctness {_pct(on['referential_correctness'])} with the constraint, "
            f"{_pct(off['referential_correctness'])} without "
            f"({off['seeds_with_wrong_switch']}/{off['seeds']} seeds switch to car 2)"
        )
        undefined = [
            f"{arm.get('undefined', 0)} {name}"
            for name, arm in (("with", on), ("without", off))
            if arm.get("undefined", 0)
        ]
        if undefined:
            text += (
                "; runs that followed no frame (correctness undefined, left out): "
                + ", ".join(undefined)
            )
        return text

    def markdown(self) -> str:
        """Return the section: both arms side by side."""
        rows = []
        for label, key, fmt in (
            ("runs reaching the east end", "successes", "{}"),
            ("referential correctness (all frames)", "referential_correctness", "pct"),
            ("worst seed's correctness", "min_correctness", "pct"),
            ("runs that followed no frame (undefined, left out)", "undefined", "{}"),
            ("seeds whose anchor switched to car 2", "seeds_with_wrong_switch", "{}"),
            ("share of frames grounded on car 2", "wrong_frame_share", "pct"),
            ("vetoes per run", "vetoes_per_run", "{}"),
            ("frames per run", "frames_per_run", "{}"),
        ):
            cells = []
            for arm in (self.on, self.off):
                value = arm.get(key, 0)
                cells.append(_pct(value) if fmt == "pct" else fmt.format(value))
            rows.append([label, *cells])
        seeds = self.on["seeds"]
        return "\n".join(
            [
                f"## {self.title}",
                "",
                f"{seeds} seeds, scored against the world's evaluator-only record of which "
                "car produced each percept (never seen by the executor).",
                "",
                table(["", "road constraint on", "`--no-constraint`"], rows),
                "",
                "Without the constraint Track takes car 2 where car 1 would be, as in the "
                "seed's Fig. 10, and the anchor denotes car 2 until car 2 leaves the gate.",
            ]
        )


def _pct(value: float | None) -> str:
    """Format a share as a percentage; None (no frame to score) as undefined.

    >>> _pct(0.5), _pct(None)
    ('50.0%', 'undefined')
    """
    return "undefined" if value is None else f"{100 * value:.1f}%"


def run(settings: Settings, plans: PlanCache) -> TrafficResult:
    """Run the traffic scenario for every seed, with and without the constraint."""
    arms = {}
    for constraint in (True, False):
        rows = []
        for seed in settings.seeds:
            options = {
                **settings.world(),
                **({} if constraint else {"no_constraint": True}),
            }
            report = run_scenario(SCENARIO, seed, plans=plans, options=options or None)
            row = report.to_json()
            row["seconds"] = 0.0
            rows.append(row)
        arms[constraint] = summarise(rows)
    return TrafficResult(arms[True], arms[False])
