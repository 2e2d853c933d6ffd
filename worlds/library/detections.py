"""The cart and the holder as the library world's detector sees them from the station.

EVALUATOR SIDE: it reads the world's true poses.

The variance experiment (seed 000, Figs. 5-7) needs the detections' variances and,
to test them, detections. :func:`measured_detections` resets the library world
over fresh seeds (from 40000; the cart and holder stand a little differently each
time) and takes one head-camera image of each from the cart station: the holder as
the run starts (the relation is made from its first detection), the cart as the
run leaves it (:func:`worlds.detector_training.vary_scene`: books moved to the
second shelf and the holder; the cart is detected anew at every use). It returns
their reported variances (the pixel detector's calibration: ``x``, ``y`` of the
position covariance in the robot frame, the yaw variance of the view) and their
errors against the world's evaluator-only truth (the yaw against the object's long
horizontal axis, the axis a percept's yaw measures): the experiment's offline
ground truth, never an executor call. An image that shows the cart as two regions
(a split) has no detection of it and is left out, and counted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from worlds.contract import CameraRequest
from worlds.detector_training import vary_scene
from worlds.registry import make_world

#: Books on the cart: a run's (the library scenario's 20), as the calibration
#: renders it.
BOOKS = 20

#: First world seed of the measurements (no experiment, training or calibration
#: uses seeds from here).
FIRST_SEED = 40_000


@dataclass(frozen=True, slots=True, eq=False)
class Detections:
    """What the detector reports of the cart and the holder, and how far off it is.

    Attributes:
        cart_var: The cart's reported variances ``[m², m², deg²]`` (mean over
            the images).
        holder_var: The holder's, the same.
        cart_errors: The cart's measured errors (m, m, rad), one row an image.
        holder_errors: The holder's, the same.
        detector: The detector that measured them.
        split: Images that showed the cart as more than one percept (no
            detection of it: left out).
    """

    cart_var: tuple[float, float, float]
    holder_var: tuple[float, float, float]
    cart_errors: np.ndarray
    holder_errors: np.ndarray
    detector: str
    split: int = 0


def measured_detections(
    count: int = 200, detector: str = "pixels", first_seed: int = FIRST_SEED
) -> Detections:
    """Detect the cart and the holder from the cart station in ``count`` worlds.

    Raises:
        ValueError: If an image shows no cart, or not exactly one holder.
    """
    reported: dict[str, list[np.ndarray]] = {"cart": [], "holder": []}
    errors: dict[str, list[np.ndarray]] = {"cart": [], "holder": []}
    split = 0
    world = make_world("library", n=BOOKS, seed=first_seed, detector=detector)
    with world:
        for seed in range(first_seed, first_seed + count):
            world.reset(seed)
            pose = world.true_pose()
            for name in ("holder", "cart"):
                if name == "cart":
                    # Detected anew at every use: the cart as the run leaves it.
                    vary_scene(world, np.random.default_rng((seed, 0xC0A7)))
                percepts = world.sense(CameraRequest(name))
                if name == "cart" and len(percepts) > 1:
                    split += 1  # the cart seen as two regions: no detection of it
                    continue
                if len(percepts) != 1:
                    raise ValueError(
                        f"library seed {seed}: {len(percepts)} {name} percepts"
                    )
                (percept,) = percepts
                truth = pose.to_frame(np.array([world.true_position(name)]))[0]
                true_yaw = math.degrees(world.true_long_axis(name) - pose.yaw)
                yaw_error = (percept.attributes["yaw"] - true_yaw + 90.0) % 180.0 - 90.0
                error = np.subtract(percept.position, truth)[:2]
                errors[name].append(np.array([*error, math.radians(yaw_error)]))
                cov = np.asarray(percept.position_cov)
                yaw_var = world.reported_yaw_variance(percept)
                reported[name].append(np.array([cov[0, 0], cov[1, 1], yaw_var]))
    cart = np.mean(reported["cart"], axis=0)
    holder = np.mean(reported["holder"], axis=0)
    return Detections(
        (float(cart[0]), float(cart[1]), float(cart[2])),
        (float(holder[0]), float(holder[1]), float(holder[2])),
        np.array(errors["cart"]),
        np.array(errors["holder"]),
        detector,
        split,
    )
