"""The robustness knobs of every world: noise scale and detector fault rates.

One frozen :class:`SensorFaults` value is taken by every world factory
(``make_world(name, faults=SensorFaults(...))``). Its defaults change nothing: a
world made with them draws the same random numbers and emits the same percepts
as one made without, so the seed experiments keep their published settings.

* ``noise_scale`` K multiplies every sensor's standard deviation: the head and
  hand cameras' attribute and position noise (variances by K², and the percept's
  reported covariance with them), the odometry, the user's push, and the nose.
* ``miss`` P: each visible object yields no percept with probability P, per image.
* ``detection_failure`` P: a whole head-camera acquisition returns nothing.
* ``false_positives`` R: a Poisson(R) number of spurious percepts per image, of the
  requested class, with the colour and size of an object of that class.
* ``confusion``, ``merge``, ``split``: per image, an object of another class fires
  the requested detector; two adjacent look-alikes merge into one region; an
  object is split in two by an occluding strip (see :mod:`worlds.detector_faults`).

Misses, false positives and the segmentation faults act on the head camera; the
hand camera's fine approach takes the noise scale only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from worlds.camera import CameraConfig
from worlds.noise import NoiseModel, scaled_noise
from worlds.robot import MotionNoise, RobotConfig

#: The knobs that are probabilities in [0, 1] (detection failure: [0, 1)).
_PROBABILITIES = ("miss", "confusion", "merge", "split")


@dataclass(frozen=True, slots=True)
class SensorFaults:
    """Noise scale and fault rates of a world's sensors (all off by default).

    Attributes:
        noise_scale: K, the factor on every sensor's standard deviation (>= 0).
        miss: Probability that a visible object yields no percept, per image.
        detection_failure: Probability that a head-camera acquisition fails.
        false_positives: Mean number of spurious percepts per image (Poisson).
        confusion: Probability, per object of another class and image, that it
            fires the requested detector.
        merge: Probability, per pair of adjacent look-alikes and image, that
            they are segmented as one region.
        split: Probability, per object and image, that an occluder splits its
            region in two.

    Raises:
        ValueError: On a rate out of range or a non-finite value, naming it.

    >>> SensorFaults().default, SensorFaults(miss=0.3).default
    (True, False)
    """

    noise_scale: float = 1.0
    miss: float = 0.0
    detection_failure: float = 0.0
    false_positives: float = 0.0
    confusion: float = 0.0
    merge: float = 0.0
    split: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"{f.name} must be a number, got {value!r}")
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"{f.name} must be finite and >= 0, got {value}")
        for name in _PROBABILITIES:
            if getattr(self, name) > 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        if self.detection_failure >= 1.0:
            raise ValueError(
                f"detection_failure must be in [0, 1), got {self.detection_failure}"
            )

    @property
    def default(self) -> bool:
        """Return True if every knob is at its default (nothing changes)."""
        return self == SensorFaults()

    @property
    def corrupts_segmentation(self) -> bool:
        """Return True if any fault acts on the head camera's segmentation."""
        return bool(self.false_positives or self.confusion or self.merge or self.split)

    def noise(self, model: NoiseModel) -> NoiseModel:
        """Return a camera noise model with its deviations times K."""
        return scaled_noise(model, self.noise_scale)

    def camera(self, config: CameraConfig) -> CameraConfig:
        """Return the head camera with the miss and failure rates applied.

        A rate the camera already has is combined as an independent second
        cause: 1 - (1 - a)(1 - b). A zero knob leaves the camera as it is.

        Raises:
            ValueError: If the combined failure rate reaches 1.
        """
        if self.miss:
            miss = _either(config.miss_probability, self.miss)
            config = replace(config, miss_probability=miss)
        if self.detection_failure:
            failure = _either(config.failure_probability, self.detection_failure)
            config = replace(config, failure_probability=failure)
        return config

    def robot(self, config: RobotConfig) -> RobotConfig:
        """Return the robot with odometry, user-push and nose deviations times K.

        The nose takes the scale on every deviation of ``RobotConfig.nose``
        (:meth:`worlds.nose.NoseConfig.scaled`).
        """
        k = self.noise_scale
        if k == 1.0:
            return config
        m = config.motion
        motion = MotionNoise(
            m.trans_sd_per_m * k, m.rot_sd_per_rad * k, m.rot_sd_per_m * k
        )
        push = (config.user_move_sd[0] * k, config.user_move_sd[1] * k)
        return replace(
            config, motion=motion, nose=config.nose.scaled(k), user_move_sd=push
        )


def _either(a: float, b: float) -> float:
    """Return the probability of either of two independent events.

    >>> _either(0.0, 0.3), round(_either(0.5, 0.5), 3)
    (0.3, 0.75)
    """
    if a == 0.0:
        return b
    return 1.0 - (1.0 - a) * (1.0 - b)
