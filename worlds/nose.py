"""The electronic nose: an odour vector from the objects near it, with noise."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

#: Channels of the nose when nothing in the scene smells.
DEFAULT_CHANNELS = 4


def odour_reading(
    nose: np.ndarray,
    sources: Sequence[tuple[np.ndarray, Sequence[float] | None]],
    reach: float,
    sd: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Return one noisy reading of the odour channels.

    Each source within ``reach`` adds its odour vector scaled by a concentration
    that falls off linearly to zero at ``reach``; Gaussian noise is added per
    channel and readings are clipped at zero (a sensor reports no negative
    concentration).

    Args:
        nose: Where the nose is (world, m).
        sources: ``(position, odour vector)`` of every smelling object.
        reach: Range of the nose (m, > 0).
        sd: Noise standard deviation per channel (>= 0).
        rng: Source of the noise.

    Returns:
        The reading, one value per channel.

    Raises:
        ValueError: On a non-positive range, a negative deviation, or sources
            with different channel counts.

    >>> z = odour_reading(np.zeros(3), [(np.array([0.15, 0.0, 0.0]), (1.0, 0.0))],
    ...                   0.3, 0.0, np.random.default_rng(0))
    >>> z.tolist()
    [0.5, 0.0]
    """
    if not reach > 0.0 or not math.isfinite(reach):
        raise ValueError(f"the nose's reach must be > 0, got {reach}")
    if not sd >= 0.0:
        raise ValueError(f"the nose's noise must be >= 0, got {sd}")
    vectors = [np.asarray(v, dtype=float) for _, v in sources if v is not None]
    channels = {len(v) for v in vectors} or {DEFAULT_CHANNELS}
    if len(channels) != 1:
        raise ValueError(f"odour vectors differ in length: {sorted(channels)}")
    reading = np.zeros(channels.pop())
    for position, vector in sources:
        if vector is None:
            continue
        d = float(np.linalg.norm(np.asarray(position) - nose))
        if d < reach:
            reading += np.asarray(vector) * (1.0 - d / reach)  # c = 1 - d / r
    noise = rng.normal(0.0, 1.0, reading.size) * sd  # z = c + σ ε
    return np.clip(reading + noise, 0.0, None)
