"""The one adapter from the worlds' percepts to anchoring's percepts.

Worlds report positions in the robot frame; anchors live in the robot's *believed*
world frame (odometry), so that an anchor survives a move of the robot. A percept is
expressed in that frame with the pose belief at acquisition time; its covariance is
rotated with it. Nothing but measured attributes crosses over: the worlds' percepts
carry no identity, and the converted ones carry none either (their id is the
acquisition's fresh number, valid for that cycle only).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

import anchoring
import worlds


@dataclass(frozen=True, slots=True)
class VectorAttribute:
    """A vector attribute assembled from scalar channels (e.g. the nose's odours).

    Attributes:
        name: The attribute's name on the anchoring side (e.g. ``"odour"``).
        channels: The scalar attributes it is made of, in order.
        normalise: Scale the vector to unit length (an odour's intensity falls with
            distance while its profile does not).
    """

    name: str
    channels: tuple[str, ...]
    normalise: bool = False

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("a vector attribute needs a name")
        if len(self.channels) < 2 or len(set(self.channels)) != len(self.channels):
            raise ValueError(
                f"vector attribute {self.name!r} needs two or more distinct channels, "
                f"got {self.channels}"
            )


def rotate_covariance(cov: np.ndarray, yaw: float) -> np.ndarray:
    """Return the 3×3 covariance of a robot-frame point in the world frame.

    Args:
        cov: Covariance in the robot frame.
        yaw: Heading of the robot in the world frame (rad).

    Returns:
        ``R cov Rᵀ`` with ``R`` the rotation about z by ``yaw``.

    >>> c = rotate_covariance(np.diag([4.0, 1.0, 2.0]), math.pi / 2)
    >>> np.round(np.diag(c), 9).tolist()
    [1.0, 4.0, 2.0]
    """
    c, s = math.cos(yaw), math.sin(yaw)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    out = rotation @ np.asarray(cov, dtype=float) @ rotation.T  # Σ_w = R Σ_r Rᵀ
    return (out + out.T) / 2.0


def regularise(cov: np.ndarray, floor: float = 1e-8) -> np.ndarray:
    """Return ``cov`` with a tiny diagonal floor so it is positive definite.

    The worlds allow semi-definite covariances (an exact coordinate); anchoring
    needs definite ones.

    >>> float(regularise(np.zeros((2, 2)))[0, 0])
    1e-08
    """
    return np.asarray(cov, dtype=float) + np.eye(len(cov)) * floor


def to_world_frame(position: Sequence[float], pose: worlds.Pose2D) -> np.ndarray:
    """Return a robot-frame point in the believed world frame.

    >>> to_world_frame((1.0, 0.0, 0.5), worlds.Pose2D(1.0, 2.0, math.pi / 2)).round(9)
    array([1. , 3. , 0.5])
    """
    return pose.from_frame(np.array([position], dtype=float))[0]


def to_robot_frame(
    point: Sequence[float] | np.ndarray, pose: worlds.Pose2D
) -> np.ndarray:
    """Return a believed-world-frame point in the robot frame (inverse of the above).

    >>> to_robot_frame((1.0, 3.0, 0.5), worlds.Pose2D(1.0, 2.0, math.pi / 2)).round(9)
    array([1. , 0. , 0.5])
    """
    return pose.to_frame(np.array([point], dtype=float))[0]


def convert(
    percept: worlds.Percept,
    pose: worlds.Pose2D,
    vectors: Iterable[VectorAttribute] = (),
) -> anchoring.Percept:
    """Return the anchoring percept of one world percept, in the believed world frame.

    Args:
        percept: A percept from a world's sensor.
        pose: The pose belief at the acquisition.
        vectors: Vector attributes to assemble from scalar channels.

    Returns:
        A percept with the measured attributes (``shape`` as a label, ``yaw`` in
        the believed frame), the vector attributes and ``position`` with its
        covariance.

    Raises:
        ValueError: If a vector attribute's channels are partly missing.
    """
    attributes: dict[str, float | str | np.ndarray] = dict(percept.attributes)
    attributes["shape"] = percept.shape
    if "yaw" in attributes:
        # an axis (mod 180°) measured in the robot frame, kept in the believed frame
        attributes["yaw"] = (float(attributes["yaw"]) + math.degrees(pose.yaw)) % 180.0
    if "label_face" in attributes:
        # a heading (mod 360°): the outward normal of the face a label reader read
        face = float(attributes["label_face"]) + math.degrees(pose.yaw)
        attributes["label_face"] = face % 360.0
    for vector in vectors:
        present = [c in percept.attributes for c in vector.channels]
        if not any(present):
            continue
        if not all(present):
            missing = [c for c in vector.channels if c not in percept.attributes]
            raise ValueError(
                f"percept from {percept.sensor} lacks channels {missing} of "
                f"{vector.name!r}"
            )
        value = np.array([percept.attributes[c] for c in vector.channels])
        norm = float(np.linalg.norm(value))
        if vector.normalise:
            if norm == 0.0:
                continue  # nothing smelled: the profile is unobserved
            value = value / norm  # ẑ = z / ‖z‖
        attributes[vector.name] = value
    position = to_world_frame(percept.position, pose)
    cov = regularise(rotate_covariance(np.array(percept.position_cov), pose.yaw))
    attributes[anchoring.POSITION] = position
    return anchoring.Percept(
        id=f"{percept.sensor}:{percept.percept_id}",
        sensor=percept.sensor,
        timestamp=percept.timestamp,
        attributes=attributes,
        covariances={anchoring.POSITION: cov},
    )


def convert_all(
    percepts: Iterable[worlds.Percept],
    pose: worlds.Pose2D,
    vectors: Iterable[VectorAttribute] = (),
) -> tuple[anchoring.Percept, ...]:
    """Return the anchoring percepts of one acquisition (see :func:`convert`)."""
    vectors = tuple(vectors)
    return tuple(convert(p, pose, vectors) for p in percepts)
