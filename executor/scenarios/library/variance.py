"""The variance development of the relative-anchors paper (seed 000, Figs. 5-7).

A thin report over :mod:`anchoring.variance`: the book holder is detected at the
first iteration and derived from the re-detected cart through the relative anchor
afterwards, the relation refined by the eye-in-hand camera at every manipulation.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from anchoring.variance import VarianceConfig, simulate, summarise
from executor.experiments.runs import Settings, table
from executor.runner import PlanCache


def shown_iterations(count: int) -> tuple[int, ...]:
    """Return the iterations a table shows: the first three, the fifth, the last.

    >>> shown_iterations(10)
    (1, 2, 3, 5, 10)
    >>> shown_iterations(2)
    (1, 2)
    """
    return tuple(k for k in sorted({1, 2, 3, 5, count}) if k <= count)


@dataclass(frozen=True, slots=True)
class VarianceResult:
    """The holder's variance and accuracy per iteration.

    Attributes:
        summary: :func:`anchoring.variance.summarise`'s table (read-only).
        seed: Seed of the random generator.
    """

    summary: Mapping[str, Any]
    seed: int

    title: ClassVar[str] = "Variance of the relative anchor (seed 000, Figs. 5-7)"
    claim: ClassVar[str] = (
        "the holder's variance falls and its accuracy rises with the iterations"
    )

    def __post_init__(self) -> None:
        if not self.summary.get("iterations"):
            raise ValueError("the summary has no iterations")
        object.__setattr__(self, "summary", MappingProxyType(dict(self.summary)))

    @property
    def rows(self) -> Sequence[Mapping[str, Any]]:
        """Return one row per iteration (``k`` from 1)."""
        return self.summary["iterations"]

    @property
    def derived_rising(self) -> bool:
        """Return whether the accuracy never falls once the holder is derived (k ≥ 2)."""
        acc = [r["accuracy"] for r in self.rows[1:]]
        return all(b >= a for a, b in zip(acc, acc[1:], strict=False))

    @property
    def met(self) -> bool:
        """Return whether accuracy rises from k = 2 on and the analytic fits.

        The analytic variance fits when it lies inside the 95% χ² interval in
        at least 85% of the comparisons (17 of 20): with measured detections
        and calibrated variances, one comparison in twenty falls outside by
        chance alone.
        """
        s = self.summary
        return self.derived_rising and s["within_ci"] >= 0.85 * s["compared"]

    def measured(self) -> str:
        """Return the headline figures in one line."""
        first, last = self.rows[0], self.rows[-1]
        line = f"accuracy {first['accuracy']:.3f} at k=1 (detected)"
        if len(self.rows) > 1:
            second = self.rows[1]
            line += (
                f", {second['accuracy']:.3f} at k=2 (derived), "
                f"{last['accuracy']:.3f} at k={last['k']}"
            )
        return line

    def _below_note(self) -> str:
        first, last = self.rows[0]["accuracy"], self.rows[-1]["accuracy"]
        if len(self.rows) < 2 or last >= first:
            return ""
        return (
            "The derived holder stays less accurate than the first, direct "
            "detection: the cart's rotation variance acts on it through the lever "
            "arm between the two, the influence the seed mentions. "
        )

    def figures(self) -> list[tuple[str, str]]:
        """Return the holder's variance and accuracy per iteration (Figs. 6-7)."""
        from matplotlib.figure import Figure

        from executor.report.figures import svg_of

        ks = [r["k"] for r in self.rows]
        figure = Figure(figsize=(10.0, 3.4))
        accuracy, variance = figure.subplots(1, 2)
        accuracy.plot(ks, [r["accuracy"] for r in self.rows], "b-o", label="analytic")
        accuracy.plot(
            ks, [r["empirical_accuracy"] for r in self.rows], "bx", label="sampled"
        )
        accuracy.set(xlabel="iteration", ylabel="accuracy", title="holder accuracy")
        accuracy.legend(fontsize=8)
        for axis, colour in (("x", "red"), ("y", "blue")):
            sampled = [r[f"var_{axis}"] for r in self.rows]
            low = [
                v - r[f"ci_{axis}"][0] for v, r in zip(sampled, self.rows, strict=True)
            ]
            high = [
                r[f"ci_{axis}"][1] - v for v, r in zip(sampled, self.rows, strict=True)
            ]
            variance.errorbar(
                ks,
                sampled,
                yerr=[low, high],
                fmt="o",
                color=colour,
                capsize=3,
                label=f"{axis}: sampled, χ² CI",
            )
            variance.plot(
                ks,
                [r[f"analytic_var_{axis}"] for r in self.rows],
                "-",
                color=colour,
                label=f"{axis}: analytic",
            )
        variance.set(
            xlabel="iteration", ylabel="variance (m²)", title="holder variance"
        )
        variance.legend(fontsize=8)
        return [("variance: the holder over the iterations", svg_of(figure))]

    def markdown(self) -> str:
        """Render the section: the table of chosen iterations and the verdict."""
        s = self.summary
        shown = set(shown_iterations(len(self.rows)))
        rows = [
            [
                r["k"],
                f"{r['var_x']:.6f} [{r['ci_x'][0]:.6f}, {r['ci_x'][1]:.6f}]",
                f"{r['analytic_var_x']:.6f}",
                f"{r['var_y']:.6f} [{r['ci_y'][0]:.6f}, {r['ci_y'][1]:.6f}]",
                f"{r['analytic_var_y']:.6f}",
                f"{r['accuracy']:.3f}",
                f"{r['empirical_accuracy']:.3f}",
            ]
            for r in self.rows
            if r["k"] in shown
        ]
        pct = round(100 * s["confidence"])
        rising = "rises at every iteration" if self.derived_rising else "does not rise"
        return "\n\n".join(
            [
                f"## {self.title}",
                "The seed claims: the cart is re-detected at every iteration, the "
                "holder only at the first; afterwards the holder is derived through "
                "the relative anchor, which the eye-in-hand camera refines during "
                "each manipulation, so the holder's variance falls and its accuracy "
                "rises, with a remaining influence of the cart's (rotation) "
                f"inaccuracy. Measured over {s['runs']} Monte Carlo runs (seed "
                f"{self.seed}): {self.measured()}. From k = 2 the accuracy {rising} "
                "and the variance approaches the floor set by the cart, "
                f"σ²x {s['floor_var_x']:.6f}, σ²y {s['floor_var_y']:.6f} m². "
                f"{self._below_note()}Detections are Gaussian draws with the "
                "seed's variances (`anchorplan experiment variance` draws them "
                "from the pixel detector's measured detections with its "
                "calibrated variances instead). The first-order analytic "
                f"variance lies within the sampled {pct}% χ² interval in "
                f"{s['within_ci']}/{s['compared']} cases.",
                table(
                    [
                        "k",
                        f"σ²x sampled [{pct}% CI] (m²)",
                        "σ²x analytic",
                        f"σ²y sampled [{pct}% CI] (m²)",
                        "σ²y analytic",
                        f"accuracy P(|e|<{s['epsilon']} m)",
                        "sampled accuracy",
                    ],
                    rows,
                ),
                "All iterations, the plot of Figs. 5-7: `anchorplan experiment "
                "variance [--plot FILE.png]`.",
            ]
        )


def run(settings: Settings, plans: PlanCache) -> VarianceResult:
    """Run the variance simulation with the seed's parameters.

    The report reproduces the seed's simulation (its variances, Gaussian
    detections); ``anchorplan experiment variance`` runs it with the pixel
    detector's calibrated variances and measured detections
    (:func:`worlds.library.detections.measured_detections`).

    Args:
        settings: Only ``settings.seed`` (the random generator's seed) is used.
        plans: Unused (nothing is planned); part of the experiments' signature.

    Returns:
        The summarised simulation.
    """
    config = VarianceConfig()
    summary = summarise(simulate(config, np.random.default_rng(settings.seed)), config)
    return VarianceResult(summary, settings.seed)
