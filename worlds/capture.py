"""Camera images handed out as they are taken, for a report or a recording.

A world built with a ``frame_sink`` calls it once per camera image it renders
(head and hand camera), with the image and the percepts detected in it. The
executor never sees these: only a report or recording that asked for them does.
Without a sink nothing is copied, so runs that do not ask pay nothing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from worlds.geometry import Pose2D
from worlds.percepts import Percept


@dataclass(frozen=True, slots=True)
class CapturedFrame:
    """One camera image as the sensor took it, with what was detected in it.

    Attributes:
        sensor: ``camera`` (head) or ``hand_camera``.
        category: The detector that ran on the image.
        time: World time of the acquisition (s).
        rgb: The rendered colour image (H×W×3, uint8).
        percepts: The percepts detected in it, as the executor receives them
            (their ``bbox`` is the segmented region's box).
        believed_pose: The robot's pose belief at the acquisition.
        evaluator_pose: The robot's true pose: for an evaluator's view of the
            run (a recording's truth topic), never for the executor.

    Raises:
        ValueError: If ``rgb`` is not an H×W×3 uint8 image.
    """

    sensor: str
    category: str
    time: float
    rgb: np.ndarray
    percepts: tuple[Percept, ...]
    believed_pose: Pose2D
    evaluator_pose: Pose2D

    def __post_init__(self) -> None:
        if self.rgb.ndim != 3 or self.rgb.shape[2] != 3 or self.rgb.dtype != np.uint8:
            raise ValueError(
                f"need an H×W×3 uint8 image, got {self.rgb.shape} {self.rgb.dtype}"
            )


#: What a world calls with every image it renders, when it was given one.
FrameSink = Callable[[CapturedFrame], None]
