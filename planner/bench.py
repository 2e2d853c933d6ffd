"""The planner benchmark: solve and validate a list of PDDL problems, one row each."""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from planner.grounding.ground import GroundingError
from planner.reading.pddl import PddlError, read_problem
from planner.solve import Status, solve
from planner.validation.validate import validate


@dataclass(frozen=True, slots=True)
class BenchRow:
    """One benchmark problem's figures (``time_s`` = planning, ``validate_s`` = validation)."""

    name: str
    solved: bool
    status: str  # "gave up" for an unproven "unsolvable"
    time_s: float
    validate_s: float
    nodes: int
    depth: int
    classical_calls: int
    worlds: int
    validated: bool
    message: str = ""
    cross_check: str = "none"
    total_s: float = 0.0  # reading, planning and validating, in this process

    @property
    def validation(self) -> str:
        """Return how the plan was validated: ``yes (belief + all worlds)`` and the like."""
        if not self.solved:
            return "no"
        verdict = "yes" if self.validated else "INVALID"
        return f"{verdict} (belief + {self.cross_check} worlds)"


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
    cross_check = "none"
    if result.status is Status.SOLVED and result.task is not None:
        v_start = time.monotonic()
        report = validate(result.task, result.plan)
        validated, cross_check = report.valid, report.cross_check
        v_time = time.monotonic() - v_start
    return BenchRow(
        name=name,
        solved=result.status is Status.SOLVED,
        status=(
            "gave up"  # the incomplete search found no plan: not a proof
            if result.status is Status.UNSOLVABLE and not result.proven
            else result.status.value
        ),
        time_s=result.time_s,
        validate_s=v_time,
        nodes=result.nodes,
        depth=result.depth,
        classical_calls=result.classical_calls,
        worlds=result.worlds,
        validated=validated,
        message=result.message,
        cross_check=cross_check,
        total_s=time.monotonic() - start,
    )


def bench(
    problems: Iterable[tuple[str, Path, Path]], engine: str, timeout: float
) -> Iterable[BenchRow]:
    """Yield a :class:`BenchRow` per ``(name, domain, problem)``."""
    for name, domain, problem in problems:
        yield bench_one(name, domain, problem, engine, timeout)


@dataclass(frozen=True, slots=True)
class Reference:
    """Another planner's figures for one instance (CPOR's, from ``CPOR.md``).

    Attributes:
        solved: ``"y"``, ``"n"``, ``"t/o"``, ``"error"``... as the table says.
        wall_s: its whole-process wall time, seconds.
    """

    solved: str
    wall_s: float | None


def read_reference(path: Path) -> dict[str, Reference]:
    """Read ``CPOR.md``'s table: ``domain/instance`` -> its first day's figures.

    Rows of variants (``wumpus05 (d-dead)``) are skipped; a missing file gives ``{}``.
    """
    if not path.is_file():
        return {}
    out: dict[str, Reference] = {}
    for line in path.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 5 or cells[0] != "s" or " " in cells[2]:
            continue
        try:
            wall: float | None = float(cells[4])
        except ValueError:
            wall = None
        out[f"{cells[1]}/{cells[2]}"] = Reference(cells[3], wall)
    return out


def format_row(row: BenchRow, reference: Reference | None = None) -> str:
    """Return one table line for ``row``, with the reference planner's columns."""
    if reference is None:
        ref = "| | |"
    else:
        ref_s = "" if reference.wall_s is None else f"{reference.wall_s:.2f}"
        ratio = (
            f"{(row.total_s - row.validate_s) / reference.wall_s:.2f}"
            if reference.wall_s and reference.solved == "y" and row.solved
            else ""
        )
        ref = f"| {reference.solved} {ref_s} | {ratio} |"
    return (
        f"| {row.name} | {'yes' if row.solved else row.status} | {row.time_s:.2f} | "
        f"{row.validate_s:.2f} | {row.nodes} | {row.depth} | {row.classical_calls} | "
        f"{row.worlds} | {row.validation} {ref}"
    )


TABLE_HEADER = (
    "| problem | solved | plan s | validate s | nodes | depth | classical calls | worlds "
    "| validated | CPOR s (other day) | ours/CPOR (read + plan) |\n"
    "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | ---: |"
)
