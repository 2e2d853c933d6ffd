"""The electronic nose: an array of metal-oxide-like channels with drift and noise.

Seed 001 (Section 5.2) notes that for the artificial nose "there is no
well-established numerical model of the sensor"; what is simulated here is the usual
qualitative picture of a metal-oxide (MOX) e-nose array, so that the grounding of
smell predicates has to be *learned* from readings rather than written by hand.

What reaches the nose. An odorous object emits a mixture of volatile compound
classes (:data:`COMPOUNDS`, its ``ObjectSpec.odour``); at the nose each compound's
concentration falls linearly with distance, to zero at the nose's reach
(``c = e (1 - d / r)``). Ambient water vapour (a humidity the world draws once per
reset) is added to the water component.

What a channel reports. Channel ``i`` is a sensing film with a broad selectivity
(:data:`SENSITIVITY`, row ``i``): every compound changes its conductance, some much
more than others (cross-sensitivity), and the response is sub-linear, the power law
of MOX films, ``s_i = (1 + Σ_j K_ij c_j)^β_i - 1`` (:data:`EXPONENTS`). The reading
is the conductance relative to a factory-clean baseline,

    z_i(t) = 1 + b_i + ρ_i t + g_i s_i + σ ε_i,   clipped at 0,

with the drift state of this sensor unit (:class:`NoseDrift`, drawn once per reset
from the world's seed): a baseline offset ``b_i``, a slow linear baseline drift
``ρ_i`` per second of world time, and a sensitivity gain ``g_i`` (ageing, poisoning:
log-normal around 1); ``ε_i`` is white noise. All the stochastic parameters live in
one frozen :class:`NoseConfig`; :meth:`NoseConfig.scaled` multiplies them by one
factor.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields, replace

import numpy as np

from worlds.percepts import Percept, Technique, diagonal_cov

#: The volatile compound classes an odour is a mixture of (columns of SENSITIVITY).
COMPOUNDS: tuple[str, ...] = (
    "furans",  # furfural, 2-furfurylthiol: the roasted note of coffee
    "pyrazines",  # roasty, nutty: both coffee and cocoa
    "aldehydes",  # Strecker aldehydes (3-methylbutanal): the malty note of cocoa
    "acids",  # acetic and other organic acids: the sour note of coffee
    "alcohols",  # ethanol and esters: fruity, solvent-like
    "water",  # vapour from a hot drink, and the room's humidity
)

#: What each channel's film responds to most (rows of SENSITIVITY).
CHANNELS: tuple[str, ...] = (
    "broad VOC",  # a general air-quality film: almost everything
    "alcohol",  # solvent-type: alcohols and esters first
    "nitrogen",  # amine-type: N-heterocycles (pyrazines)
    "sulphur",  # thiol-type: furfurylthiol and furans
    "aldehyde",  # oxidising-gas type: aldehydes
    "acid",  # organic acids
    "hydrocarbon",  # methane-type: weak to every odorant here
    "humidity",  # mostly water vapour
)

#: The percept attribute of each channel, in the order of CHANNELS.
ATTRIBUTES: tuple[str, ...] = tuple(f"odour_{i}" for i in range(len(CHANNELS)))

#: K_ij: response of channel i to unit concentration of compound j. Every entry is
#: positive (a MOX film is never blind to a reducing gas) and every channel feels
#: the humidity, so no channel measures one compound.
SENSITIVITY = np.array(
    [
        [0.60, 0.50, 0.60, 0.30, 0.80, 0.15],
        [0.30, 0.20, 0.50, 0.20, 1.20, 0.10],
        [0.20, 1.00, 0.20, 0.10, 0.20, 0.20],
        [0.90, 0.30, 0.20, 0.10, 0.20, 0.10],
        [0.30, 0.20, 1.00, 0.30, 0.30, 0.10],
        [0.20, 0.10, 0.20, 1.00, 0.30, 0.30],
        [0.10, 0.10, 0.10, 0.05, 0.30, 0.05],
        [0.05, 0.05, 0.05, 0.10, 0.10, 1.00],
    ]
)
SENSITIVITY.setflags(write=False)

#: β_i: the power-law exponent of each channel (sub-linear, as MOX films are).
EXPONENTS = np.array([0.60, 0.55, 0.70, 0.65, 0.60, 0.70, 0.50, 0.80])
EXPONENTS.setflags(write=False)


@dataclass(frozen=True, slots=True)
class NoseConfig:
    """The nose's stochastic parameters, in one place.

    Attributes:
        noise_sd: σ of the white noise on each channel, per reading (reading units).
        offset_sd: Deviation of each channel's baseline offset ``b_i`` of a sensor
            unit (drawn at reset).
        gain_sd: Log-normal deviation of each channel's sensitivity gain ``g_i``.
        drift_sd: Deviation of each channel's baseline drift rate ``ρ_i`` (per s).
        humidity: Range of the room's water-vapour concentration (drawn at reset).

    Raises:
        ValueError: On a negative or non-finite deviation or a bad humidity range.
    """

    noise_sd: float = 0.02
    offset_sd: float = 0.05
    gain_sd: float = 0.10
    drift_sd: float = 2e-4
    humidity: tuple[float, float] = (0.1, 0.4)

    def __post_init__(self) -> None:
        for name in ("noise_sd", "offset_sd", "gain_sd", "drift_sd"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"nose {name} must be finite and >= 0, got {value}")
        low, high = self.humidity
        if not (math.isfinite(low) and math.isfinite(high) and 0.0 <= low <= high):
            raise ValueError(f"nose humidity must be 0 <= low <= high: {self.humidity}")

    def scaled(self, factor: float) -> NoseConfig:
        """Return the config with every deviation (not the humidity) times ``factor``.

        >>> NoseConfig().scaled(2.0).noise_sd
        0.04

        Raises:
            ValueError: If ``factor`` is negative or not finite.
        """
        if not (math.isfinite(factor) and factor >= 0.0):
            raise ValueError(f"noise scale must be finite and >= 0, got {factor}")
        deviations = {
            f.name: getattr(self, f.name) * factor
            for f in fields(self)
            if f.name.endswith("_sd")
        }
        return replace(self, **deviations)


@dataclass(frozen=True, slots=True)
class NoseDrift:
    """The state of one sensor unit: what drifts, drawn once per world reset.

    Attributes:
        offset: Baseline offset ``b_i`` per channel.
        rate: Baseline drift ``ρ_i`` per channel (per second of world time).
        gain: Sensitivity gain ``g_i`` per channel (> 0).
        humidity: The room's water-vapour concentration.
    """

    offset: tuple[float, ...]
    rate: tuple[float, ...]
    gain: tuple[float, ...]
    humidity: float

    def __post_init__(self) -> None:
        n = len(CHANNELS)
        if not len(self.offset) == len(self.rate) == len(self.gain) == n:
            raise ValueError(f"a nose drift needs {n} values per term")
        if min(self.gain) <= 0.0 or self.humidity < 0.0:
            raise ValueError("nose gains must be > 0 and the humidity >= 0")


def draw_drift(config: NoseConfig, rng: np.random.Generator) -> NoseDrift:
    """Draw the drift state of a sensor unit.

    >>> d = draw_drift(NoseConfig(offset_sd=0.0, gain_sd=0.0, drift_sd=0.0),
    ...                np.random.default_rng(0))
    >>> d.offset[0], d.gain[0]
    (0.0, 1.0)
    """
    n = len(CHANNELS)
    offset = rng.normal(0.0, 1.0, n) * config.offset_sd
    rate = rng.normal(0.0, 1.0, n) * config.drift_sd
    gain = np.exp(rng.normal(0.0, 1.0, n) * config.gain_sd)  # g = exp(σ_g η)
    humidity = float(rng.uniform(*config.humidity))
    return NoseDrift(
        tuple(offset.tolist()), tuple(rate.tolist()), tuple(gain.tolist()), humidity
    )


def concentrations(
    nose: np.ndarray,
    sources: Sequence[tuple[np.ndarray, Sequence[float] | None]],
    reach: float,
) -> np.ndarray:
    """Return the concentration of each compound at the nose (no humidity).

    Args:
        nose: Where the nose is (world, m).
        sources: ``(position, emission over COMPOUNDS)`` of every object; an
            emission of None does not smell.
        reach: Range of the nose (m, > 0).

    Raises:
        ValueError: On a non-positive range or an emission of the wrong length.

    >>> concentrations(np.zeros(3), [(np.array([0.15, 0, 0]), (1, 0, 0, 0, 0, 2))],
    ...                0.3).tolist()
    [0.5, 0.0, 0.0, 0.0, 0.0, 1.0]
    """
    if not reach > 0.0 or not math.isfinite(reach):
        raise ValueError(f"the nose's reach must be > 0, got {reach}")
    total = np.zeros(len(COMPOUNDS))
    for position, emission in sources:
        if emission is None:
            continue
        if len(emission) != len(COMPOUNDS):
            raise ValueError(
                f"an emission has {len(COMPOUNDS)} compounds {COMPOUNDS}, "
                f"got {len(emission)}"
            )
        d = float(np.linalg.norm(np.asarray(position, dtype=float) - nose))
        if d < reach:
            # c = e (1 - d / r)
            total += np.asarray(emission, dtype=float) * (1.0 - d / reach)
    return total


def response(c: np.ndarray) -> np.ndarray:
    """Return each channel's noiseless, drift-free response to concentrations ``c``.

    ``s_i = (1 + Σ_j K_ij c_j)^β_i - 1``; zero in pure air.

    >>> response(np.zeros(6)).tolist() == [0.0] * 8
    True
    """
    return (1.0 + SENSITIVITY @ np.asarray(c, dtype=float)) ** EXPONENTS - 1.0


def odour_reading(
    c: np.ndarray,
    drift: NoseDrift,
    time: float,
    config: NoseConfig,
    rng: np.random.Generator,
) -> np.ndarray:
    """Return one reading of every channel, ``z = 1 + b + ρ t + g s + σ ε``, >= 0.

    Args:
        c: Concentration of each compound at the nose (:func:`concentrations`),
            without the room's humidity (added here).
        drift: The sensor unit's drift state.
        time: World time of the reading (s).
        config: The noise parameters (``noise_sd`` is used here).
        rng: Source of the white noise.

    Returns:
        One value per channel of :data:`CHANNELS`.

    >>> still = NoseDrift((0.0,) * 8, (0.0,) * 8, (1.0,) * 8, 0.0)
    >>> z = odour_reading(np.zeros(6), still, 0.0, NoseConfig(noise_sd=0.0),
    ...                   np.random.default_rng(0))
    >>> z.tolist() == [1.0] * 8
    True
    """
    air = np.asarray(c, dtype=float).copy()
    air[COMPOUNDS.index("water")] += drift.humidity
    baseline = 1.0 + np.asarray(drift.offset) + np.asarray(drift.rate) * time
    s = response(air)
    noise = rng.normal(0.0, 1.0, len(CHANNELS)) * config.noise_sd
    return np.clip(baseline + np.asarray(drift.gain) * s + noise, 0.0, None)


def nose_percept(
    percept_id: int,
    timestamp: float,
    reading: np.ndarray,
    offset: tuple[float, float, float],
    nose_range: float,
) -> Percept:
    """Return one reading as a percept: the channels as attributes ``odour_0..7``.

    Its position is the nose's, in the robot frame; the smell comes from somewhere
    within ``nose_range``, so the covariance is that of a uniform ball of that
    radius (per axis ``r² / 5``).
    """
    ball_var = nose_range**2 / 5.0
    return Percept(
        percept_id=percept_id,
        sensor="nose",
        timestamp=timestamp,
        technique=Technique.OLFACTION,
        category="odour",
        attributes=dict(zip(ATTRIBUTES, map(float, reading), strict=True)),
        position=tuple(float(c) for c in offset),
        position_cov=diagonal_cov((ball_var, ball_var, ball_var)),
    )
