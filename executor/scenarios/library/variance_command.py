"""``anchorplan experiment variance``, the library scenario's command (seed 000, Figs. 5-7).

The relative-anchors paper's Monte Carlo simulation of the book holder's variance
through the cart-holder relation (:mod:`anchoring.variance`), as a table and a
figure. The library record declares it (``Scenario.commands``); the CLI makes the
sub-command from :func:`add_arguments` and :func:`run`.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from anchoring.variance_config import VarianceConfig
from executor import arguments
from executor.errors import EXIT_BAD_INPUT, CliError
from executor.output_files import OutputError, check_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from anchoring.variance import VarianceRun

#: Bounds of the simulation's counts (memory: runs x iterations poses).
MAX_RUNS = 100_000
MAX_ITERATIONS = 100

#: A variance flag's value (> 0, finite).
VARIANCE = arguments.Number(float, 0.0, 1e6, low_open=True)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``experiment variance``."""
    defaults = VarianceConfig()
    add = arguments.add_number
    runs = arguments.count(2, MAX_RUNS)
    add(parser, "--runs", runs, defaults.runs, "Monte Carlo runs")
    iterations = arguments.count(1, MAX_ITERATIONS)
    add(parser, "--iterations", iterations, defaults.iterations, "iterations per run")
    arguments.add_seed(parser, "random seed")
    level = arguments.Number(float, 0.0, 1.0, low_open=True, high_open=True)
    what = "level of the chi-square intervals"
    add(parser, "--confidence", level, defaults.confidence, what, metavar="C")
    parser.add_argument(
        "--eye-in-hand-var",
        type=VARIANCE,
        nargs=3,
        metavar=("VX", "VY", "VTHETA"),
        default=defaults.eye_in_hand_var,
        help="eye-in-hand observation variances (m², m², deg²), each "
        f"{VARIANCE.bounds()}",
    )
    tolerance = arguments.Number(float, 0.0, 10.0, low_open=True)
    what = "Eq. 1 tolerance (m)"
    add(parser, "--epsilon", tolerance, defaults.epsilon, what, metavar="M")
    parser.add_argument(
        "--covariances",
        choices=("calibrated", "seed"),
        default="calibrated",
        help="calibrated: the pixel detector's reported variances, detections drawn "
        "from measured ones (the χ² agreement tests the calibration); seed: the "
        "seed's variances, Gaussian detections",
    )
    add(
        parser,
        "--detections",
        arguments.count(2, 100_000),
        1000,
        "measured detections (library worlds) for --covariances calibrated; as "
        "many as --runs, or the runs repeat detections and the χ² interval of "
        "that many runs is too narrow",
    )
    first_seed = arguments.count(0, 2**32 - 100_001)
    parser.add_argument(
        "--detection-seed",
        type=first_seed,
        metavar="N",
        default=None,
        help="first library world seed of the measured detections, "
        f"{first_seed.bounds()} (default 40000, the first no training, calibration "
        "or experiment uses)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.add_argument(
        "--plot",
        type=arguments.file_name,
        metavar="FILE.png",
        help="write the Figs. 5-7 figure (.png, .svg or .pdf)",
    )


def run(args: argparse.Namespace) -> int:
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
    if args.plot is not None:
        try:
            check_figure(args.plot, "--plot")
        except OutputError as error:
            raise CliError(f"experiment variance: {error}") from None
    # The simulation (SciPy) is imported once the flags have been checked.
    from anchoring.variance import DetectionErrors, simulate, summarise
    from executor.report.figures import write_figure

    errors = None
    if args.covariances == "calibrated":
        if args.detections < 2:
            message = "experiment variance: --detections must be >= 2"
            raise CliError(message, EXIT_BAD_INPUT)
        from worlds.library.detections import FIRST_SEED, measured_detections

        if args.detection_seed is None:
            args.detection_seed = FIRST_SEED
        detections = measured_detections(
            args.detections, first_seed=args.detection_seed
        )
        errors = DetectionErrors(detections.cart_errors, detections.holder_errors)
        config = replace(
            config, cart_var=detections.cart_var, holder_var=detections.holder_var
        )
    run = simulate(config, np.random.default_rng(args.seed), errors)
    result = summarise(run, config)
    result["seed"] = args.seed
    result["covariances"] = args.covariances
    result["cart_var"], result["holder_var"] = config.cart_var, config.holder_var
    if args.covariances == "calibrated":
        result["detection_seeds"] = [
            args.detection_seed,
            args.detection_seed + args.detections - 1,
        ]
        result["cart_split"] = detections.split
    if args.plot is not None:
        figure = plot_variance(run, result, config)
        try:
            write_figure(figure, args.plot, "--plot", dpi=110)
        except OutputError as error:
            raise CliError(f"experiment variance: {error}") from None
        print(f"anchorplan: wrote {args.plot}", file=sys.stderr)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(format_variance(result))
    return 0


def format_variance(result: dict) -> str:
    """Format the variance table for the terminal."""
    pct = round(100 * result["confidence"])
    source = (
        "the pixel detector's calibrated variances, detections drawn from measured"
        if result.get("covariances") == "calibrated"
        else "the seed's variances, Gaussian detections"
    )
    if "detection_seeds" in result:
        first, last = result["detection_seeds"]
        source += (
            f" (library seeds {first}-{last}; {result['cart_split']} images showing "
            "the cart as two regions left out)"
        )
    lines = [
        f"Book holder O2: sample variance over {result['runs']} runs "
        f"(seed {result['seed']}), {pct}% chi-square intervals, analytic beside (m²)",
        f"{source}: cart {_vars(result['cart_var'])}, holder "
        f"{_vars(result['holder_var'])} (m², m², deg²)",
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


def _vars(values: object) -> str:
    """Format three variances."""
    return ", ".join(f"{float(v):.6g}" for v in values)  # type: ignore[attr-defined]


def plot_variance(run: VarianceRun, result: dict, config: VarianceConfig) -> Figure:
    """Return a figure like the paper's Figs. 5-7 (positions, accuracy, variance)."""
    import matplotlib

    from anchoring.accuracy import region_accuracy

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
    plt.close(fig)
    return fig
