"""``anchorplan bench planner``: the shipped domains and the public contingent benchmarks."""

from __future__ import annotations

import argparse
import fnmatch
import json
import sys
from pathlib import Path

import planner
from executor import arguments
from executor.commands.plan import add_engine_argument
from executor.errors import EXIT_OK, CliError
from executor.progress import progress
from executor.scenarios_pddl import PDDL_SCENARIOS
from planner.reading.files import FileTextError, read_text

HELP = "run the planner on the shipped domains and the public contingent benchmarks"
REPO = Path(__file__).resolve().parents[2]
# Beside the checkout (../shared), or beside the folder of worktrees holding it.
DEFAULT_DIR = (
    next(
        (p / "shared" for p in REPO.parents if (p / "shared" / "benchmarks").is_dir()),
        REPO.parent / "shared",
    )
    / "benchmarks"
    / "contingent"
)

#: The instances the default run covers (``--all`` runs every pair of INDEX.md): a row or
#: more per family, the same small instances ``tests/planner/test_families.py`` checks, and
#: cloghuge and wumpus10 (both domains), the smallest of those only the in-process greedy
#: search and the information-directed sensing positions plan.
DEFAULT_SELECTION = (
    "blocks/*",
    "ebtcs/*",
    "ctp/p[1-9]",
    "ctp/p1[0-4]",
    "unix/unix[1-4]",
    "doors/doors[579]",
    "doors-prp/n0[579]-clg",
    "medpks/medpks0[1-9]?",
    "colorballs/colorballs-02-[23]",
    "colorballs/colorballs-0[3-9]-1",
    "colorballs/colorballs-1?-1",
    "colorballs/colorballs-0[34]-2",
    "localize/localize[35]",
    "rocksample/RockSample4-2",
    "wumpus/wumpus05",
    "wumpus/wumpus10*",
    "clog/*",
    "elog/*",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``anchorplan bench planner``."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    arguments.add_number(
        parser, "--timeout", arguments.seconds, 60, "seconds per instance", metavar="S"
    )
    add_engine_argument(parser)
    parser.add_argument(
        "--dir",
        type=Path,
        default=DEFAULT_DIR,
        help="benchmark folder, holding INDEX.md (default %(default)s)",
    )
    parser.add_argument("--all", action="store_true", help="every pair of INDEX.md")
    parser.add_argument(
        "--only",
        action="append",
        default=[],
        metavar="GLOB",
        help="glob on DOMAIN/INSTANCE or a shipped domain's name (repeatable)",
    )
    parser.add_argument(
        "--no-shipped", action="store_true", help="skip the shipped domains"
    )


def benchmark_pairs(folder: Path) -> list[tuple[str, Path, Path]]:
    """Read INDEX.md of the benchmark folder: ``(domain/instance, domain, problem)``.

    A pair is a table row whose third cell names a ``.pddl`` domain file; the
    problem file (fourth cell) may have any name (elog's are ``pfile5``,
    ``pfile7``). The header and separator rows name no such file.
    """
    index = folder / "INDEX.md"
    if not index.is_file():
        raise CliError(f"{index}: no benchmark index there (use --dir)")
    try:
        text = read_text(index)
    except FileTextError as error:
        raise CliError(f"{error} (--dir)") from None
    pairs = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) > 4 and cells[2].endswith(".pddl") and "/" in cells[3]:
            pairs.append(
                (f"{cells[0]}/{cells[1]}", folder / cells[2], folder / cells[3])
            )
    return pairs


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print the table (or JSON)."""
    selected: list[tuple[str, Path, Path]] = []
    if not args.no_shipped:
        for name, folder in PDDL_SCENARIOS.items():
            selected.append((name, folder / "domain.pddl", folder / "problem.pddl"))
    patterns = args.only or ([] if args.all else list(DEFAULT_SELECTION))
    for name, d, p in benchmark_pairs(args.dir):
        if (
            args.all
            and not args.only
            or any(fnmatch.fnmatch(name, pat) for pat in patterns)
        ):
            selected.append((name, d, p))
    if args.only:
        selected = [
            s for s in selected if any(fnmatch.fnmatch(s[0], pat) for pat in args.only)
        ]
        if not selected:
            raise CliError(
                f"--only {' '.join(args.only)} matches no instance (shipped domains "
                f"by name, benchmarks as DOMAIN/INSTANCE in {args.dir / 'INDEX.md'})"
            )
    if not selected:
        raise CliError(
            f"nothing to benchmark: --no-shipped, and no instance of "
            f"{args.dir / 'INDEX.md'} selected"
        )
    if args.engine not in planner.available_engines():
        raise CliError(
            f"unknown or unavailable engine {args.engine!r}; "
            f"available: {', '.join(planner.available_engines())}"
        )
    from planner.bench import (  # the planner, when it runs
        TABLE_HEADER,
        bench,
        format_row,
        read_reference,
    )

    rows = []
    cpor = read_reference(args.dir / "CPOR.md")
    if not args.json:
        print(TABLE_HEADER)
    with progress(len(selected), "planner benchmark") as advance:
        for row in bench(selected, args.engine, args.timeout):
            rows.append(row)
            advance(note=row.name)
            if not args.json:
                print(format_row(row, cpor.get(row.name)), flush=True)
    if args.json:
        doc = {
            "problems": [
                {
                    "name": r.name,
                    "solved": r.solved,
                    "time_s": round(r.time_s, 4),
                    "nodes": r.nodes,
                    "validated": r.validated,
                }
                for r in rows
            ]
        }
        json.dump(doc, sys.stdout, indent=2)
        print()
    else:
        solved = sum(r.solved and r.validated for r in rows)
        print(f"\n{solved} of {len(rows)} solved and validated", file=sys.stderr)
    return EXIT_OK
