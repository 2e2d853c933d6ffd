"""The fault settings of a world: one value of every knob of :mod:`worlds.knobs`.

One frozen :class:`Faults` value is taken by every world factory
(``make_world(name, faults=Faults(...))``). Its settings are the knobs of
:data:`worlds.knobs.KNOBS`, checked there. Its defaults change nothing: a world
made with them draws the same random numbers and emits the same percepts as one
made without, so the seed experiments keep their published settings.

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
* ``disturb`` and ``disturb_rate``: a person swaps look-alikes, moves or removes an
  object the robot does not see, ``disturb_rate`` times a run on average (see
  :mod:`worlds.disturbances`).

Misses, false positives and the segmentation faults act on the head camera; the
hand camera's fine approach takes the noise scale only.
"""

from __future__ import annotations

import dataclasses

from worlds.camera import CameraConfig
from worlds.knobs import Settings
from worlds.noise import NoiseModel, scaled_noise
from worlds.robot import MotionNoise, RobotConfig


class Faults(Settings):
    """The fault knobs of one world (all off by default); immutable and hashable.

    ``Faults(miss=0.3)`` sets the knobs named (each a knob of
    :data:`worlds.knobs.KNOBS`) and leaves the others at their defaults; a knob
    reads as an attribute (``faults.miss``).

    Raises:
        ValueError: For an unknown knob, a value out of range or not finite, or
            a knob set while the knob it needs is off, naming it.

    >>> Faults().default, Faults(miss=0.3).default, Faults(miss=0.3).miss
    (True, False, 0.3)
    """

    __slots__ = ()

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
            config = dataclasses.replace(config, miss_probability=miss)
        if self.detection_failure:
            failure = _either(config.failure_probability, self.detection_failure)
            config = dataclasses.replace(config, failure_probability=failure)
        return config

    def robot(self, config: RobotConfig) -> RobotConfig:
        """Return the robot with odometry, user-push and nose deviations times K.

        The nose takes the scale through ``NoseConfig.scaled``: its noise, offset,
        gain and drift deviations (the humidity range is not a deviation).
        """
        k = self.noise_scale
        if k == 1.0:
            return config
        m = config.motion
        motion = MotionNoise(
            m.trans_sd_per_m * k, m.rot_sd_per_rad * k, m.rot_sd_per_m * k
        )
        push = (config.user_move_sd[0] * k, config.user_move_sd[1] * k)
        return dataclasses.replace(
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
