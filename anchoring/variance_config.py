"""The parameters of the variance simulation (:mod:`anchoring.variance`).

Apart from the simulation, so that reading them loads NumPy only: the command
line shows their defaults and checks its flags before SciPy is imported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class VarianceConfig:
    """Parameters of the simulation, in the paper's units (m, m, degrees).

    Attributes:
        cart_mean: ``μ_O1`` ``[x, y, theta°]``.
        cart_var: ``σ²_O1`` ``[m², m², deg²]``.
        holder_mean: ``μ_O2``.
        holder_var: ``σ²_O2``.
        eye_in_hand_var: Variances ``R`` of the eye-in-hand relative-pose observation.
        runs: Monte Carlo runs (at least 2 for a sample variance).
        iterations: Iterations per run.
        confidence: Level of the χ² confidence intervals.
        epsilon: ``ε`` of Eq. 1 for the holder's x and y, metres.
    """

    cart_mean: tuple[float, float, float] = (0.6, -0.8, 90.0)
    cart_var: tuple[float, float, float] = (0.000225, 0.0004, 5.0)
    holder_mean: tuple[float, float, float] = (1.6, -0.2, 5.0)
    holder_var: tuple[float, float, float] = (0.001, 0.0008, 5.0)
    eye_in_hand_var: tuple[float, float, float] = (4e-4, 4e-4, 4.0)
    runs: int = 1000
    iterations: int = 10
    confidence: float = 0.95
    epsilon: float = 0.05

    def __post_init__(self) -> None:
        for name in ("cart_mean", "cart_var", "holder_mean", "holder_var"):
            values = getattr(self, name)
            if len(values) != 3 or not np.all(np.isfinite(values)):
                raise ValueError(f"{name} needs 3 finite values, got {values}")
        for name in ("cart_var", "holder_var", "eye_in_hand_var"):
            if len(getattr(self, name)) != 3 or min(getattr(self, name)) <= 0:
                raise ValueError(f"{name} needs 3 positive variances")
        if self.runs < 2:
            raise ValueError(f"runs must be at least 2, got {self.runs}")
        if self.iterations < 1:
            raise ValueError(f"iterations must be at least 1, got {self.iterations}")
        if not 0.0 < self.confidence < 1.0:
            raise ValueError(f"confidence must be in (0, 1), got {self.confidence}")
        if not self.epsilon > 0:
            raise ValueError(f"epsilon must be positive, got {self.epsilon}")
