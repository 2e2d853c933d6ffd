"""Detection noise per technique, with the seed paper's variances where given."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from worlds.percepts import Technique


@dataclass(frozen=True, slots=True)
class NoiseModel:
    """Gaussian measurement noise of one detection technique.

    Attributes:
        position_var: Variances of x, y, z in the robot frame (m²).
        yaw_var: Variance of the measured heading (deg²).
        hue_sd: Standard deviation of the hue (degrees).
        sv_sd: Standard deviation of saturation and value (in [0, 1] units).
        size_rel_sd: Relative standard deviation of measured lengths.

    Raises:
        ValueError: If a variance or deviation is negative or not finite.
    """

    position_var: tuple[float, float, float]
    yaw_var: float
    hue_sd: float
    sv_sd: float
    size_rel_sd: float

    def __post_init__(self) -> None:
        values = (*self.position_var, self.yaw_var, self.hue_sd, self.sv_sd)
        if len(self.position_var) != 3:
            raise ValueError("position_var needs three variances (x, y, z)")
        for value in (*values, self.size_rel_sd):
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"noise must be finite and >= 0, got {value}")


#: Default noise per technique. Marker: the book cart's σ² (seed 000, Sec. III, O1);
#: colour segmentation: the book holder's σ² (O2); z takes the larger planar variance.
#: Stereo has no figure in the seeds: four times the colour-segmentation variance.
NOISE: dict[Technique, NoiseModel] = {
    Technique.MARKER: NoiseModel((0.000225, 0.0004, 0.0004), 5.0, 1.0, 0.01, 0.01),
    Technique.COLOUR_SEGMENTATION: NoiseModel(
        (0.001, 0.0008, 0.001), 5.0, 3.0, 0.03, 0.05
    ),
    Technique.STEREO: NoiseModel((0.004, 0.0032, 0.004), 10.0, 3.0, 0.03, 0.08),
    Technique.OLFACTION: NoiseModel((0.0, 0.0, 0.0), 0.0, 0.0, 0.02, 0.0),
}

#: The eye-in-hand camera's fine approach (seed 000, Sec. II-B: it compensates the
#: acquisition error); 2 mm standard deviation, well inside the 1 cm grasp tolerance.
HAND_CAMERA_NOISE = NoiseModel((4e-6, 4e-6, 4e-6), 1.0, 1.0, 0.01, 0.01)


def scaled_noise(model: NoiseModel, k: float) -> NoiseModel:
    """Return the model with every standard deviation times ``k`` (variances k²).

    >>> scaled_noise(NOISE[Technique.STEREO], 2.0).position_var
    (0.016, 0.0128, 0.016)
    >>> scaled_noise(NOISE[Technique.STEREO], 1.0) is NOISE[Technique.STEREO]
    True

    Raises:
        ValueError: If ``k`` is negative or not finite.
    """
    if not math.isfinite(k) or k < 0.0:
        raise ValueError(f"a noise scale must be finite and >= 0, got {k}")
    if k == 1.0:
        return model
    k2 = k * k  # σ' = k σ, so σ'² = k² σ²
    return NoiseModel(
        tuple(v * k2 for v in model.position_var),  # type: ignore[arg-type]
        model.yaw_var * k2,
        model.hue_sd * k,
        model.sv_sd * k,
        model.size_rel_sd * k,
    )


def perturb_position(
    position: np.ndarray, model: NoiseModel, rng: np.random.Generator
) -> np.ndarray:
    """Add zero-mean Gaussian noise with the model's variances to a 3D position.

    >>> m = NoiseModel((0.0, 0.0, 0.0), 0.0, 0.0, 0.0, 0.0)
    >>> perturb_position(np.ones(3), m, np.random.default_rng(0)).tolist()
    [1.0, 1.0, 1.0]
    """
    sd = np.sqrt(np.asarray(model.position_var))  # σ = √σ²
    return position + rng.normal(0.0, 1.0, 3) * sd  # z = x + σ ε, ε ~ N(0, 1)


def perturb_attributes(
    attributes: dict[str, float], model: NoiseModel, rng: np.random.Generator
) -> dict[str, float]:
    """Return camera attributes with the model's noise on colour, size and yaw.

    Hue wraps around 360°; saturation, value and the visible fraction stay in
    [0, 1]; lengths stay positive.
    """
    out = dict(attributes)
    e = rng.normal(0.0, 1.0, 6).tolist()  # floats: scalar maths, no array calls
    out["hue"] = (attributes["hue"] + model.hue_sd * e[0]) % 360.0
    saturation = attributes["saturation"] + model.sv_sd * e[1]
    out["saturation"] = min(1.0, max(0.0, saturation))
    out["value"] = min(1.0, max(0.0, attributes["value"] + model.sv_sd * e[2]))
    for i, key in enumerate(("width", "height")):
        out[key] = attributes[key] * max(1e-3, 1.0 + model.size_rel_sd * e[3 + i])
    out["size"] = max(out["width"], out["height"])
    out["yaw"] = (attributes["yaw"] + math.sqrt(model.yaw_var) * e[5]) % 180.0
    return out
