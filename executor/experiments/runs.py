"""Run one scenario over many seeds in-process and summarise the runs per mode.

The shared machinery of the scenario experiments: every run goes through the
public :func:`executor.runner.run_in_world` with one plan cache, and an
*evaluator* callback scores it against the world's ground truth while the world
is still open. Evaluators may use the worlds' evaluator-only truth API
(``true_pose``, ``true_position``, ``held_object`` and the scenario's drawn facts
such as ``labelled``); the executor never does.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, ClassVar, Generic, Protocol, TypeVar

from executor.context import MODES
from executor.scenario import WORLD_OPTIONS, Scenario
from executor.trace import Trace

if TYPE_CHECKING:  # the runner (and the simulator) load when a run starts
    import worlds
    from executor.runner import PlanCache, RunReport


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


E = TypeVar("E")

#: The modes the seeds compare (``accuracy`` is ours: the library runs it besides).
SEED_MODES = ("none", "absolute", "relative")

#: The camera detectors a report may run every world with.
DETECTORS: tuple[str, ...] = tuple(WORLD_OPTIONS["detector"].choices or ())

#: Anchoring operations counted by the resolver, in the order tables show them.
OPERATIONS = ("find", "track", "reacquire", "relative")


@dataclass(frozen=True, slots=True)
class Settings:
    """What the report runs: the world seeds, the anchoring modes, the rng seed.

    Attributes:
        seeds: World seeds of the scenario experiments (distinct, >= 0).
        modes: Anchoring modes to run each scenario seed in.
        seed: Seed of the random generator of pure simulations (variance).
        detector: The camera detector of every scenario world (``pixels`` or
            ``oracle``); None: each world's default.

    Raises:
        ValueError: If there are no seeds, a seed is negative or repeated, a
            mode is unknown, or the detector is none of the two.
    """

    seeds: tuple[int, ...] = tuple(range(20))
    modes: tuple[str, ...] = SEED_MODES
    seed: int = 0
    detector: str | None = None

    def __post_init__(self) -> None:
        if not self.seeds:
            raise ValueError("at least one seed is needed")
        if any(s < 0 for s in self.seeds) or len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"seeds must be distinct and >= 0, got {self.seeds}")
        unknown = [m for m in self.modes if m not in MODES]
        if not self.modes or unknown:
            raise ValueError(f"modes must be some of {', '.join(MODES)}, got {unknown}")
        if self.seed < 0:
            raise ValueError(f"seed must be >= 0, got {self.seed}")
        if self.detector not in (None, *DETECTORS):
            raise ValueError(
                f"detector must be one of {', '.join(DETECTORS)}, got {self.detector!r}"
            )

    def world(self) -> dict[str, str]:
        """Return the world parameters the settings fix (the detector, if given).

        >>> Settings(detector="pixels").world(), Settings().world()
        ({'detector': 'pixels'}, {})
        """
        return {} if self.detector is None else {"detector": self.detector}


@dataclass(frozen=True, slots=True)
class SeedRun(Generic[E]):
    """One run of a scenario: the executor's report and the evaluator's verdict.

    Attributes:
        report: What the executor reported (its own belief of success).
        evidence: What the evaluator measured on the world's ground truth.
    """

    report: RunReport
    evidence: E


#: Scores a finished run: (open world, its trace, the report) -> evidence.
Evaluator = Callable[["worlds.Scenario", Trace, "RunReport"], E]


def run_seeds(
    spec: Scenario,
    seeds: Iterable[int],
    mode: str,
    plans: PlanCache,
    evaluate: Evaluator[E],
    world: Mapping[str, Any] | None = None,
) -> tuple[SeedRun[E], ...]:
    """Run a scenario once per seed and score each run before closing its world.

    Args:
        spec: The scenario's record.
        seeds: World seeds.
        mode: Anchoring mode.
        plans: Plan cache shared by all runs (the plan does not depend on the seed).
        evaluate: The evaluator, called with the world still open.
        world: Further world parameters (:meth:`Settings.world`).

    Returns:
        One :class:`SeedRun` per seed, in order.

    Raises:
        SetupError: If the scenario cannot be planned.
    """
    from executor.runner import run_in_world

    runs = []
    for seed in seeds:
        with spec.make_world(seed=seed, **(world or {})) as made:
            trace = Trace()
            report = run_in_world(spec, made, seed, mode, trace=trace, plans=plans)
            runs.append(SeedRun(report, evaluate(made, trace, report)))
    return tuple(runs)


class ScoredRun(Protocol):
    """One scored run of a scenario experiment, as :class:`ModeRuns` reads it."""

    @property
    def mode(self) -> str:
        """Return the anchoring mode of the run."""

    @property
    def report(self) -> RunReport:
        """Return the executor's report."""

    @property
    def success(self) -> bool:
        """Return whether the executor succeeded and the truth agrees."""


R = TypeVar("R", bound=ScoredRun)


@dataclass(frozen=True, slots=True)
class ModeRuns(Generic[R]):
    """Scored runs of one experiment, one per seed and mode.

    Attributes:
        runs: Every run, mode by mode, seed by seed.
        seeds: The seeds.
        modes: The modes.

    Raises:
        ValueError: If there is not one run per seed and mode.
    """

    runs: tuple[R, ...]
    seeds: tuple[int, ...]
    modes: tuple[str, ...]

    def __post_init__(self) -> None:
        if len(self.runs) != len(self.seeds) * len(self.modes):
            raise ValueError("one run per seed and mode is needed")

    def of_mode(self, mode: str) -> tuple[R, ...]:
        """Return the runs of one mode, in seed order."""
        return tuple(r for r in self.runs if r.mode == mode)

    def successes(self) -> str:
        """Return the true successes of every mode, e.g. ``none 20/20, absolute 19/20``."""
        return ", ".join(
            f"{m} {sum(r.success for r in self.of_mode(m))}/{len(self.seeds)}"
            for m in self.modes
        )

    def summaries(self) -> list[ModeSummary]:
        """Return one :class:`ModeSummary` per mode, successes as the truth judged them."""
        return [
            ModeSummary.of(
                m,
                [r.report for r in self.of_mode(m)],
                sum(r.success for r in self.of_mode(m)),
            )
            for m in self.modes
        ]


@dataclass(frozen=True, slots=True)
class ModeSummary:
    """Means over the runs of one mode.

    Attributes:
        mode: The anchoring mode.
        runs: How many runs.
        successes: Runs that succeeded by the evaluator's verdict.
        steps: Mean plan steps executed.
        camera: Mean head-camera acquisitions (``mv_operations``).
        anchoring: Mean count of each anchoring operation.
    """

    mode: str
    runs: int
    successes: int
    steps: float
    camera: float
    anchoring: Mapping[str, float]

    def __post_init__(self) -> None:
        if not 0 <= self.successes <= self.runs or self.runs < 1:
            raise ValueError(f"bad counts: {self.successes} of {self.runs} runs")
        object.__setattr__(self, "anchoring", MappingProxyType(dict(self.anchoring)))

    @classmethod
    def of(cls, mode: str, reports: Sequence[RunReport], successes: int) -> ModeSummary:
        """Summarise ``reports`` (all of ``mode``), ``successes`` as judged."""
        n = len(reports)
        return cls(
            mode=mode,
            runs=n,
            successes=successes,
            steps=sum(r.steps for r in reports) / n,
            camera=sum(r.mv_operations for r in reports) / n,
            anchoring={
                op: sum(r.anchoring.get(op, 0) for r in reports) / n
                for op in OPERATIONS
            },
        )

    def row(self) -> list[str]:
        """Return the cells of :data:`MODE_HEADERS`."""
        return [
            self.mode,
            f"{self.successes}/{self.runs}",
            f"{self.steps:.2f}",
            f"{self.camera:.2f}",
            *(f"{self.anchoring[op]:.2f}" for op in OPERATIONS),
        ]


#: Column headers of :meth:`ModeSummary.row`.
MODE_HEADERS = (
    "mode",
    "success",
    "mean steps",
    "mean camera acquisitions",
    *(f"mean {op}" for op in OPERATIONS),
)


def table(headers: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """Return a GitHub-flavoured markdown table.

    >>> print(table(["a", "b"], [[1, "x"]]))
    | a | b |
    |---|---|
    | 1 | x |
    """
    lines = [
        "| " + " | ".join(headers) + " |",
        "|" + "---|" * len(headers),
    ]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def tick(ok: bool) -> str:
    """Return a check mark or a cross."""
    return "✓" if ok else "✗"
