"""The variance simulation of the relative-anchors paper (Section III, Figs. 5-7).

Book cart ``O1`` and book holder ``O2`` are planar poses ``[x, y, theta]``. Degrees are
used only in :class:`VarianceConfig` (the paper's units); everything inside is radians.

The model, vectorised over Monte Carlo runs:

* iteration 1: the robot detects both objects, ``c₁ ~ N(μ₁, Σ₁)``, ``h₁ ~ N(μ₂, Σ₂)``,
  and creates the relative anchor ``ρ = ⊖c₁ ⊕ h₁`` with
  ``P_ρ = J_c Σ₁ J_cᵀ + J_h Σ₂ J_hᵀ``;
* every iteration ``k``: the cart is detected anew, ``c_k ~ N(μ₁, Σ₁)``; for ``k ≥ 2``
  the holder is derived, ``h_k = c_k ⊕ ρ``, with
  ``Σ_h = J_c Σ₁ J_cᵀ + J_ρ P_ρ J_ρᵀ``;
* during the manipulation of iteration ``k`` (placing the book on the holder) the
  eye-in-hand camera observes the holder relative to the cart,
  ``z_k = γρ_true ⊞ v``, ``v ~ N(0, R)``, fused into ``ρ`` by a Kalman update, so
  ``P_ρ`` shrinks with use. ``R`` is the *eye-in-hand noise model*: independent
  zero-mean Gaussian noise on the relative pose, independent of the stereo
  detections, by default ``σ = 1 cm`` per axis and ``σ_θ = 1°`` (a hand camera a few
  decimetres from the holder, about three times better than stereo from the base).

As ``P_ρ → 0`` the holder's variance falls towards the floor ``J_c Σ₁ J_cᵀ``: the
cart's own variance plus its rotation variance times the lever arm
(``σ²_x + Δy² σ²_θ``, ``σ²_y + Δx² σ²_θ`` for the holder at ``Δ`` from the cart).
The analytic variances are the same first-order propagation evaluated at the true
means; the sampled ones come with χ² confidence intervals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

from anchoring.accuracy import region_accuracy
from anchoring.poses import propagate, se2_compose, se2_difference, se2_relative
from anchoring.relations.relation import fuse_relation
from anchoring.variance_config import VarianceConfig


def _to_radians(values: tuple[float, float, float]) -> np.ndarray:
    """Convert ``[m, m, deg]`` to ``[m, m, rad]``."""
    return np.array([values[0], values[1], np.radians(values[2])])


def _var_to_radians(values: tuple[float, float, float]) -> np.ndarray:
    """Convert variances ``[m², m², deg²]`` to ``[m², m², rad²]``."""
    return np.array([values[0], values[1], values[2] * np.radians(1.0) ** 2])


@dataclass(frozen=True, slots=True, eq=False)
class VarianceRun:
    """Raw output of the simulation (radians).

    Attributes:
        cart: Detected cart poses, ``(iterations, runs, 3)``.
        holder: Holder poses (detected at k = 1, derived after), same shape.
        analytic: First-order covariance of the holder per iteration, ``(K, 3, 3)``.
        floor: The holder covariance with a perfect relation, ``J_c Σ₁ J_cᵀ``.
        truth: True holder pose.
    """

    cart: np.ndarray
    holder: np.ndarray
    analytic: np.ndarray
    floor: np.ndarray
    truth: np.ndarray


@dataclass(frozen=True, slots=True, eq=False)
class DetectionErrors:
    """Measured detection errors to draw the detections from, instead of Gaussians.

    Attributes:
        cart: Errors of detected cart poses ``[x, y, theta]`` (m, m, rad), m×3.
        holder: Errors of detected holder poses, the same.

    Raises:
        ValueError: If either is not an m×3 finite array with m >= 2.
    """

    cart: np.ndarray
    holder: np.ndarray

    def __post_init__(self) -> None:
        for name in ("cart", "holder"):
            errors = np.asarray(getattr(self, name), dtype=float)
            if errors.ndim != 2 or errors.shape[1] != 3 or len(errors) < 2:
                raise ValueError(f"{name} errors must be an m×3 array, m >= 2")
            if not np.all(np.isfinite(errors)):
                raise ValueError(f"{name} errors must be finite")
            object.__setattr__(self, name, errors)


def _detect(
    mean: np.ndarray,
    cov: np.ndarray,
    errors: np.ndarray | None,
    n: int,
    rng: np.random.Generator,
) -> np.ndarray:
    """Draw n detections: ``μ + e``, ``e ~ N(0, Σ)`` or resampled measured errors."""
    if errors is None:
        return rng.multivariate_normal(mean, cov, size=n)
    return mean + errors[rng.integers(len(errors), size=n)]


def simulate(
    config: VarianceConfig,
    rng: np.random.Generator,
    errors: DetectionErrors | None = None,
) -> VarianceRun:
    """Run the Monte Carlo simulation, vectorised over runs.

    Args:
        config: The parameters.
        rng: The random generator (the only source of randomness).
        errors: Measured detection errors: each detection is the mean plus one
            of them drawn with replacement, while the analytic variances still
            come from ``config`` (the calibrated covariances). The χ² agreement
            then tests the calibration against the detector. None: Gaussian
            detections with the variances of ``config``.

    Returns:
        The sampled poses and the analytic covariances.
    """
    n, k_max = config.runs, config.iterations
    mu1, mu2 = _to_radians(config.cart_mean), _to_radians(config.holder_mean)
    s1 = np.diag(_var_to_radians(config.cart_var))
    s2 = np.diag(_var_to_radians(config.holder_var))
    noise = np.diag(_var_to_radians(config.eye_in_hand_var))
    true_rel, jc_true, jh_true = se2_relative(mu1, mu2)
    cart = np.empty((k_max, n, 3))
    holder = np.empty((k_max, n, 3))
    analytic = np.empty((k_max, 3, 3))
    # Iteration 1: both detected; ρ = ⊖c₁ ⊕ h₁, P_ρ = J_c Σ₁ J_cᵀ + J_h Σ₂ J_hᵀ.
    cart_errors = None if errors is None else errors.cart
    cart[0] = _detect(mu1, s1, cart_errors, n, rng)
    holder[0] = _detect(mu2, s2, None if errors is None else errors.holder, n, rng)
    rho, jc, jh = se2_relative(cart[0], holder[0])
    p_rho = propagate([jc, jh], [s1, s2])
    p_rho_true = jc_true @ s1 @ jc_true.T + jh_true @ s2 @ jh_true.T
    analytic[0] = s2
    _, ja_true, jr_true = se2_compose(mu1, true_rel)
    floor = ja_true @ s1 @ ja_true.T  # Σ_floor = J_c Σ₁ J_cᵀ
    for k in range(k_max):
        if k > 0:
            cart[k] = _detect(mu1, s1, cart_errors, n, rng)
            holder[k] = se2_compose(cart[k], rho)[0]  # h_k = c_k ⊕ ρ
            analytic[k] = floor + jr_true @ p_rho_true @ jr_true.T  # + J_ρ P_ρ J_ρᵀ
        # Manipulation: the eye-in-hand camera observes z = γρ ⊞ v, fused into ρ.
        z = true_rel + rng.multivariate_normal(np.zeros(3), noise, size=n)
        rho, p_rho, _ = fuse_relation(rho, p_rho, z, noise)
        _, p_rho_true, _ = fuse_relation(true_rel, p_rho_true, true_rel, noise)
    return VarianceRun(cart, holder, analytic, floor, mu2)


def chi2_interval(
    sample_var: np.ndarray, n: int, confidence: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return the χ² confidence interval of a Gaussian variance from a sample variance.

    Args:
        sample_var: Unbiased sample variance(s) ``s²``.
        n: Number of samples.
        confidence: The interval's level.

    Returns:
        ``(lo, hi) = ((n−1) s² / χ²_{1−α/2}, (n−1) s² / χ²_{α/2})``.

    >>> lo, hi = chi2_interval(np.array(1.0), 1000, 0.95)
    >>> round(float(lo), 3), round(float(hi), 3)
    (0.918, 1.094)
    """
    alpha = 1.0 - confidence
    dof = n - 1
    lo = dof * sample_var / chi2.ppf(1.0 - alpha / 2.0, dof)
    hi = dof * sample_var / chi2.ppf(alpha / 2.0, dof)
    return lo, hi


def summarise(run: VarianceRun, config: VarianceConfig) -> dict:
    """Tabulate sampled vs analytic variances of the holder per iteration.

    Args:
        run: The simulation output.
        config: Its parameters (runs, confidence, ε).

    Returns:
        ``{"iterations": [{"k", "var_x", "var_y", "ci_x", "ci_y", "analytic_var_x",
        "analytic_var_y", "accuracy", "empirical_accuracy"}, ...], ...}`` plus the
        floor, the settings and how many analytic values lie within their intervals.
    """
    n = config.runs
    err = se2_difference(np.broadcast_to(run.truth, run.holder.shape), run.holder)
    sample_var = err[..., :2].var(axis=1, ddof=1)  # s² per iteration, x and y
    lo, hi = chi2_interval(sample_var, n, config.confidence)
    eps = np.array([config.epsilon, config.epsilon])
    rows, within = [], 0
    for k in range(config.iterations):
        analytic = np.diag(run.analytic[k])[:2]
        inside = (lo[k] <= analytic) & (analytic <= hi[k])
        within += int(inside.sum())
        hits = np.all(np.abs(err[k, :, :2]) < eps, axis=1)
        rows.append(
            {
                "k": k + 1,
                "var_x": float(sample_var[k, 0]),
                "var_y": float(sample_var[k, 1]),
                "ci_x": [float(lo[k, 0]), float(hi[k, 0])],
                "ci_y": [float(lo[k, 1]), float(hi[k, 1])],
                "analytic_var_x": float(analytic[0]),
                "analytic_var_y": float(analytic[1]),
                "accuracy": region_accuracy(run.analytic[k][:2, :2], eps),
                "empirical_accuracy": float(hits.mean()),
            }
        )
    return {
        "iterations": rows,
        "floor_var_x": float(run.floor[0, 0]),
        "floor_var_y": float(run.floor[1, 1]),
        "runs": n,
        "confidence": config.confidence,
        "epsilon": config.epsilon,
        "within_ci": within,
        "compared": 2 * config.iterations,
    }


def variance_experiment(config: VarianceConfig | None = None, seed: int = 0) -> dict:
    """Run the paper's variance simulation and return its table as a dict.

    Args:
        config: The parameters (the paper's by default).
        seed: Seed of the random generator.

    Returns:
        The summary of :func:`summarise`, with ``"seed"`` added.
    """
    config = config or VarianceConfig()
    result = summarise(simulate(config, np.random.default_rng(seed)), config)
    result["seed"] = seed
    return result
