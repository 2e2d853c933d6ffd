"""The seed papers' experiments and the report that runs them.

Each experiment belongs to the scenario it runs (``Scenario.experiments``: a name,
a help line and the entry point of a function ``(settings, plans) -> result``); it
runs its scenario in-process through the public runner (or a pure simulation),
scores the runs against the world's evaluator-only truth, and returns a frozen
result (:class:`Result`: class-level ``title`` and ``claim``, ``met``,
``measured()``, ``markdown()``). To add one, write its module in the scenario's
folder (``executor.experiments.runs`` has ``run_seeds``, ``ModeSummary`` and
``table`` to share) and list it in the scenario's record; :data:`EXPERIMENTS`,
:func:`report` and ``anchorplan experiment report`` pick it up.

>>> list(EXPERIMENTS)
['suitcase', 'coffee', 'library', 'variance', 'traffic']
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar, Protocol

from executor.experiments.report import report
from executor.experiments.runs import Settings
from executor.plans import PlanCache
from executor.scenario import Experiment, load
from executor.scenarios import SCENARIOS


class Result(Protocol):
    """What an experiment returns."""

    title: ClassVar[str]
    claim: ClassVar[str]

    @property
    def met(self) -> bool:
        """Return whether the measurement meets the seed's claim."""

    def measured(self) -> str:
        """Return the headline figures in one line."""

    def markdown(self) -> str:
        """Return the experiment's section (a ``##`` heading, prose, tables)."""


#: Experiment name -> its record, in report order: the scenarios' experiments, as
#: registered in :data:`executor.scenarios.SCENARIOS` (a view, not a registry).
EXPERIMENTS: dict[str, Experiment] = {
    experiment.name: experiment
    for spec in SCENARIOS.values()
    for experiment in spec.experiments
}


def run_experiments(
    names: Sequence[str], settings: Settings, plans: PlanCache | None = None
) -> list[tuple[str, Result]]:
    """Run the named experiments in registry order, sharing one plan cache.

    Args:
        names: Keys of :data:`EXPERIMENTS`.
        settings: Seeds, modes and the simulation seed.
        plans: Plan cache to share (a fresh one by default).

    Returns:
        (name, result) pairs.

    Raises:
        KeyError: If a name is not registered, naming the known ones.
    """
    unknown = [n for n in names if n not in EXPERIMENTS]
    if unknown:
        raise KeyError(
            f"unknown experiment {unknown[0]!r}; known: {', '.join(EXPERIMENTS)}"
        )
    plans = plans or PlanCache()
    return [
        (name, load(EXPERIMENTS[name].run)(settings, plans))
        for name in EXPERIMENTS
        if name in names
    ]


__all__ = [
    "EXPERIMENTS",
    "Experiment",
    "Result",
    "Settings",
    "report",
    "run_experiments",
]
