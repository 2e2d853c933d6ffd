"""Whole-process time of ``anchorplan plan`` against CPOR's ``Run.exe``, side by side.

For every pair of the shared contingent set (``INDEX.md``, read as ``anchorplan bench planner``
reads it: a ``wumpus/wumpus05 (d-dead)`` row on its own domain file) that both planners solve,
the two commands run in turn, ours then CPOR's, ``--runs`` times (``--runs-small`` for the
``--small`` instances), and each run's CPU time (user + system, the operating system's
accounting of the finished process and of the processes it waited for: Mono's, the
classical engine's) and wall time are taken. Each pair gives a ratio, ours / CPOR's; a
row is the median of its pairs, the summary the median of the rows. Both do the same job:
read the domain and problem, plan, write the plan as a Graphviz digraph to a file
(``anchorplan plan --format dot`` to its standard output, redirected; ``Run.exe`` to the file
it is given) and print a line about it. An instance counts as solved by CPOR when it exits
0 and its digraph has a Goal node, by us when we exit 0.

Conditions (``--cache``): ``with``, every module's bytecode cached (``PYTHONPYCACHEPREFIX``
a scratch folder, filled by the first run), as an installed package runs; ``without``, this
checkout's modules compiled from source in every run (``PYTHONDONTWRITEBYTECODE`` set, no
``__pycache__`` under the packages), as an editable install runs where bytecode is not
written; the installed libraries keep their caches in both.

CPOR is built as ``../shared/benchmarks/contingent/CPOR.md`` says, outside the repository;
``--cpor`` names its ``Run.exe``. Run under ``nice -n 10`` on a shared machine: the figures
are ratios of runs taken side by side, and the load average is printed with them.

    nice -n 10 python benchmarks/whole_process.py --cpor /path/to/Run.exe
"""

from __future__ import annotations

import argparse
import datetime
import fnmatch
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("planner", "executor", "anchoring", "worlds")
#: The shared set, beside the checkout (../shared) or beside the worktrees' folder.
DEFAULT_SET = next(
    (
        p / "shared/benchmarks/contingent"
        for p in ROOT.parents
        if (p / "shared").is_dir()
    ),
    ROOT.parent / "shared/benchmarks/contingent",
)
SMALL = ("doors/doors5", "blocks/blocks2")


@dataclass(frozen=True, slots=True)
class Run:
    """One finished process: exit code, CPU seconds (its own and its children's), wall."""

    code: int
    cpu: float
    wall: float


@dataclass(frozen=True, slots=True)
class Row:
    """One instance under one condition: the paired runs and their medians."""

    instance: str
    condition: str
    ours: tuple[Run, ...]
    cpor: tuple[Run, ...]

    def __post_init__(self) -> None:
        if not self.ours or len(self.ours) != len(self.cpor):
            raise ValueError(
                "a row pairs as many runs of ours as of CPOR's, one at least"
            )

    def ratio(self, figure: str) -> float:
        """Return the median over pairs of ours / CPOR's ``figure`` (``cpu`` or ``wall``)."""
        return statistics.median(
            getattr(a, figure) / getattr(b, figure)
            for a, b in zip(self.ours, self.cpor, strict=True)
        )

    def median(self, side: str, figure: str) -> float:
        """Return the median ``figure`` of one side's runs (``ours`` or ``cpor``)."""
        return statistics.median(getattr(r, figure) for r in getattr(self, side))


def timed(argv: list[str], env: dict[str, str], out: Path, timeout: float) -> Run:
    """Run ``argv`` with its output in ``out``; return its exit code and times.

    A run past ``timeout`` seconds is killed (its process group) and counts as exit -9.
    """
    with out.open("wb") as sink:
        start = time.monotonic()
        child = subprocess.Popen(
            argv,
            stdin=subprocess.DEVNULL,
            stdout=sink,
            stderr=subprocess.STDOUT,
            env=env,
            start_new_session=True,
        )
        deadline = start + timeout
        while True:
            pid, status, usage = os.wait4(child.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() > deadline:
                os.killpg(child.pid, 9)
                pid, status, usage = os.wait4(child.pid, 0)
                break
            time.sleep(0.002)
        wall = time.monotonic() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    return Run(child.returncode, usage.ru_utime + usage.ru_stime, wall)


def benchmark_pairs(bench: Path) -> list[tuple[str, Path, Path]]:
    """Return ``(family/instance, domain, problem)`` for every pair of the set's ``INDEX.md``.

    The rule of ``anchorplan bench planner``: a row whose third cell names a ``.pddl``
    domain file and whose fourth a file in a folder (elog's problems are ``pfile5``,
    ``pfile7``). Read here, not imported: importing the checkout's packages would write
    their bytecode, which the ``without`` condition must not find.
    """
    found = []
    for line in (bench / "INDEX.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) > 4 and cells[2].endswith(".pddl") and "/" in cells[3]:
            found.append((f"{cells[0]}/{cells[1]}", bench / cells[2], bench / cells[3]))
    return found


def environment(condition: str, prefix: Path) -> dict[str, str]:
    """Return the environment of our runs under ``condition`` (see the module docstring)."""
    env = dict(os.environ)
    env.pop("PYTHONPYCACHEPREFIX", None)
    if condition == "with":
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(prefix)
    else:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def cached_bytecode() -> list[Path]:
    """Return the ``__pycache__`` folders under this checkout's packages."""
    return [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("__pycache__")]


def main(argv: list[str] | None = None) -> int:
    """Measure and print the table; see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cpor", type=Path, required=True, help="CPOR's Run.exe")
    parser.add_argument(
        "--mono", default="mono", help="the Mono runtime (default mono)"
    )
    parser.add_argument(
        "--set", type=Path, default=DEFAULT_SET, help="benchmark folder"
    )
    parser.add_argument(
        "--only", default="*", help="instances by glob (family/instance)"
    )
    parser.add_argument("--runs", type=int, default=3, help="pairs per instance")
    parser.add_argument("--runs-small", type=int, default=20, help="pairs on --small")
    parser.add_argument("--small", default=",".join(SMALL), help="instances, by commas")
    parser.add_argument(
        "--cache", choices=("with", "without", "both"), default="both", help="condition"
    )
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds a run")
    args = parser.parse_args(argv)
    if not args.cpor.is_file():
        parser.error(f"--cpor {args.cpor}: no such file")
    conditions = ("with", "without") if args.cache == "both" else (args.cache,)
    if "without" in conditions and cached_bytecode():
        parser.error(
            f"{cached_bytecode()[0]}: the 'without' condition needs no __pycache__ "
            "under the packages (remove them, or give --cache with)"
        )
    ours = shutil.which("anchorplan")
    if ours is None:
        parser.error("anchorplan is not on PATH (activate the environment it is in)")
    small = set(args.small.split(","))
    scratch = Path(tempfile.mkdtemp(prefix="whole-process-"))
    prefix = scratch / "pycache"
    load_before = os.getloadavg()
    started = datetime.datetime.now(datetime.timezone.utc)
    rows: list[Row] = []
    skipped: list[str] = []
    try:
        for name, domain, problem in benchmark_pairs(args.set):
            if not fnmatch.fnmatch(name, args.only):
                continue
            ours_argv = [ours, "plan", "--format", "dot", str(domain), str(problem)]
            cpor_dot = scratch / "cpor.dot"
            cpor_argv = [
                args.mono,
                str(args.cpor),
                str(domain),
                str(problem),
                str(cpor_dot),
            ]
            base_env = dict(os.environ)
            # One run of each first: whether both solve it, and caches filled.
            first_ours = timed(
                ours_argv,
                environment(conditions[0], prefix),
                scratch / "ours.dot",
                args.timeout,
            )
            cpor_dot.unlink(missing_ok=True)
            first_cpor = timed(cpor_argv, base_env, scratch / "cpor.out", args.timeout)
            cpor_solved = (
                first_cpor.code == 0
                and cpor_dot.is_file()
                and "Goal" in cpor_dot.read_text(errors="replace")
            )
            if first_ours.code != 0 or not cpor_solved:
                skipped.append(
                    f"{name} (ours exit {first_ours.code}, CPOR "
                    f"{'solved' if cpor_solved else f'exit {first_cpor.code}, no Goal'})"
                )
                print(f"skip {skipped[-1]}", file=sys.stderr, flush=True)
                continue
            runs = args.runs_small if name in small else args.runs
            for condition in conditions:
                env = environment(condition, prefix)
                if condition == "with":
                    timed(ours_argv, env, scratch / "ours.dot", args.timeout)  # warm
                pairs_ours, pairs_cpor = [], []
                for _ in range(runs):
                    pairs_ours.append(
                        timed(ours_argv, env, scratch / "ours.dot", args.timeout)
                    )
                    pairs_cpor.append(
                        timed(cpor_argv, base_env, scratch / "cpor.out", args.timeout)
                    )
                row = Row(name, condition, tuple(pairs_ours), tuple(pairs_cpor))
                rows.append(row)
                print(
                    f"{name} {condition}: cpu {row.ratio('cpu'):.2f} wall "
                    f"{row.ratio('wall'):.2f} ({runs} pairs)",
                    file=sys.stderr,
                    flush=True,
                )
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    load_after = os.getloadavg()
    print(table(rows, conditions, skipped, started, load_before, load_after))
    return 0


def table(
    rows: list[Row],
    conditions: tuple[str, ...],
    skipped: list[str],
    started: datetime.datetime,
    load_before: tuple[float, float, float],
    load_after: tuple[float, float, float],
) -> str:
    """Return the markdown table of ``rows`` and its summary lines."""
    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
        capture_output=True,
        text=True,
        check=False,
    ).stdout.strip()
    label = {"with": "bytecode cached", "without": "no bytecode cache"}
    lines = [
        f"Measured {started:%Y-%m-%d %H:%M} UTC at commit {commit}; 1-minute load "
        f"average {load_before[0]:.1f} before, {load_after[0]:.1f} after.",
        "",
        "| instance | condition | pairs | ours CPU / wall s | CPOR CPU / wall s "
        "| ratio CPU | ratio wall |",
        "|---|---|---:|---|---|---:|---:|",
    ]
    for row in rows:
        lines.append(
            f"| {row.instance} | {label[row.condition]} | {len(row.ours)} "
            f"| {row.median('ours', 'cpu'):.3f} / {row.median('ours', 'wall'):.3f} "
            f"| {row.median('cpor', 'cpu'):.3f} / {row.median('cpor', 'wall'):.3f} "
            f"| {row.ratio('cpu'):.2f} | {row.ratio('wall'):.2f} |"
        )
    lines.append("")
    for condition in conditions:
        mine = [r for r in rows if r.condition == condition]
        if not mine:
            continue
        cpu = statistics.median(r.ratio("cpu") for r in mine)
        wall = statistics.median(r.ratio("wall") for r in mine)
        above = [r.instance for r in mine if r.ratio("cpu") > 1]
        lines.append(
            f"- {label[condition]}: median ratio over the {len(mine)} instances both "
            f"solve, CPU {cpu:.2f}, wall {wall:.2f}; CPU ratio above 1 on "
            f"{len(above)}" + (f" ({', '.join(above)})" if above else "")
        )
    if skipped:
        lines.append(f"- not both solved ({len(skipped)}): {'; '.join(skipped)}")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
