"""The cart–holder relation of the library: refined by the hand camera, recorded per book.

Seed 000 (Sec. II-B, Figs. 6–7): the holder's position derived through the relative
anchor grows more accurate with use, because the eye-in-hand camera measures the
holder while placing and the relation is updated from it. Here the update must
stay a fair observation of the relation, independent of its own error: a cart pose
derived through the relation cannot be used (that would feed the relation its own
estimate back). So the reference is the cart's last *direct* detection, made at
the cart station before the user moved the robot to the holder, which the relation
does not contain yet; the two robot poses (the user's parking, ``move_sd``) add
their uncertainty to the observation's noise::

    z = ⊖ c_k ⊕ h_hand           (cart detected in epoch k, holder by hand in k+1)
    R = Σ_c + Σ_hand + Σ_move,   Σ_move = Σ_{e∈{k, k+1}} (σ_xy² + σ_θ² d_e²) I₂

with ``d_e`` the distance from the robot to the object measured in epoch ``e``
(a heading error moves it sideways by ``σ_θ d``). Each cart detection is used once.

The hand camera measures the holder twice in a visit: while placing the book
(Task 2) and from above it before taking the book back (Task 4). The two images are
independent measurements of the holder (each with the camera model's covariance),
so they are combined first (:func:`fuse_positions`, the Gaussian product)::

    Σ̄ = (Σ₂⁻¹ + Σ₄⁻¹)⁻¹,   h̄ = Σ̄ (Σ₂⁻¹ h₂ + Σ₄⁻¹ h₄)

and the relation's update of the visit is made again from the relation before it,
with ``h̄`` in place of ``h₂``: feeding the relation ``h₂`` and ``h₄`` one after the
other would count the cart detection's error (and the parkings') twice. The holder's
pose of the visit, when the hand camera grounded it (``accuracy`` mode), is ``h̄`` too.

The holder's variance as the robot uses it at the cart (Task 5's obstacle) is
recorded once per book: derived through the relation in ``relative`` mode (it falls
as the relation is refined), a direct detection in the other modes.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

import anchoring
import worlds
from anchoring.accuracy import AccuracyRequirement
from anchoring.poses import GROUPS, PoseEstimate, Space
from anchoring.relations.relation import Relation
from executor.percepts import convert
from executor.resolution.relative import THETA_VARIANCE
from executor.skills import SkillContext

#: Eq. 1 tolerance of the recorded accuracy: a book is placed within 1 cm (Sec. II-A).
ACCURACY = AccuracyRequirement((0.01, 0.01), 0.95)


@dataclass(frozen=True, slots=True)
class CartSighting:
    """A direct detection of the cart, with where the robot stood."""

    pose: PoseEstimate
    robot: tuple[float, float]


@dataclass(frozen=True, slots=True)
class Visit:
    """The hand camera's holder measurements of one visit to the holder, combined.

    Attributes:
        epoch: The robot's pose epoch of the visit.
        holder: The combined measurement (SE(2), the believed frame of the epoch).
        measurements: How many hand-camera images it combines.
        prior: The relation before this visit refined it, or None if it did not.
        grounded: Whether the visit's measurement grounds the holder in the net.
    """

    epoch: int
    holder: PoseEstimate
    measurements: int
    prior: Relation | None = None
    grounded: bool = False


def fuse_positions(
    mean_a: np.ndarray, cov_a: np.ndarray, mean_b: np.ndarray, cov_b: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Combine two independent planar measurements of one position (Gaussian product).

    Only ``x, y`` are combined; the conventional heading (θ = 0) and its variance
    are kept from ``a``.

    Args:
        mean_a: SE(2) mean ``(x, y, θ)`` of the first measurement.
        cov_a: Its 3×3 covariance.
        mean_b: SE(2) mean of the second.
        cov_b: Its 3×3 covariance (only the planar block is used).

    Returns:
        The combined mean and covariance.

    >>> m, c = fuse_positions(np.zeros(3), np.diag([1.0, 1.0, 1e-6]),
    ...                       np.array([1.0, 2.0, 0.0]), np.diag([1.0, 3.0, 1e-6]))
    >>> m.round(3).tolist(), np.diag(c).round(3).tolist()
    ([0.5, 0.5, 0.0], [0.5, 0.75, 0.0])
    """
    a, b = np.asarray(cov_a, float)[:2, :2], np.asarray(cov_b, float)[:2, :2]
    gain = a @ np.linalg.inv(a + b)  # K = Σa (Σa + Σb)⁻¹
    mean = np.array(mean_a, dtype=float)
    mean[:2] += gain @ (np.asarray(mean_b, float)[:2] - mean[:2])  # h̄ = a + K(b − a)
    cov = np.array(cov_a, dtype=float)
    planar = (np.eye(2) - gain) @ a  # Σ̄ = (I − K) Σa = (Σa⁻¹ + Σb⁻¹)⁻¹
    cov[:2, :2] = 0.5 * (planar + planar.T)
    return mean, cov


@dataclass(slots=True)
class HolderRelation:
    """Feeds the hand camera's holder measurements into the relation net.

    Args:
        move_sd: How precisely the user parks the robot (m, rad).
    """

    move_sd: tuple[float, float] = (0.03, 0.03)
    variances: list[dict[str, Any]] = field(default_factory=list)
    refinements: int = 0
    _cart: CartSighting | None = None
    _used: set[int] = field(default_factory=set)
    _visit: Visit | None = None

    def cart_seen(self, ctx: SkillContext) -> None:
        """Remember the cart's pose if it was detected directly in this epoch."""
        net = _net(ctx)
        if net is None:
            return
        estimate = net.estimate("cart")
        if estimate is not None and estimate.source == "detected":
            pose = ctx.world.pose_belief()
            self._cart = CartSighting(estimate, (pose.x, pose.y))

    def cart_replaced(self) -> None:
        """Forget the old cart's detection (the new cart is another object)."""
        self._cart = None

    def holder_measured(self, ctx: SkillContext, raw: worlds.Percept) -> None:
        """Feed one hand-camera holder measurement to the relation net.

        It is combined with the visit's earlier ones (:func:`fuse_positions`),
        refines the cart–holder relation with the combination (:meth:`_refine`),
        then grounds the holder in this epoch with it if no head-camera detection
        of this epoch did (``accuracy`` mode skips that detection): the holder's
        pose of this visit is then the hand camera's, and the next visit
        predicts from it.
        """
        net = _net(ctx)
        if net is None:
            return
        measured = _hand_pose(ctx, raw, net.epoch)
        visit = self._visit
        if visit is None or visit.epoch != net.epoch:
            visit = Visit(net.epoch, measured, 1)
        else:
            mean, cov = fuse_positions(
                visit.holder.mean, visit.holder.cov, measured.mean, measured.cov
            )
            holder = PoseEstimate("holder", mean, cov, net.epoch, ctx.world.time)
            visit = replace(visit, holder=holder, measurements=visit.measurements + 1)
        visit = self._refine(ctx, net, visit)
        current = net.estimate("holder")
        if visit.grounded or current is None or current.source == "derived":
            net.ground(visit.holder)
            visit = replace(visit, grounded=True)
            ctx.trace.emit(
                "anchoring",
                ctx.world.time,
                operation="hand",
                symbol="holder",
                position=visit.holder.mean[:2].tolist(),
                measurements=visit.measurements,
                position_cov=visit.holder.cov[:2, :2].round(8).ravel().tolist(),
            )
        self._visit = visit

    def _refine(self, ctx: SkillContext, net: Any, visit: Visit) -> Visit:
        """Refine the cart–holder relation from the visit's holder measurement.

        Only in ``relative`` and ``accuracy`` mode, only with a cart detection of
        an earlier epoch that the relation does not already contain, and once per
        detection: a later measurement of the same visit makes the update again
        from the relation before it (``visit.prior``), with the combination.

        Returns:
            The visit, with the relation before its update once it made one.
        """
        sighting = self._cart
        if sighting is None:
            return visit
        epoch = sighting.pose.epoch
        again = visit.prior is not None
        if epoch == net.epoch or (epoch in self._used and not again):
            return visit
        try:
            relation = net.relation("cart", "holder")
        except KeyError:
            return visit
        if again:
            relation = visit.prior
            net.add_relation(relation)  # undo this visit's update, to make it anew
        elif relation.epoch >= epoch:
            return visit  # the relation was made from this very detection
        self._used.add(epoch)
        observed, noise = self._observation(ctx, sighting, visit.holder)
        report = net.refine("cart", "holder", observed, noise, ctx.world.time)
        self.refinements += int(report.accepted and not again)
        ctx.trace.emit(
            "refine",
            ctx.world.time,
            reference="cart",
            target="holder",
            accepted=report.accepted,
            distance=report.distance,
            measurements=visit.measurements,
            variance=None
            if report.relation is None
            else np.diag(report.relation.cov)[:2].tolist(),
        )
        return replace(visit, prior=relation if report.accepted else None)

    def _observation(
        self, ctx: SkillContext, sighting: CartSighting, holder: PoseEstimate
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the observed cart–holder relation ``z`` and its noise ``R``."""
        pose = ctx.world.pose_belief()
        cart = sighting.pose
        observed, j_a, j_b = GROUPS[Space.SE2].relative(cart.mean, holder.mean)
        sd_xy, sd_yaw = self.move_sd
        d_cart = float(np.hypot(*(cart.mean[:2] - np.array(sighting.robot))))
        d_holder = float(np.hypot(holder.mean[0] - pose.x, holder.mean[1] - pose.y))
        move = 2 * sd_xy**2 + sd_yaw**2 * (d_cart**2 + d_holder**2)
        noise = (
            j_a @ cart.cov @ j_a.T + j_b @ holder.cov @ j_b.T
        )  # R = J_c Σ_c J_cᵀ + J_h Σ_h J_hᵀ
        noise[:2, :2] += move * np.eye(2)  # + Σ_move of the two parkings
        return observed, noise

    def record_holder(
        self, ctx: SkillContext, book: str, anchor: anchoring.Anchor
    ) -> None:
        """Record the holder's variance and accuracy as used for ``book`` at the cart."""
        if anchor.state is None:
            return
        cov = np.asarray(anchor.state.position_cov, dtype=float)[:2, :2]
        net = _net(ctx)
        estimate = None if net is None else net.estimate("holder")
        source = "detected"
        if estimate is not None and estimate.source == "derived":
            source = "relation"
        entry = {
            "book": book,
            "variance": [float(cov[0, 0]), float(cov[1, 1])],
            "accuracy": ACCURACY.accuracy(cov),
            "source": source,
        }
        self.variances.append(entry)
        ctx.trace.emit("holder_variance", ctx.world.time, **entry)


def _hand_pose(ctx: SkillContext, raw: worlds.Percept, epoch: int) -> PoseEstimate:
    """Return a hand-camera holder percept as an SE(2) pose of the believed frame."""
    hand = convert(raw, ctx.world.pose_belief())
    position = np.asarray(hand.attributes[anchoring.POSITION], dtype=float)
    cov = np.zeros((3, 3))
    cov[:2, :2] = hand.covariances[anchoring.POSITION][:2, :2]
    cov[2, 2] = THETA_VARIANCE
    mean = np.array([position[0], position[1], 0.0])
    return PoseEstimate("holder", mean, cov, epoch, ctx.world.time)


def _net(ctx: SkillContext) -> Any:
    return ctx.relations
