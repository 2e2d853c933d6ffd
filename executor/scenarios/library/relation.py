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

The holder's variance as the robot uses it at the cart (Task 5's obstacle) is
recorded once per book: derived through the relation in ``relative`` mode (it falls
as the relation is refined), a direct detection in the other modes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

import anchoring
import worlds
from anchoring.accuracy import AccuracyRequirement
from anchoring.poses import GROUPS, PoseEstimate, Space
from executor.percepts import convert
from executor.relative import THETA_VARIANCE
from executor.skills import SkillContext

#: Eq. 1 tolerance of the recorded accuracy: a book is placed within 1 cm (Sec. II-A).
ACCURACY = AccuracyRequirement((0.01, 0.01), 0.95)


@dataclass(frozen=True, slots=True)
class CartSighting:
    """A direct detection of the cart, with where the robot stood."""

    pose: PoseEstimate
    robot: tuple[float, float]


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

        It refines the cart–holder relation (:meth:`_refine`), then grounds the
        holder in this epoch if no head-camera detection of this epoch did
        (``accuracy`` mode skips that detection): the holder's pose of this
        visit is then the hand camera's, and the next visit predicts from it.
        """
        net = _net(ctx)
        if net is None:
            return
        self._refine(ctx, net, raw)
        current = net.estimate("holder")
        if current is None or current.source == "derived":
            pose = ctx.world.pose_belief()
            hand = convert(raw, pose)
            position = np.asarray(hand.attributes[anchoring.POSITION], dtype=float)
            cov = np.zeros((3, 3))
            cov[:2, :2] = hand.covariances[anchoring.POSITION][:2, :2]
            cov[2, 2] = THETA_VARIANCE
            mean = np.array([position[0], position[1], 0.0])
            net.ground(PoseEstimate("holder", mean, cov, net.epoch, ctx.world.time))
            ctx.trace.emit(
                "anchoring",
                ctx.world.time,
                operation="hand",
                symbol="holder",
                position=mean[:2].tolist(),
            )

    def _refine(self, ctx: SkillContext, net: Any, raw: worlds.Percept) -> None:
        """Refine the cart–holder relation from one hand-camera holder measurement.

        Only in ``relative`` and ``accuracy`` mode, only with a cart detection of
        an earlier epoch that the relation does not already contain, and once per
        detection.
        """
        sighting = self._cart
        if sighting is None:
            return
        epoch = sighting.pose.epoch
        if epoch == net.epoch or epoch in self._used:
            return
        try:
            relation = net.relation("cart", "holder")
        except KeyError:
            return
        if relation.epoch >= epoch:
            return  # the relation was made from this very detection
        self._used.add(epoch)
        pose = ctx.world.pose_belief()
        hand = convert(raw, pose)
        position = np.asarray(hand.attributes[anchoring.POSITION], dtype=float)
        holder = np.array([position[0], position[1], 0.0])
        cov = np.zeros((3, 3))
        cov[:2, :2] = hand.covariances[anchoring.POSITION][:2, :2]
        cov[2, 2] = THETA_VARIANCE
        cart = sighting.pose
        observed, j_a, j_b = GROUPS[Space.SE2].relative(cart.mean, holder)
        sd_xy, sd_yaw = self.move_sd
        d_cart = float(np.hypot(*(cart.mean[:2] - np.array(sighting.robot))))
        d_holder = float(np.hypot(holder[0] - pose.x, holder[1] - pose.y))
        move = 2 * sd_xy**2 + sd_yaw**2 * (d_cart**2 + d_holder**2)
        noise = (
            j_a @ cart.cov @ j_a.T + j_b @ cov @ j_b.T
        )  # R = J_c Σ_c J_cᵀ + J_h Σ_h J_hᵀ
        noise[:2, :2] += move * np.eye(2)  # + Σ_move of the two parkings
        report = net.refine("cart", "holder", observed, noise, ctx.world.time)
        self.refinements += int(report.accepted)
        ctx.trace.emit(
            "refine",
            ctx.world.time,
            reference="cart",
            target="holder",
            accepted=report.accepted,
            distance=report.distance,
            variance=None
            if report.relation is None
            else np.diag(report.relation.cov)[:2].tolist(),
        )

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


def _net(ctx: SkillContext) -> Any:
    return ctx.relations
