"""The seed papers' experiments, registered explicitly, and the report that runs them.

Each experiment is a function ``(settings, plans) -> result``: it runs its
scenario(s) in-process through the public runner (or a pure simulation), scores
the runs against the world's evaluator-only truth, and returns a frozen result
(:class:`Result`: class-level ``title`` and ``claim``, ``met``, ``measured()``,
``markdown()``). To add one, write its module (``executor.experiments.runs`` has
``run_seeds``, ``ModeSummary`` and ``table`` to share) and add a line to
:data:`EXPERIMENTS`; :func:`report` and ``anchorplan experiment report`` pick it up.

>>> sorted(EXPERIMENTS)
['coffee', 'library', 'suitcase', 'traffic', 'variance']
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import ClassVar, Protocol

from executor.experiments import coffee, library, suitcase, traffic, variance
from executor.experiments.report import report
from executor.experiments.runs import Settings
from executor.runner import PlanCache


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


@dataclass(frozen=True, slots=True)
class Experiment:
    """A registered experiment.

    Attributes:
        help: One line: the paper and section it reproduces.
        run: ``(settings, plans) -> Result``.
    """

    help: str
    run: Callable[[Settings, PlanCache], Result]

    def __post_init__(self) -> None:
        if not self.help:
            raise ValueError("an experiment needs a help line")


#: Experiment name -> how to run it, in the order the report shows them.
EXPERIMENTS: dict[str, Experiment] = {
    "suitcase": Experiment(
        "seed 001, Sec. 4.1: the conditional plan to the labelled suitcase",
        suitcase.run,
    ),
    "coffee": Experiment(
        "seed 001, Sec. 1: the cup of coffee, disambiguated by the nose",
        coffee.run,
    ),
    "traffic": Experiment(
        "seed 001, Sec. 4.2: car 1 followed under the bridge, car 2 vetoed by the roads",
        traffic.run,
    ),
    "library": Experiment(
        "seed 000, Sec. III, Table I: machine-vision operations per book and mode",
        library.run,
    ),
    "variance": Experiment(
        "seed 000, Figs. 5-7: the book holder's variance through the relative anchor",
        variance.run,
    ),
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
        (name, EXPERIMENTS[name].run(settings, plans))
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
