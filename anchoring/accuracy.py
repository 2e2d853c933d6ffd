"""The accuracy of an anchor, Eq. 1 of the relative-anchors paper: ``P(|O − μ| < ε)``.

The position of an object is ``O ~ N(μ, Σ)``, so the error ``O − μ ~ N(0, Σ)``. Two
readings of Eq. 1 are offered, and :class:`AccuracyRequirement` names which one it uses:

* ``"axes"``: per axis ``α_i = P(|e_i| < ε_i) = erf(ε_i / (σ_i √2))``; the anchor's
  accuracy is the smallest of them (the binding axis). Cheap and closed form.
* ``"region"`` (default): the mass of the ε-box, ``P(|e_i| < ε_i for all i)``
  under the full correlated Gaussian. This is what grasping needs (every coordinate
  within tolerance at once) and is never larger than the ``"axes"`` value.

Axes whose ``ε`` is ``inf`` do not matter and are marginalised out (a Gaussian's
marginal is its covariance sub-block). Angles are in radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import erf
from scipy.stats import multivariate_normal

MODES = ("region", "axes")


def axis_accuracy(cov: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """Return ``P(|e_i| < ε_i)`` for every axis of ``e ~ N(0, Σ)``.

    Args:
        cov: Covariance(s) ``(..., d, d)``.
        eps: Tolerances ``(d,)``, positive; ``inf`` gives probability 1.

    Returns:
        Per-axis probabilities ``(..., d)`` in ``[0, 1]``.

    >>> np.round(axis_accuracy(np.diag([1.0, 4.0]), np.array([1.96, 1.96])), 3)
    array([0.95 , 0.673])
    """
    sigma = np.sqrt(np.diagonal(np.asarray(cov, dtype=float), axis1=-2, axis2=-1))
    eps = np.asarray(eps, dtype=float)
    return erf(eps / (sigma * np.sqrt(2.0)))  # α_i = erf(ε_i / (σ_i √2))


def region_accuracy(cov: np.ndarray, eps: np.ndarray, seed: int = 0) -> float:
    """Return the mass of the ε-box, ``P(|e_i| < ε_i for all i)``, for ``e ~ N(0, Σ)``.

    Uncorrelated covariances use the exact product of the per-axis values; correlated
    ones use scipy's Genz quasi-Monte Carlo integration (absolute error ~1e-5), seeded
    so that the result is reproducible.

    Args:
        cov: Covariance ``(d, d)``.
        eps: Tolerances ``(d,)``, positive; ``inf`` marginalises that axis out.
        seed: Seed of the integration's randomised lattice.

    Returns:
        The probability in ``[0, 1]``.

    >>> round(region_accuracy(np.diag([1.0, 1.0]), np.array([1.96, np.inf])), 3)
    0.95
    """
    cov = np.asarray(cov, dtype=float)
    eps = np.asarray(eps, dtype=float)
    keep = np.isfinite(eps)
    if not keep.any():
        return 1.0
    sub = cov[np.ix_(keep, keep)]  # the marginal of the axes that matter
    lim = eps[keep]
    off_diagonal = sub - np.diag(np.diag(sub))
    if not np.any(off_diagonal):
        return float(np.prod(axis_accuracy(sub, lim)))  # independent axes: Π α_i
    mass = multivariate_normal.cdf(
        lim,
        mean=np.zeros(lim.size),
        cov=sub,
        lower_limit=-lim,
        rng=np.random.default_rng(seed),
    )
    return float(np.clip(mass, 0.0, 1.0))


@dataclass(frozen=True, slots=True)
class AccuracyRequirement:
    """The tolerance ``ε`` and the required level of Eq. 1 for a task.

    Attributes:
        epsilon: One positive tolerance per pose axis (``[x, y, theta]`` in metres and
            radians for SE(2)); ``inf`` for axes the task does not care about.
        level: The probability the accuracy must reach, in ``(0, 1)``.
        mode: ``"region"`` (joint ε-box mass) or ``"axes"`` (weakest axis).
    """

    epsilon: tuple[float, ...]
    level: float = 0.95
    mode: str = "region"

    def __post_init__(self) -> None:
        eps = tuple(float(e) for e in self.epsilon)
        if not eps:
            raise ValueError("epsilon needs at least one axis")
        if any(not (e > 0.0) for e in eps):
            raise ValueError(f"every epsilon must be positive (inf allowed), got {eps}")
        if not 0.0 < self.level < 1.0:
            raise ValueError(f"level must be in (0, 1), got {self.level}")
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
        object.__setattr__(self, "epsilon", eps)

    def accuracy(self, cov: np.ndarray) -> float:
        """Return the accuracy ``α_acc`` of an estimate with covariance ``cov``.

        Args:
            cov: Covariance ``(d, d)`` with ``d == len(epsilon)``.

        Returns:
            ``α_acc`` in ``[0, 1]``.

        Raises:
            ValueError: If the covariance does not have one axis per ``epsilon``.
        """
        cov = np.asarray(cov, dtype=float)
        if cov.shape != (len(self.epsilon),) * 2:
            raise ValueError(
                f"covariance shape {cov.shape} does not match the "
                f"{len(self.epsilon)} tolerances of the requirement"
            )
        eps = np.asarray(self.epsilon)
        if self.mode == "axes":
            return float(axis_accuracy(cov, eps).min())
        return region_accuracy(cov, eps)

    def met_by(self, cov: np.ndarray) -> bool:
        """Return whether an estimate with covariance ``cov`` is accurate enough."""
        return self.accuracy(cov) >= self.level
