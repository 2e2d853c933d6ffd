"""The learned nose (seed 001, Sec. 5.2): collect, train, measure, write the model.

Readings are collected in coffee worlds (``worlds.coffee.readings``: seeded, each
labelled from the world's evaluator-only truth, which only this offline training
sees) at several sensor noise scales (:data:`NOISE_SCALES`: as a real e-nose is
trained across drift, humidity and unit variation, so that its calibrated
probability and its novelty gate hold for a noisier unit than the factory's), a
calibrated classifier is fitted (``anchoring.smell_training``), measured by
cross-validation grouped by sensor unit and reported per noise scale, and
written as the JSON model the
coffee scenario's ``coffee`` and ``chocolate`` predicates read
(``worlds.coffee.SMELL_MODEL``). ``anchorplan experiment nose`` calls
:func:`train_nose`; the shipped model is its output for :data:`DEFAULT_SEED`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from types import MappingProxyType

import numpy as np

from anchoring.smell import SmellModel, log_odds, save_model
from anchoring.smell_training import (
    ComparisonFigures,
    TrainingConfig,
    TrainingReport,
    comparison_margin,
    train,
)

#: The seed of the shipped model (``worlds/coffee/smell_model.json``).
DEFAULT_SEED = 0

#: How a message names each setting (the command line passes its flags instead).
NAMES: Mapping[str, str] = MappingProxyType(
    {
        "seed": "seed",
        "worlds": "worlds",
        "per_world": "per_world",
        "noise_scales": "noise scales",
    }
)

#: The sensor noise scales (``Faults.noise_scale``: the nose's noise,
#: offset, gain and drift deviations times K) readings are collected at. A model
#: trained at x1 alone gates most readings of a x3 nose as novel and is
#: overconfident at x2 (``docs/experiments.md``, the learned nose).
NOISE_SCALES: tuple[float, ...] = (1.0, 1.5, 2.0, 2.5, 3.0)

#: The shipped model's band around 0.5 in which a degree is unknown
#: (``SmellModel.undecided``, its half-width): a degree of "coffee" between 0.3 and
#: 0.7 is a reading the nose cannot judge, not a verdict (at x3 a biased unit's
#: readings of the chocolate hover there: three above 0.5 would have the robot
#: grasp it).
UNDECIDED = 0.2

#: Readings taken at each placement of the nose for the comparison margin: a
#: mean of them is what a robot gets from one object (it smells it several
#: times from where it stands); the fewest evidence readings a candidate's mean
#: needs (``executor.verification.comparison``).
COMPARISON_READINGS = 3

#: Placements of the nose per world for the comparison margin, alternating
#: between the two cups (so pairs of one cup's placements are same-odour pairs).
COMPARISON_PLACEMENTS = 8

#: The quantile of same-odour differences taken as the comparison margin.
COMPARISON_QUANTILE = 0.995


@dataclass(frozen=True, slots=True)
class NoseSettings:
    """What to collect and how to fit.

    Attributes:
        seed: Seeds the training worlds and the nose's placements.
        worlds: Coffee worlds (sensor units) to collect in at each noise scale.
        per_world: Readings per world.
        noise_scales: The sensor noise scales to collect at (distinct, > 0).
        training: The fit's parameters.
        names: How messages name the settings (:data:`NAMES`; the command line's
            flags); not part of the settings' value.

    Raises:
        ValueError: On a negative seed, fewer worlds in all than folds, fewer than
            two readings per world, or no, repeated or non-positive noise scales.
    """

    seed: int = DEFAULT_SEED
    worlds: int = 36
    per_world: int = 20
    noise_scales: tuple[float, ...] = NOISE_SCALES
    training: TrainingConfig = TrainingConfig(undecided=UNDECIDED)
    names: Mapping[str, str] = field(
        default_factory=lambda: NAMES, compare=False, repr=False
    )

    def __post_init__(self) -> None:
        n = {**NAMES, **self.names}
        folds = self.training.folds
        total = self.worlds * len(self.noise_scales)
        if self.seed < 0 or self.worlds < 1 or self.per_world < 2:
            raise ValueError(
                f"need {n['seed']} >= 0, {n['worlds']} >= 1 and {n['per_world']} "
                f">= 2, got {self.seed}, {self.worlds}, {self.per_world}"
            )
        scales = tuple(float(k) for k in self.noise_scales)
        if (
            not scales
            or len(set(scales)) != len(scales)
            or not all(math.isfinite(k) and k > 0.0 for k in scales)
        ):
            raise ValueError(
                f"need distinct {n['noise_scales']} > 0, got {list(self.noise_scales)}"
            )
        if total < folds:
            raise ValueError(
                f"{n['worlds']} {self.worlds} x {len(scales)} {n['noise_scales']} "
                f"give {total} sensor units, fewer than the {folds} folds; raise "
                f"{n['worlds']}"
            )
        object.__setattr__(self, "noise_scales", scales)
        per_class = self.fold_readings()
        needed = self.training.calibration_folds
        if per_class < needed:
            raise ValueError(
                f"too few readings: a training fold holds {per_class} of each odour "
                f"({n['worlds']} {self.worlds} x {len(scales)} {n['noise_scales']}, "
                f"{n['per_world']} {self.per_world}) and its calibration needs "
                f"{needed}; raise {n['worlds']} or {n['per_world']}"
            )

    def fold_readings(self) -> int:
        """Return the fewest readings of one odour in a cross-validation training fold.

        Readings alternate between the two cups, so a unit gives
        ``per_world // 2`` of each; the largest held-out fold has
        ``ceil(units / folds)`` units.

        >>> NoseSettings(worlds=2, per_world=2).fold_readings()
        8
        """
        units = self.worlds * len(self.noise_scales)
        held_out = -(-units // self.training.folds)
        return (units - held_out) * (self.per_world // 2)


@dataclass(frozen=True, slots=True)
class NoseResult:
    """A trained model and what was measured.

    Attributes:
        settings: How it was made.
        model: The model fitted on every reading.
        report: Grouped cross-validation of the fit.
        readings: Readings collected.
        coffee: How many of them were labelled coffee.
        comparison: How the model's comparison margin was set and what it splits.
    """

    settings: NoseSettings
    model: SmellModel
    report: TrainingReport
    readings: int
    coffee: int
    comparison: ComparisonFigures

    def text(self) -> str:
        """Return the result as a few lines and a reliability table."""
        r = self.report
        scales = ", ".join(f"{k:g}" for k in self.settings.noise_scales)
        lines = [
            f"nose: {self.readings} readings ({self.coffee} coffee) in "
            f"{self.settings.worlds} coffee worlds at each noise scale ({scales}), "
            f"seed {self.settings.seed}; {len(self.model.channels)} channels",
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
        lines.append("per noise scale (held-out):  K  n  accuracy  Brier  ECE  unknown")
        for f in r.strata:
            lines.append(
                f"  x{f.stratum:g}  {f.readings}  {f.accuracy:.3f}  {f.brier:.4f}  "
                f"{f.calibration_error:.4f}  {f.unknown:.2%}"
            )
        c = self.comparison
        lines.append(
            f"comparison margin {c.margin:.3f} log-odds (the largest quantile "
            f"{c.quantile:g} of a noise scale's same-unit same-odour pairs of "
            f"placements, means of {c.per_mean} readings; of all {c.same_pairs} "
            f"{c.same_exceed:.2%} exceed it): of {c.different_pairs} coffee / "
            f"chocolate pairs {c.separated:.1%} separated, {c.reversed:.1%} reversed"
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
        ValueError: If the readings collected are too few to set the model's
            comparison margin.
        OSError: If ``out`` cannot be written.
    """
    from worlds.coffee.readings import collect_air, collect_readings

    parts = [
        collect_readings(
            _scale_seed(settings.seed, i),
            settings.worlds,
            settings.per_world,
            noise_scale=k,
        )
        for i, k in enumerate(settings.noise_scales)
    ]
    # clean air in other worlds (the next seeds): the nothing-to-smell gate
    air = np.concatenate(
        [
            collect_air(
                _scale_seed(settings.seed, len(settings.noise_scales) + i),
                settings.worlds,
                noise_scale=k,
            )
            for i, k in enumerate(settings.noise_scales)
        ]
    )
    labels = np.concatenate([d.labels for d in parts])
    # a group is one sensor unit: its world seed, kept apart per noise scale
    groups = np.concatenate(
        [d.worlds + np.int64(i) * 2**31 for i, d in enumerate(parts)]
    )
    strata = np.concatenate(
        [np.full(len(d), k) for k, d in zip(settings.noise_scales, parts, strict=True)]
    )
    provenance = {
        "made_by": "anchorplan experiment nose",
        "seed": settings.seed,
        "worlds": settings.worlds,
        "per_world": settings.per_world,
        "noise_scales": list(settings.noise_scales),
        "readings": len(labels),
        "air_readings": len(air),
        "max_distance_m": round(max(float(d.distances.max()) for d in parts), 4),
    }
    model, report = train(
        np.concatenate([d.readings for d in parts]),
        labels,
        groups,
        parts[0].channels,
        "coffee",
        settings.training,
        provenance,
        strata,
        air,
    )
    try:
        figures = _comparison(settings, model)
    except ValueError as error:
        n = {**NAMES, **settings.names}
        raise ValueError(
            f"too few readings to set the comparison margin ({error}); raise "
            f"{n['worlds']} or {n['per_world']}"
        ) from None
    training = {**dict(model.training), "comparison": asdict(figures)}
    model = replace(model, comparison_margin=figures.margin, training=training)
    if out is not None:
        save_model(model, out)
    coffee = int((labels == "coffee").sum())
    return NoseResult(settings, model, report, len(labels), coffee, figures)


def _comparison(settings: NoseSettings, model: SmellModel) -> ComparisonFigures:
    """Set the model's comparison margin on readings of further worlds.

    Each placement of the nose gives :data:`COMPARISON_READINGS` readings in a
    row; the mean of their log-odds (:func:`anchoring.smell.log_odds`) is one
    object's as a robot smells it. Pairs of placements
    at one cup of one unit are same-odour pairs (two positions, one bias). The
    margin is the largest of the noise scales' :data:`COMPARISON_QUANTILE`
    quantiles (the robot does not know its nose's noise); the figures returned
    measure it on the readings of every scale.
    """
    from worlds.coffee.readings import collect_readings

    offset = 2 * len(settings.noise_scales)
    parts = [
        collect_readings(
            _scale_seed(settings.seed, offset + i),
            settings.worlds,
            COMPARISON_PLACEMENTS,
            noise_scale=k,
            per_placement=COMPARISON_READINGS,
        )
        for i, k in enumerate(settings.noise_scales)
    ]
    degrees = [log_odds(model.evidence(d.readings, "coffee")) for d in parts]
    margin = max(
        comparison_margin(
            e, d.labels, d.worlds, "coffee", COMPARISON_READINGS, COMPARISON_QUANTILE
        ).margin
        for e, d in zip(degrees, parts, strict=True)
    )
    return comparison_margin(
        np.concatenate(degrees),
        np.concatenate([d.labels for d in parts]),
        np.concatenate([d.worlds + np.int64(i) * 2**31 for i, d in enumerate(parts)]),
        "coffee",
        COMPARISON_READINGS,
        COMPARISON_QUANTILE,
        margin,
    )


def _scale_seed(seed: int, index: int) -> int:
    """Return the collection seed of the ``index``-th noise scale of ``seed``.

    >>> _scale_seed(0, 0) == _scale_seed(0, 0) != _scale_seed(0, 1)
    True
    """
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def train_command(
    seed: int,
    worlds: int,
    per_world: int,
    out: Path | None,
    noise_scales: tuple[float, ...] = NOISE_SCALES,
    names: Mapping[str, str] = NAMES,
) -> NoseResult:
    """Train as ``anchorplan experiment nose`` asks (:mod:`.command`).

    Raises:
        ValueError: If the settings are out of range (before anything is
            collected), each named as ``names`` says.
        OSError: If ``out`` cannot be written.
    """
    settings = NoseSettings(seed, worlds, per_world, noise_scales, names=names)
    return train_nose(settings, out)
