"""The learned nose (seed 001, Sec. 5.2): collect, train, measure, write the model.

Readings are collected in coffee worlds (``worlds.coffee.readings``: seeded, each
labelled from the world's evaluator-only truth, which only this offline training
sees), a calibrated classifier is fitted (``anchoring.smell_training``), measured
by cross-validation grouped by sensor unit, and written as the JSON model the
coffee scenario's ``coffee`` and ``chocolate`` predicates read
(``worlds.coffee.SMELL_MODEL``). ``anchorplan experiment nose`` calls
:func:`train_nose`; the shipped model is its output for :data:`DEFAULT_SEED`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from anchoring.smell import SmellModel, save_model
from anchoring.smell_training import TrainingConfig, TrainingReport, train

#: The seed of the shipped model (``worlds/coffee/smell_model.json``).
DEFAULT_SEED = 0


@dataclass(frozen=True, slots=True)
class NoseSettings:
    """What to collect and how to fit.

    Attributes:
        seed: Seeds the training worlds and the nose's placements.
        worlds: Coffee worlds (sensor units) to collect in.
        per_world: Readings per world.
        training: The fit's parameters.
    """

    seed: int = DEFAULT_SEED
    worlds: int = 60
    per_world: int = 20
    training: TrainingConfig = TrainingConfig()

    def __post_init__(self) -> None:
        if self.seed < 0 or self.worlds < self.training.folds or self.per_world < 2:
            raise ValueError(
                f"need seed >= 0, worlds >= {self.training.folds} (the folds) and "
                f"per_world >= 2, got {self.seed}, {self.worlds}, {self.per_world}"
            )


@dataclass(frozen=True, slots=True)
class NoseResult:
    """A trained model and what was measured.

    Attributes:
        settings: How it was made.
        model: The model fitted on every reading.
        report: Grouped cross-validation of the fit.
        readings: Readings collected.
        coffee: How many of them were labelled coffee.
    """

    settings: NoseSettings
    model: SmellModel
    report: TrainingReport
    readings: int
    coffee: int

    def text(self) -> str:
        """Return the result as a few lines and a reliability table."""
        r = self.report
        lines = [
            f"nose: {self.readings} readings ({self.coffee} coffee) in "
            f"{self.settings.worlds} coffee worlds, seed {self.settings.seed}; "
            f"{len(self.model.channels)} channels",
            f"{r.folds}-fold cross-validation grouped by sensor unit: accuracy "
            f"{r.accuracy:.3f}, Brier {r.brier:.4f}, calibration error "
            f"{r.calibration_error:.4f}, unknown {r.unknown:.2%} of held-out readings",
            "reliability (held-out):  bin  n  predicted  observed",
        ]
        for b in r.reliability:
            if b.count:
                lines.append(
                    f"  [{b.low:.1f}, {b.high:.1f})  {b.count}  "
                    f"{b.predicted:.3f}  {b.observed:.3f}"
                )
        return "\n".join(lines)


def train_nose(
    settings: NoseSettings = NoseSettings(), out: Path | None = None
) -> NoseResult:
    """Collect labelled readings, train, measure and (optionally) write the model.

    Args:
        settings: What to collect and how to fit.
        out: Where to write the model's JSON; None writes nothing.

    Raises:
        OSError: If ``out`` cannot be written.
    """
    from worlds.coffee.readings import collect_readings

    data = collect_readings(settings.seed, settings.worlds, settings.per_world)
    provenance = {
        "made_by": "anchorplan experiment nose",
        "seed": settings.seed,
        "worlds": settings.worlds,
        "per_world": settings.per_world,
        "readings": len(data),
        "max_distance_m": round(float(data.distances.max()), 4),
    }
    model, report = train(
        data.readings,
        data.labels,
        data.worlds,
        data.channels,
        "coffee",
        settings.training,
        provenance,
    )
    if out is not None:
        save_model(model, out)
    coffee = int((data.labels == "coffee").sum())
    return NoseResult(settings, model, report, len(data), coffee)


def train_command(
    seed: int, worlds: int, per_world: int, out: Path | None
) -> NoseResult:
    """Train as ``anchorplan experiment nose`` asks (the coffee record's trainer).

    Raises:
        ValueError: If the settings are out of range (before anything is collected).
        OSError: If ``out`` cannot be written.
    """
    return train_nose(NoseSettings(seed, worlds, per_world), out)
