"""The seed papers' experiments and the report that runs them.

Each experiment belongs to the scenario it runs (``Scenario.experiments``: a name,
a help line and the entry point of a function ``(settings, plans) -> result``); it
runs its scenario in-process through the public runner (or a pure simulation),
scores the runs against the world's evaluator-only truth, and returns a frozen
result (:class:`~executor.experiments.runs.Result`: class-level ``title`` and ``claim``, ``met``,
``measured()``, ``markdown()``). To add one, write its module in the scenario's
folder (``executor.experiments.runs`` has ``run_seeds``, ``ModeSummary`` and
``table`` to share) and list it in the scenario's record; :func:`experiments_of`,
:func:`report` and ``anchorplan experiment report`` pick it up.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from executor.experiments.report import report
from executor.experiments.runs import Result, Settings
from executor.plans import PlanCache
from executor.scenario import Experiment, Scenario, load


def experiments_of(scenarios: Iterable[Scenario]) -> dict[str, Experiment]:
    """Return experiment name -> its record, in report order: the scenarios' own.

    >>> from pathlib import Path
    >>> spec = Scenario("s", "help", "m:World", Path("."), experiments=(
    ...     Experiment("first", "one line", "m:run"),))
    >>> list(experiments_of([spec]))
    ['first']
    """
    return {
        experiment.name: experiment
        for spec in scenarios
        for experiment in spec.experiments
    }


def run_experiments(
    names: Sequence[str],
    experiments: Mapping[str, Experiment],
    settings: Settings,
    plans: PlanCache | None = None,
) -> list[tuple[str, Result]]:
    """Run the named experiments in the order of ``experiments``, sharing one plan cache.

    Args:
        names: Keys of ``experiments``.
        experiments: The experiments known (:func:`experiments_of`).
        settings: Seeds, modes and the simulation seed.
        plans: Plan cache to share (a fresh one by default).

    Returns:
        (name, result) pairs.

    Raises:
        KeyError: If a name is not known, naming the known ones.
    """
    unknown = [n for n in names if n not in experiments]
    if unknown:
        raise KeyError(
            f"unknown experiment {unknown[0]!r}; known: {', '.join(experiments)}"
        )
    plans = plans or PlanCache()
    return [
        (name, load(experiments[name].run)(settings, plans))
        for name in experiments
        if name in names
    ]


__all__ = [
    "Experiment",
    "Result",
    "Settings",
    "experiments_of",
    "report",
    "run_experiments",
]
