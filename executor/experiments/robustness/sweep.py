"""The sweep's runs: one task per (scenario, condition, seed), run where asked.

:func:`run_task` is the one per-run function: it makes the world inside the
process that runs it (pybullet is never shared across a fork), runs the
scenario through :func:`executor.runner.run_in_world`, scores it with the
scenario's truth scorer while the world is open, and returns the run's row (a
plain JSON-able dict). A run that raises is an error row, never the end of the
sweep. :func:`run_tasks` runs the tasks in-process (``workers=1``), in local
worker processes (:mod:`executor.workers`: started with
``spawn``, so each creates its own simulator, and stopped at once when the sweep
is interrupted), or as Ray tasks, and returns the rows in task order whatever order they
finish in.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.truth import (
    ERROR,
    classify,
    error_line,
    truth_scorer,
)
from executor.plans import PlanCache
from executor.scenario import FAULT_OPTIONS, Scenario

#: The anchoring mode of every swept run (the scenarios' default).
MODE = "absolute"

#: Object store of a local Ray instance (bytes): rows are small.
RAY_OBJECT_STORE = 100 * 1024 * 1024

#: One plan cache per scenario in this process (plans do not depend on the seed).
_PLANS: dict[str, PlanCache] = {}


class SweepError(RuntimeError):
    """The sweep cannot run where it was asked to (e.g. Ray is not installed)."""


@dataclass(frozen=True, slots=True)
class Task:
    """One run of the sweep.

    Attributes:
        scenario: The record of a scenario with a truth scorer (pickled to the
            worker that runs the task).
        seed: The world seed (>= 0).
        condition: The knob settings.
        settings: ``(name, value)`` of the run options the sweep sets besides
            the knobs: the scenario's own with a
            :attr:`executor.scenario.RunOption.sweep` value (the library's books
            per cart) and the camera detector when one is asked for.

    Raises:
        ValueError: For a negative seed or a setting the scenario does not take.
    """

    scenario: Scenario
    seed: int
    condition: Condition
    settings: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        if self.seed < 0:
            raise ValueError(f"a seed is >= 0, got {self.seed}")
        for name, _ in self.settings:
            if name in FAULT_OPTIONS or not self.scenario.takes(name):
                raise ValueError(f"{self.scenario.name} takes no option {name!r}")

    def options(self) -> dict[str, Any]:
        """Return the run options of this task (the knobs off default, settings)."""
        return {**self.condition.options(), **dict(self.settings)}


def settings_of(
    spec: Scenario, given: Mapping[str, Any], detector: str | None = None
) -> tuple[tuple[str, Any], ...]:
    """Return ``spec``'s sweep settings: each value given, else its sweep value.

    ``detector`` (None: the world's default) is added as the ``detector`` setting.
    """
    own = tuple(
        (name, option.sweep if given.get(name) is None else given[name])
        for name, option in spec.options.items()
        if option.sweep is not None
    )
    return own if detector is None else (*own, ("detector", detector))


def tasks_of(
    scenarios: Sequence[Scenario],
    conditions: Sequence[Condition],
    seeds: Sequence[int],
    given: Mapping[str, Any] | None = None,
    detector: str | None = None,
) -> list[Task]:
    """Return the tasks in row order: scenario, then condition, then seed.

    ``given`` (option name -> value, None for the option's sweep value) sets
    each scenario's own options that have a sweep value; ``detector`` the camera
    detector of every world (None: each world's default).
    """
    tasks = []
    for spec in scenarios:
        settings = settings_of(spec, given or {}, detector)
        for condition in conditions:
            tasks += [Task(spec, seed, condition, settings) for seed in seeds]
    return tasks


def base_row(task: Task) -> dict[str, Any]:
    """Return the columns that say which run a row is (``options``: its settings)."""
    row: dict[str, Any] = {
        "scenario": task.scenario.name,
        "seed": task.seed,
        **task.condition.knobs(),
    }
    if task.settings:
        row["options"] = dict(task.settings)
    return row


def run_task(task: Task) -> dict[str, Any]:
    """Run one task and return its row; an exception becomes an error row.

    The row: scenario, seed, every knob, ``success`` (reported), ``truth``
    (the truth scorer's verdict), ``outcome``, ``reason`` (the reported
    failure's, or the exception's line), ``truth_detail``, ``false_claims``
    (each sensed goal atom the truth denies), ``denied`` (what of a failure's
    cause the truth denies), ``disturbances`` (what a person changed, from the
    world's evaluator-only record), ``mv_operations``, ``replans`` and
    ``verification``.
    """
    try:
        return _run(task)
    except Exception as error:  # noqa: BLE001 - a bug is a row, not the sweep's end
        return error_row(task, error)


def _run(task: Task) -> dict[str, Any]:
    from executor.runner import run_in_world, world_params
    from executor.trace import Trace

    spec = task.scenario
    score = truth_scorer(spec)
    options = task.options()
    params = world_params(spec, options)
    plans = _PLANS.setdefault(spec.name, PlanCache())
    trace = Trace()
    with spec.make_world(seed=task.seed, **params) as world:
        report = run_in_world(
            spec, world, task.seed, MODE, trace=trace, plans=plans, options=options
        )
        verdict = score(world, trace, report)
        disturbed = [d.detail for d in world.disturbances]
    return {
        **base_row(task),
        "success": report.success,
        "truth": verdict.holds,
        "outcome": classify(report.success, verdict),
        "reason": "" if report.success else report.reason,
        "truth_detail": verdict.detail,
        "false_claims": list(verdict.false_claims),
        "denied": verdict.denied,
        "disturbances": disturbed,
        "mv_operations": report.mv_operations,
        "replans": report.replans,
        "verification": dict(sorted(report.verification.items())),
    }


def timed_run(task: Task) -> tuple[dict[str, Any], float]:
    """Return :func:`run_task`'s row and the run's wall time (s) in its worker."""
    start = time.perf_counter()
    row = run_task(task)
    return row, time.perf_counter() - start


#: Called once per finished run.
Advance = Callable[[], None]

#: A finished run: its row, and its wall time in its worker (None if it died).
Done = tuple[dict[str, Any], "float | None"]


@dataclass(frozen=True, slots=True)
class Finished:
    """The sweep's runs, in task order.

    Attributes:
        rows: Every run's row (deterministic for given tasks).
        seconds: Every run's wall time in its worker (None where the worker
            died): for the footer of a report, never in the rows.
    """

    rows: tuple[dict[str, Any], ...]
    seconds: tuple[float | None, ...]

    def seconds_per_run(self) -> dict[str, float]:
        """Return scenario -> mean wall time of its runs in the workers (s)."""
        times: dict[str, list[float]] = {}
        for row, seconds in zip(self.rows, self.seconds, strict=True):
            if seconds is not None:
                times.setdefault(row["scenario"], []).append(seconds)
        return {name: sum(t) / len(t) for name, t in times.items()}


def _finished(done: Sequence[Done | None]) -> Finished:
    kept = [d for d in done if d is not None]
    return Finished(tuple(r for r, _ in kept), tuple(t for _, t in kept))


def run_tasks(
    tasks: Sequence[Task],
    *,
    workers: int = 1,
    ray: str | None = None,
    advance: Advance | None = None,
) -> Finished:
    """Run every task; return the rows (and times) in task order.

    Args:
        tasks: The runs.
        workers: Local processes (1: in this process, no pool); with ``ray``
            the CPUs of a ``local`` Ray instance.
        ray: None for local workers, else ``local`` (start a Ray instance
            here), ``auto`` or a cluster address (``ray.init(address=...)``).
        advance: Called once per finished run (a progress bar).

    Raises:
        ValueError: If ``workers`` < 1.
        SweepError: If Ray is asked for and not installed, or cannot start.
    """
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    tick = advance or _nothing
    if ray is not None:
        return _run_ray(tasks, ray, workers, tick)
    if workers == 1:
        done: list[Done | None] = []
        for task in tasks:
            done.append(timed_run(task))
            tick()
        return _finished(done)
    return _run_pool(tasks, workers, tick)


def _run_pool(tasks: Sequence[Task], workers: int, tick: Advance) -> Finished:
    """Run the tasks in ``workers`` spawned processes (stopped at once on Ctrl-C)."""
    from executor.workers import run_pool

    done: list[Done] = run_pool(timed_run, tasks, workers, died=_died_of, done=tick)
    return _finished(done)


def _died_of(task: Task, why: str) -> Done:
    """Return the error row of a run whose worker died (``why``)."""
    return error_row(task, RuntimeError(why)), None


def _died(task: Task, error: BaseException) -> Done:
    """Return the error row of a run whose worker died (``error``)."""
    return error_row(task, error), None


def error_row(task: Task, error: BaseException) -> dict[str, Any]:
    """Return the row of a run that raised ``error`` (counted apart, as ``errors``)."""
    return {
        **base_row(task),
        "success": None,
        "truth": None,
        "outcome": ERROR,
        "reason": error_line(error),
        "truth_detail": "",
        "false_claims": [],
        "denied": "",
        "disturbances": [],
        "mv_operations": None,
        "replans": None,
        "verification": {},
    }


def _run_ray(
    tasks: Sequence[Task], address: str, workers: int, tick: Advance
) -> Finished:
    """Run the tasks as Ray remote tasks (``address``: local, auto or an address)."""
    ray = import_ray()
    _init_ray(ray, address, workers)
    try:
        remote = ray.remote(num_cpus=1)(timed_run)
        refs = [remote.remote(task) for task in tasks]
        index = {ref: i for i, ref in enumerate(refs)}
        done: list[Done | None] = [None] * len(tasks)
        pending = list(refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                i = index[ref]
                try:
                    done[i] = tuple(ray.get(ref))  # type: ignore[assignment]
                except Exception as error:  # noqa: BLE001 - a dead worker is a row
                    done[i] = _died(tasks[i], error)
                tick()
        return _finished(done)
    finally:
        ray.shutdown()


def _init_ray(ray: Any, address: str, workers: int) -> None:
    """Connect to Ray, or start a local instance of ``workers`` CPUs.

    A local instance's workers import anchorplan from this checkout, as the
    driver does (its processes inherit ``PYTHONPATH``); a cluster's nodes need
    anchorplan installed.

    Raises:
        SweepError: If Ray cannot start or connect.
    """
    quiet = {"log_to_driver": False, "logging_level": "WARNING"}
    saved = os.environ.get("PYTHONPATH")
    try:
        if address == "local":
            root = str(Path(__file__).resolve().parents[3])
            os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (root, saved) if p)
            ray.init(
                num_cpus=workers,
                include_dashboard=False,
                object_store_memory=RAY_OBJECT_STORE,
                **quiet,
            )
        else:
            ray.init(address=address, **quiet)
    except (ConnectionError, RuntimeError, ValueError) as error:
        raise SweepError(f"--ray {address}: {error_line(error)}") from None
    finally:
        if saved is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = saved


def import_ray() -> Any:
    """Return the ``ray`` module.

    Raises:
        SweepError: If Ray is not installed, saying how to install it.
    """
    try:
        import ray
    except ImportError:
        raise SweepError(
            '--ray needs Ray, an optional extra: pip install -e ".[cluster]"'
        ) from None
    return ray


def _nothing() -> None:
    """Count nothing."""
