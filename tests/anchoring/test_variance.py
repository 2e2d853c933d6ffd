"""The paper's variance simulation: analytic vs sampled, the floor, and the CLI."""

from __future__ import annotations

import argparse
import doctest
import json
from pathlib import Path

import numpy as np
import pytest

from anchoring import variance
from anchoring.variance import VarianceConfig, chi2_interval, variance_experiment
from executor.commands import experiment
from executor.errors import CliError

KEYS = {"k", "var_x", "var_y", "ci_x", "ci_y", "analytic_var_x", "analytic_var_y"}


@pytest.fixture(scope="module")
def paper() -> dict:
    return variance_experiment(VarianceConfig(runs=1000, iterations=10), seed=0)


def test_doctests_pass() -> None:
    result = doctest.testmod(variance)
    assert result.attempted > 0
    assert result.failed == 0


def test_table_has_the_documented_shape(paper: dict) -> None:
    rows = paper["iterations"]
    assert [r["k"] for r in rows] == list(range(1, 11))
    for row in rows:
        assert KEYS <= set(row)
        assert row["ci_x"][0] < row["var_x"] < row["ci_x"][1]
        assert row["ci_y"][0] < row["var_y"] < row["ci_y"][1]
    json.dumps(paper)  # serialisable as it is


def test_analytic_and_sampled_agree_within_chi2_bounds() -> None:
    """All 20 comparisons at a Bonferroni-corrected level (family-wise 2%)."""
    config = VarianceConfig(runs=1000, iterations=10, confidence=0.999)
    result = variance_experiment(config, seed=1)
    assert result["within_ci"] == result["compared"] == 20


def test_first_iteration_is_the_direct_detection(paper: dict) -> None:
    first = paper["iterations"][0]
    assert first["analytic_var_x"] == pytest.approx(0.001)
    assert first["analytic_var_y"] == pytest.approx(0.0008)


def test_variance_falls_towards_the_lever_arm_floor(paper: dict) -> None:
    rows = paper["iterations"][1:]  # derived through ρ from iteration 2 on
    for axis in ("x", "y"):
        analytic = [r[f"analytic_var_{axis}"] for r in rows]
        floor = paper[f"floor_var_{axis}"]
        assert all(a > b for a, b in zip(analytic, analytic[1:], strict=False))
        assert all(a > floor for a in analytic)
        assert analytic[-1] - floor < 0.25 * (analytic[0] - floor)
        assert rows[-1][f"var_{axis}"] < rows[0][f"var_{axis}"]
    accuracy = [r["accuracy"] for r in rows]
    assert accuracy == sorted(accuracy)


def test_floor_is_cart_variance_plus_rotation_times_lever_arm(paper: dict) -> None:
    s_theta = 5 * np.radians(1.0) ** 2
    dx, dy = 1.6 - 0.6, -0.2 - (-0.8)
    assert paper["floor_var_x"] == pytest.approx(0.000225 + dy**2 * s_theta)
    assert paper["floor_var_y"] == pytest.approx(0.0004 + dx**2 * s_theta)


def test_runs_are_reproducible_from_the_seed() -> None:
    config = VarianceConfig(runs=50, iterations=3)
    assert variance_experiment(config, 4) == variance_experiment(config, 4)
    assert variance_experiment(config, 4) != variance_experiment(config, 5)


def test_chi2_interval_covers_the_truth_at_its_level() -> None:
    rng = np.random.default_rng(2)
    samples = rng.normal(0.0, 2.0, size=(2000, 50))
    lo, hi = chi2_interval(samples.var(axis=1, ddof=1), 50, 0.9)
    coverage = np.mean((lo <= 4.0) & (4.0 <= hi))
    assert coverage == pytest.approx(0.9, abs=0.025)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"runs": 1}, "runs"),
        ({"iterations": 0}, "iterations"),
        ({"confidence": 1.0}, "confidence"),
        ({"epsilon": 0.0}, "epsilon"),
        ({"cart_var": (0.1, 0.0, 5.0)}, "positive"),
        ({"eye_in_hand_var": (1e-4, 1e-4)}, "positive"),
        ({"holder_mean": (1.0, float("nan"), 0.0)}, "finite"),
    ],
)
def test_config_checks_fire(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        VarianceConfig(**kwargs)


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    experiment.add_arguments(parser)
    return parser.parse_args(list(argv))


def test_cli_prints_json(capsys: pytest.CaptureFixture[str]) -> None:
    args = parse("variance", "--runs", "200", "--iterations", "4", "--seed", "3")
    args.json = True
    assert experiment.run(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["iterations"]) == 4 and out["seed"] == 3


def test_cli_prints_a_table_and_writes_the_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    figure = tmp_path / "variance.png"
    args = parse("variance", "--runs", "100", "--iterations", "3")
    args.covariances = "seed"
    args.plot = str(figure)
    assert experiment.run(args) == 0
    table = capsys.readouterr().out
    assert "floor" in table and len(table.splitlines()) == 7
    assert "the seed's variances" in table
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_bad_input_exits_2(capsys) -> None:
    with pytest.raises(SystemExit) as info:
        parse("variance", "--runs", "1")
    assert info.value.code == 2
    assert "argument --runs: must be in 2..100000, got 1" in capsys.readouterr().err


def test_cli_refuses_a_plot_in_a_missing_directory(tmp_path: Path) -> None:
    args = parse("variance", "--runs", "10", "--iterations", "2")
    args.plot = str(tmp_path / "missing" / "variance.png")
    with pytest.raises(CliError, match="no directory") as info:
        experiment.run(args)
    assert info.value.exit_code == 2


def test_measured_errors_that_match_the_variances_pass_the_chi2_check() -> None:
    from anchoring.variance import DetectionErrors

    config = VarianceConfig(runs=1000, iterations=5)
    rng = np.random.default_rng(5)
    scale = np.radians(1.0)

    def measured(var: tuple[float, float, float]) -> np.ndarray:
        sd = np.sqrt([var[0], var[1], var[2] * scale**2])
        return rng.normal(0.0, 1.0, (20000, 3)) * sd

    errors = DetectionErrors(measured(config.cart_var), measured(config.holder_var))
    result = variance.summarise(
        variance.simulate(config, np.random.default_rng(1), errors), config
    )
    assert result["within_ci"] >= 0.8 * result["compared"]
    # Errors twice as large as the stated variances fail it.
    wide = DetectionErrors(2.0 * errors.cart, 2.0 * errors.holder)
    result = variance.summarise(
        variance.simulate(config, np.random.default_rng(1), wide), config
    )
    assert result["within_ci"] <= 0.2 * result["compared"]


def test_detection_errors_check_their_shape() -> None:
    from anchoring.variance import DetectionErrors

    with pytest.raises(ValueError, match="m×3"):
        DetectionErrors(np.zeros((5, 2)), np.zeros((5, 3)))
