"""``anchorplan experiment NAME``: reproduce a paper's experiment, print its table.

``anchorplan experiment report`` runs every registered experiment of
:mod:`executor.experiments` and writes the markdown of ``docs/experiments.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from anchoring.accuracy import region_accuracy
from anchoring.variance import VarianceConfig, VarianceRun, simulate, summarise
from executor.commands import experiment_nose, experiment_robustness
from executor.errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, CliError
from executor.progress import progress

HELP = "run a paper's experiment and print its table (variance, report, ...)"

#: World seeds of the report's scenario experiments unless told otherwise.
REPORT_SEEDS = 20


def add_variance_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``experiment variance``."""
    defaults = VarianceConfig()
    parser.add_argument(
        "--runs", type=int, default=defaults.runs, help="Monte Carlo runs"
    )
    parser.add_argument(
        "--iterations", type=int, default=defaults.iterations, help="iterations per run"
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    parser.add_argument(
        "--confidence",
        type=float,
        default=defaults.confidence,
        help="level of the chi-square intervals",
    )
    parser.add_argument(
        "--eye-in-hand-var",
        type=float,
        nargs=3,
        metavar=("VX", "VY", "VTHETA"),
        default=defaults.eye_in_hand_var,
        help="eye-in-hand observation variances (m², m², deg²)",
    )
    parser.add_argument(
        "--epsilon", type=float, default=defaults.epsilon, help="Eq. 1 tolerance (m)"
    )
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.add_argument("--plot", metavar="FILE.png", help="write the Figs. 5-7 figure")


def run_variance(args: argparse.Namespace) -> int:
    """Run the variance simulation of the relative-anchors paper."""
    try:
        config = VarianceConfig(
            eye_in_hand_var=tuple(args.eye_in_hand_var),
            runs=args.runs,
            iterations=args.iterations,
            confidence=args.confidence,
            epsilon=args.epsilon,
        )
    except ValueError as error:
        raise CliError(f"experiment variance: {error}", EXIT_BAD_INPUT) from None
    if args.plot and not Path(args.plot).resolve().parent.is_dir():
        message = f"experiment variance: no directory for --plot {args.plot!r}"
        raise CliError(message, EXIT_BAD_INPUT)
    run = simulate(config, np.random.default_rng(args.seed))
    result = summarise(run, config)
    result["seed"] = args.seed
    if args.plot:
        plot_variance(run, result, config, args.plot)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(format_variance(result))
    return 0


def format_variance(result: dict) -> str:
    """Format the variance table for the terminal."""
    pct = round(100 * result["confidence"])
    lines = [
        f"Book holder O2: sample variance over {result['runs']} runs "
        f"(seed {result['seed']}), {pct}% chi-square intervals, analytic beside (m²)",
        f"{'k':>3} {'var_x':>10} {'ci_x':>23} {'analytic_x':>10} "
        f"{'var_y':>10} {'ci_y':>23} {'analytic_y':>10} {'acc':>6}",
    ]
    for row in result["iterations"]:
        ci_x = f"[{row['ci_x'][0]:.6f}, {row['ci_x'][1]:.6f}]"
        ci_y = f"[{row['ci_y'][0]:.6f}, {row['ci_y'][1]:.6f}]"
        lines.append(
            f"{row['k']:>3} {row['var_x']:>10.6f} {ci_x:>23} "
            f"{row['analytic_var_x']:>10.6f} {row['var_y']:>10.6f} {ci_y:>23} "
            f"{row['analytic_var_y']:>10.6f} {row['accuracy']:>6.3f}"
        )
    lines.append(
        "floor (cart variance through the lever arm): "
        f"var_x {result['floor_var_x']:.6f}, var_y {result['floor_var_y']:.6f}; "
        "analytic within the interval: "
        f"{result['within_ci']}/{result['compared']}; acc = P(|e_x|,|e_y| < "
        f"{result['epsilon']} m)"
    )
    return "\n".join(lines)


def plot_variance(
    run: VarianceRun, result: dict, config: VarianceConfig, path: str
) -> None:
    """Write a figure like the paper's Figs. 5-7 (positions, accuracy, variance)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result["iterations"]
    ks = np.array([r["k"] for r in rows])
    fig, (ax5, ax6, ax7) = plt.subplots(1, 3, figsize=(15, 4.5))
    shown = slice(0, min(300, config.runs))
    ax5.scatter(*run.cart[:, shown, :2].reshape(-1, 2).T, s=2, c="red", label="cart O1")
    derived = run.holder[1:, shown, :2].reshape(-1, 2)
    ax5.scatter(*derived.T, s=2, c="blue", label="holder O2 via ρ")
    ax5.plot(0, 0, "k*", markersize=12, label="robot")
    ax5.set(xlabel="x (m)", ylabel="y (m)", title="Fig. 5: sampled positions")
    ax5.axis("equal")
    ax5.legend(loc="best", fontsize=8)
    eps = np.array([config.epsilon, config.epsilon])
    cart_acc = region_accuracy(np.diag(config.cart_var[:2]), eps)
    ax6.plot(ks, [r["accuracy"] for r in rows], "b-o", label="holder, analytic")
    ax6.plot(ks, [r["empirical_accuracy"] for r in rows], "bx", label="holder, sampled")
    ax6.axhline(cart_acc, color="red", label="cart (detected)")
    ax6.set(
        xlabel="iteration",
        ylabel=f"P(|e| < {config.epsilon} m)",
        title="Fig. 6: accuracy (Eq. 1)",
    )
    ax6.legend(loc="best", fontsize=8)
    for axis, colour in (("x", "red"), ("y", "blue")):
        var = np.array([r[f"var_{axis}"] for r in rows])
        ci = np.array([r[f"ci_{axis}"] for r in rows])
        ax7.errorbar(
            ks,
            var,
            yerr=[var - ci[:, 0], ci[:, 1] - var],
            fmt="o",
            color=colour,
            capsize=3,
            label=f"{axis}: sampled, χ² CI",
        )
        ax7.plot(
            ks,
            [r[f"analytic_var_{axis}"] for r in rows],
            "-",
            color=colour,
            label=f"{axis}: analytic",
        )
        ax7.axhline(result[f"floor_var_{axis}"], color=colour, linestyle=":")
    ax7.set(xlabel="iteration", ylabel="variance (m²)", title="Fig. 7: holder variance")
    ax7.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def add_report_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``experiment report``."""
    parser.add_argument(
        "--seeds",
        type=int,
        default=REPORT_SEEDS,
        metavar="N",
        help=f"world seeds 0..N-1 per scenario (default {REPORT_SEEDS})",
    )
    parser.add_argument(
        "--only",
        nargs="+",
        metavar="NAME",
        help="run only these experiments (default: all registered: suitcase, "
        "coffee, variance, ...)",
    )
    parser.add_argument(
        "--out", metavar="FILE", help="write the markdown here (default: stdout)"
    )
    parser.add_argument(
        "--html", metavar="FILE", help="also write the report as one HTML page"
    )


def _check_out(path: str, option: str = "--out") -> None:
    """Refuse an ``--out`` that cannot be written, before anything runs.

    Raises:
        CliError: If the path is a directory, its directory is missing, or either
            is not writable.
    """
    from executor.report.outputs import OutputError, check_writable

    try:
        check_writable(path, option)
    except OutputError as error:
        raise CliError(f"experiment report: {error}") from None


def report_command(args: argparse.Namespace) -> str:
    """Return the command line that reproduces a report (for its header)."""
    words = ["anchorplan experiment report", f"--seeds {args.seeds}"]
    if args.only:
        words.append("--only " + " ".join(args.only))
    if args.out:
        words.append(f"--out {args.out}")
    if args.html:
        words.append(f"--html {args.html}")
    return " ".join(words)


def run_report(args: argparse.Namespace) -> int:
    """Run the registered experiments and print or write their markdown.

    Returns:
        0 when every experiment meets its claim, 1 when one does not (the
        document is written either way).

    Raises:
        CliError: For an unknown experiment, ``--seeds`` below 1, an unwritable
            ``--out``, or a scenario that cannot be set up (exit 2).
    """
    if args.seeds < 1:
        raise CliError(f"experiment report: --seeds must be >= 1, got {args.seeds}")
    if args.out:
        _check_out(args.out)
    if args.html:
        _check_out(args.html, "--html")
    # The simulator is imported only when experiments run.
    from executor.execute import SetupError
    from executor.experiments import (
        Settings,
        experiments_of,
        report,
        run_experiments,
    )
    from executor.runner import PlanCache
    from executor.scenarios import SCENARIOS
    from executor.symbols import SymbolTableError

    known = experiments_of(SCENARIOS.values())
    names = args.only or list(known)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise CliError(
            f"experiment report: unknown experiment {unknown[0]!r}; "
            f"known: {', '.join(known)}"
        )
    settings = Settings(seeds=tuple(range(args.seeds)))
    start = time.perf_counter()
    plans = PlanCache()
    results = []
    ordered = [n for n in known if n in names]
    try:
        with progress(len(ordered), "experiments") as advance:
            for name in ordered:
                advance(0, name)
                results += run_experiments([name], known, settings, plans)
                advance()
    except (SetupError, SymbolTableError) as error:  # e.g. a bad smell model
        raise CliError(f"experiment report: {error}") from None
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    text = report(
        results,
        settings,
        command=report_command(args),
        when=datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        load=load,
        seconds=time.perf_counter() - start,
    )
    if args.html:
        from executor.report.experiments_html import experiments_html

        try:
            Path(args.html).write_text(
                experiments_html(text, results), encoding="utf-8"
            )
        except OSError as error:
            raise CliError(
                f"experiment report: cannot write {args.html}: {error}"
            ) from None
        print(f"wrote {args.html}", file=sys.stderr)
    if args.out:
        try:
            Path(args.out).write_text(text, encoding="utf-8")
        except OSError as error:
            raise CliError(
                f"experiment report: cannot write {args.out}: {error}"
            ) from None
        print(f"wrote {args.out}: {', '.join(n for n, _ in results)}")
    else:
        print(text, end="")
    return EXIT_OK if all(r.met for _, r in results) else EXIT_FAILED


#: Experiment name -> (help, add_arguments, run).
SUBCOMMANDS: dict[
    str,
    tuple[str, Callable[[argparse.ArgumentParser], None], Callable[..., int]],
] = {
    "variance": (
        "relative-anchors paper, Section III: O2 variance over iterations",
        add_variance_arguments,
        run_variance,
    ),
    "report": (
        "run the registered experiments (suitcase, coffee, variance, ...) and "
        "write their markdown (docs/experiments.md)",
        add_report_arguments,
        run_report,
    ),
    "nose": (
        experiment_nose.HELP,
        experiment_nose.add_nose_arguments,
        experiment_nose.run_nose,
    ),
    "robustness": (
        experiment_robustness.HELP,
        experiment_robustness.add_robustness_arguments,
        experiment_robustness.run_robustness,
    ),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add one sub-parser per experiment."""
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    for name, (help_text, add, run_fn) in SUBCOMMANDS.items():
        exp_parser = sub.add_parser(name, help=help_text, description=help_text)
        add(exp_parser)
        exp_parser.set_defaults(_experiment=run_fn)


def run(args: argparse.Namespace) -> int:
    """Run the chosen experiment."""
    return int(args._experiment(args))
