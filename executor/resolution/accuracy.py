"""Accuracy-driven acquisition (``--mode accuracy``; seed 000, Sec. II-C, Eq. 1).

Before a skill runs, the accuracy ``P(|O − μ| < ε)`` of every anchor it needs is
predicted from what the run knows, without an image:

* a pose of the current robot epoch in the relation net (a head-camera detection,
  a hand-camera measurement, or a pose derived through relations) is used as is;
* otherwise the object's last known pose in the net, its covariance grown by the
  odometry's over every move since that pose's epoch (:func:`odometry_cov`); the
  first move also carries the error of the believed pose the object was seen from
  (its heading turning the object about the robot's position of then): where
  each parking's error is independent (the library's user moves) a pose from any
  earlier epoch differs from the current frame by both epochs' errors.

The head camera acquires only when a prediction falls below the level the skill
needs (its tolerance ``ε`` per planar axis, :class:`executor.skills.Needs`). Which
object it detects is chosen as in Section II-C
(:func:`anchoring.relations.select.rank_detections`): the detection that raises
the worst of the needed accuracies most (each detection is one operation), which
may be an object other than the target, its pose carried to the others through
the relations.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

import anchoring
from anchoring.accuracy import AccuracyRequirement
from anchoring.poses import PoseEstimate
from anchoring.relations.select import DetectionTechnique, rank_detections
from executor.resolution.relative import THETA_VARIANCE, with_pose
from executor.resolution.resolver import Resolver

#: Level of Eq. 1 a needed anchor must reach.
LEVEL = 0.95


def odometry_cov(
    moves: int, distance: float, odometry: tuple[float, float]
) -> np.ndarray:
    """Return the planar covariance the odometry adds to a pose over ``moves`` moves.

    Each move adds ``(σ_xy² + σ_θ² d²) I₂``: its position error, and its heading
    error turning an object ``d`` away sideways.

    >>> odometry_cov(2, 1.0, (0.03, 0.03)).round(4).tolist()
    [[0.0036, 0.0], [0.0, 0.0036]]
    """
    sd_xy, sd_yaw = odometry
    return max(moves, 0) * (sd_xy**2 + sd_yaw**2 * distance**2) * np.eye(2)


@dataclass(frozen=True, slots=True)
class Prediction:
    """What is known of one needed anchor before any image.

    Attributes:
        symbol: The object.
        accuracy: Eq. 1 for the skill's ``ε`` (0 if nothing is known).
        pose: The pose it rests on (planar covariance grown by the odometry's),
            or None.
        source: ``"current"`` (a pose of this epoch), ``"predicted"`` (an
            earlier epoch's, grown) or ``"unknown"``.
    """

    symbol: str
    accuracy: float
    pose: PoseEstimate | None
    source: str


class AccuracyAcquisition:
    """Decides, before each skill, which anchors need a head-camera detection.

    Args:
        resolver: The run's resolver (its relation net and anchors).
        odometry: Per-move deviation of the robot's believed pose (m, rad).
        level: Eq. 1 level a needed anchor must reach.
    """

    def __init__(
        self, resolver: Resolver, odometry: tuple[float, float], level: float = LEVEL
    ) -> None:
        assert resolver.relative is not None
        self.resolver = resolver
        self.net = resolver.relative.net
        self.odometry = odometry
        self.level = level
        self.skipped: set[str] = set()
        self._robots: dict[int, tuple[float, float]] = {}  # epoch -> believed x, y

    def requirement(self, eps: float) -> AccuracyRequirement:
        """Return the Eq. 1 requirement of tolerance ``eps`` per planar axis."""
        return AccuracyRequirement((eps, eps), self.level)

    def predict(self, symbol: str, eps: float) -> Prediction:
        """Return the predicted accuracy of ``symbol`` for tolerance ``eps``."""
        current = self.net.estimate(symbol)
        if current is not None:
            pose, source = current, "current"
        else:
            last = self.net.last_known(symbol)
            if last is None:
                return Prediction(symbol, 0.0, None, "unknown")
            robot = self.resolver.world.pose_belief()
            d = float(np.hypot(last.mean[0] - robot.x, last.mean[1] - robot.y))
            then = self._robots.get(last.epoch, (robot.x, robot.y))
            d_then = float(np.hypot(last.mean[0] - then[0], last.mean[1] - then[1]))
            cov = np.array(last.cov, dtype=float)
            moves = self.net.epoch - last.epoch
            cov[:2, :2] += odometry_cov(min(moves, 1), d_then, self.odometry)
            cov[:2, :2] += odometry_cov(max(moves - 1, 1), d, self.odometry)
            pose = PoseEstimate(symbol, last.mean, cov, self.net.epoch, last.time)
            source = "predicted"
        accuracy = self.requirement(eps).accuracy(pose.cov[:2, :2])
        return Prediction(symbol, accuracy, pose, source)

    def choose(self, tolerances: Mapping[str, float]) -> str | None:
        """Return the object whose detection raises the needed accuracies most.

        Objects never anchored must be found first (nothing predicts them);
        otherwise every anchored object of the net is a candidate, scored by
        the worst needed accuracy its detection gives (through the relations,
        or the prediction where it does not reach). None when all suffice.
        """
        now = {s: self.predict(s, eps) for s, eps in tolerances.items()}
        short = [s for s, p in now.items() if p.accuracy < self.level]
        if not short:
            return None
        unknown = [s for s in short if self.resolver.manager.anchors.get(s) is None]
        if unknown:
            return unknown[0]
        techniques = {}
        for symbol in (*tolerances, *self.net.symbols):
            cov = self._detection_cov(symbol)
            if cov is not None and symbol not in techniques:
                techniques[symbol] = [DetectionTechnique("head-camera", cov)]
        requirements = {s: self.requirement(eps) for s, eps in tolerances.items()}
        options = rank_detections(self.net, tolerances, techniques, requirements)
        best, score = short[0], (-1.0, -1.0)
        for option in options:
            after = [max(a, now[s].accuracy) for s, a in option.accuracies]
            key = (min(after), float(np.mean(after)))
            if key > score:
                best, score = option.symbol, key
        return best

    def _detection_cov(self, symbol: str) -> np.ndarray | None:
        """Return the SE(2) covariance a detection of ``symbol`` would have.

        That of its last head-camera detection (the anchor's own covariance).
        """
        anchor = self.resolver.manager.anchors.get(symbol)
        if anchor is None or anchor.state is None:
            return None
        cov = np.zeros((3, 3))
        cov[:2, :2] = np.asarray(anchor.state.position_cov, dtype=float)[:2, :2]
        cov[2, 2] = THETA_VARIANCE
        return cov

    def anchors(
        self,
        needed: Sequence[tuple[str, str]],
        tolerances: Mapping[str, float],
        detect: Callable[[str], anchoring.Anchor],
    ) -> dict[str, anchoring.Anchor]:
        """Return the anchors of ``needed``, detecting only what falls short.

        Args:
            needed: ``(symbol, role)`` pairs of the skill.
            tolerances: Symbol -> the skill's ``ε`` (m).
            detect: Acquires one object by the head camera (Find or Reacquire).

        Returns:
            Symbol -> anchor: current ones, derived or predicted ones.
        """
        robot = self.resolver.world.pose_belief()
        self._robots[self.net.epoch] = (robot.x, robot.y)
        detected: set[str] = set()
        for _ in range(len(tolerances) + 1):
            symbol = self.choose(tolerances)
            if symbol is None or symbol in detected:
                break
            detect(symbol)
            detected.add(symbol)
        out = {}
        for symbol, _ in needed:
            out[symbol] = self._anchor(symbol, tolerances[symbol], detect)
        return out

    def _anchor(
        self, symbol: str, eps: float, detect: Callable[[str], anchoring.Anchor]
    ) -> anchoring.Anchor:
        """Return the anchor of one needed symbol from its best current knowledge."""
        anchor = self.resolver.manager.anchors.get(symbol)
        if anchor is None or anchor.status in (
            anchoring.AnchorStatus.GROUNDED,
            anchoring.AnchorStatus.TRACKED,
        ):
            self.skipped.discard(symbol)
            return detect(symbol)  # current already: no image
        prediction = self.predict(symbol, eps)
        if prediction.pose is None:
            return detect(symbol)
        operation = "predicted"  # an earlier epoch's pose, grown by the odometry
        if prediction.source == "current":
            derived = prediction.pose.source == "derived"
            operation = "relative" if derived else "hand"
        self.skipped.add(symbol)  # no head-camera detection of this epoch
        self.resolver.counts[operation] += 1
        self.resolver.trace.emit(
            "anchoring",
            self.resolver.world.time,
            operation=operation,
            symbol=symbol,
            position=prediction.pose.mean[:2].tolist(),
            accuracy=prediction.accuracy,
        )
        return with_pose(anchor, prediction.pose, self.resolver.world.time)
