"""The planner benchmark: solve and validate a list of PDDL problems, one row each."""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from planner.grounding import GroundingError
from planner.pddl import PddlError, read_problem
from planner.solve import Status, solve
from planner.validate import validate


@dataclass(frozen=True, slots=True)
class BenchRow:
    """One benchmark problem's figures (``time_s`` = planning, ``validate_s`` = validation)."""

    name: str
    solved: bool
    status: str
    time_s: float
    validate_s: float
    nodes: int
    depth: int
    classical_calls: int
    worlds: int
    validated: bool
    message: str = ""


def bench_one(
    name: str, domain: Path, problem: Path, engine: str, timeout: float
) -> BenchRow:
    """Solve and validate one problem; errors become a row, never an exception."""
    start = time.monotonic()
    try:
        up_problem = read_problem(domain, problem)
        result = solve(up_problem, engine=engine, timeout=timeout)
    except (PddlError, GroundingError) as error:
        return BenchRow(
            name,
            False,
            "error",
            time.monotonic() - start,
            0,
            0,
            0,
            0,
            0,
            False,
            str(error),
        )
    validated = False
    v_time = 0.0
    if result.status is Status.SOLVED and result.task is not None:
        v_start = time.monotonic()
        validated = validate(result.task, result.plan).valid
        v_time = time.monotonic() - v_start
    return BenchRow(
        name=name,
        solved=result.status is Status.SOLVED,
        status=result.status.value,
        time_s=result.time_s,
        validate_s=v_time,
        nodes=result.nodes,
        depth=result.depth,
        classical_calls=result.classical_calls,
        worlds=result.worlds,
        validated=validated,
        message=result.message,
    )


def bench(
    problems: Iterable[tuple[str, Path, Path]], engine: str, timeout: float
) -> Iterable[BenchRow]:
    """Yield a :class:`BenchRow` per ``(name, domain, problem)``."""
    for name, domain, problem in problems:
        yield bench_one(name, domain, problem, engine, timeout)


def format_row(row: BenchRow) -> str:
    """Return one table line for ``row``."""
    return (
        f"| {row.name} | {'yes' if row.solved else row.status} | {row.time_s:.2f} | "
        f"{row.validate_s:.2f} | {row.nodes} | {row.depth} | {row.classical_calls} | "
        f"{row.worlds} | {'yes' if row.validated else 'no'} |"
    )


TABLE_HEADER = (
    "| problem | solved | plan s | validate s | nodes | depth | classical calls | worlds "
    "| validated |\n| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |"
)
