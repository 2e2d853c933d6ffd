"""Relative mode: feed the relation net from anchors and re-anchor through it.

Every anchor grounded from a percept (Find, Track, Reacquire) is also grounded in
the :class:`~anchoring.relations.net.RelationNet` as a pose of the current robot
epoch; the net relates anchors grounded in the same epoch. When the robot moves, a
new epoch starts; as soon as one related object is seen again, the poses of the
others are derived through the relations (seed 000, Section II-B, Fig. 2) and used
without another camera acquisition.

Poses are SE(2) in the believed world frame with the object frame aligned to it
(θ = 0, a tight variance): the objects here carry no reliable orientation, and a
common odometry drift of the new epoch is then carried over to the derived poses
exactly as a fresh detection would show it.
"""

from __future__ import annotations

import numpy as np

import anchoring
from anchoring.poses import PoseEstimate
from anchoring.relations.net import RelationNet
from anchoring.relations.relation import RelationError

#: Variance (rad²) of the conventional object heading θ = 0.
THETA_VARIANCE = 1e-6


def pose_of(anchor: anchoring.Anchor, epoch: int) -> PoseEstimate | None:
    """Return the SE(2) pose estimate of an anchor, or None without a position.

    >>> import numpy as np
    >>> state = anchoring.SpatialState(np.zeros(6), np.eye(6) * 0.01)
    >>> a = anchoring.Anchor("x", anchoring.the("red"), None, {}, state, 0.0, 0.0,
    ...                      anchoring.AnchorStatus.GROUNDED)
    >>> pose_of(a, 2).mean.tolist(), pose_of(a, 2).epoch
    ([0.0, 0.0, 0.0], 2)
    """
    if anchor.state is None:
        return None
    position = anchor.state.position
    cov = np.zeros((3, 3))
    cov[:2, :2] = anchor.state.position_cov[:2, :2]
    cov[2, 2] = THETA_VARIANCE
    mean = np.array([position[0], position[1], 0.0])
    return PoseEstimate(anchor.symbol, mean, cov, epoch, anchor.time)


def with_pose(
    anchor: anchoring.Anchor, pose: PoseEstimate, time: float
) -> anchoring.Anchor:
    """Return the anchor's value at ``time`` with the position of a derived pose.

    The height and velocity are kept; the x-y block of the covariance is the pose's.
    """
    assert anchor.state is not None
    x = np.array(anchor.state.x, dtype=float)
    P = np.array(anchor.state.P, dtype=float)
    x[:2] = pose.mean[:2]
    P[:2, :2] = pose.cov[:2, :2]
    state = anchoring.SpatialState(x, P)
    return anchor.evolve(
        time=max(time, anchor.time), state=state, status=anchoring.AnchorStatus.GROUNDED
    )


class RelativeAnchors:
    """The relation net of one run, fed from the anchoring manager's events."""

    def __init__(self) -> None:
        self.net = RelationNet()
        self.errors: list[str] = []

    def grounded(self, anchor: anchoring.Anchor) -> None:
        """Ground an anchor just matched to a percept in the current epoch."""
        pose = pose_of(anchor, self.net.epoch)
        if pose is None:
            return
        try:
            self.net.ground(pose)
        except RelationError as error:
            # A contradiction means an object moved unseen: its relations go.
            self.errors.append(str(error))
            self.net.unseen_movement(anchor.symbol)

    def robot_moved(self) -> None:
        """Start a new epoch."""
        self.net.robot_moved()

    def manipulated(self, symbol: str) -> None:
        """Delete the anchor's pose and relations (the object was moved)."""
        self.net.picked(symbol)

    def derived(self, anchor: anchoring.Anchor, time: float) -> anchoring.Anchor | None:
        """Return the anchor re-anchored through relations in this epoch, or None."""
        if anchor.state is None or self.net.reanchoring is None:
            return None
        if anchor.symbol not in self.net.reanchoring:
            return None
        pose = self.net.estimate(anchor.symbol)
        if pose is None or pose.source != "derived":
            return None
        return with_pose(anchor, pose, time)
