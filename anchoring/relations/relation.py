"""Relative anchors: relations between anchors with a Gaussian relation signature.

A relative anchor ``ρ = (reference, target, probability)`` (Definition 2 of the
relative-anchors paper) holds the relation signature ``γρ`` (Definition 3): the pose of
the target in the frame of the reference, here a Gaussian ``(mean, cov)`` on SE(2) or
SE(3) (conventions in :mod:`anchoring.poses`). Reading a relation the other way gives
``γρ(b, a) = γρ(a, b)⁻¹`` with its covariance transformed by the inverse's Jacobian.
:class:`~anchoring.relations.net.RelationNet` keeps them in a networkx graph.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anchoring.accuracy import AccuracyRequirement
from anchoring.kalman import gate_threshold
from anchoring.poses import (
    GROUPS,
    PoseEstimate,
    Space,
    check_covariance,
    check_mean,
    propagate,
    space_of,
)
from anchoring.relations.errors import ContradictionError, RelationError

__all__ = [
    "ContradictionError",
    "NetConfig",
    "Relation",
    "RelationError",
    "fuse_relation",
    "relation_from",
]


@dataclass(frozen=True, slots=True, eq=False)
class Relation:
    """The relation signature of a relative anchor: ``target`` in ``reference``'s frame.

    Attributes:
        reference: Symbol of the first reference anchor (the frame).
        target: Symbol of the second reference anchor.
        mean: Relative pose, ``(3,)`` SE(2) in metres/radians or ``(4, 4)`` SE(3).
        cov: Its covariance.
        epoch: Pose epoch of the two anchors it was created from.
        time: ``max(t1, t2)`` of the two groundings (Definition 2), or of the latest
            refinement.
        probability: ``ρ^prob``: the Eq. 1 accuracy of the signature, in ``[0, 1]``,
            a property of the relative anchor (kept when it is read the other way).
        observations: How many observations were fused into it (1 at creation).
    """

    reference: str
    target: str
    mean: np.ndarray
    cov: np.ndarray
    epoch: int
    time: float
    probability: float
    observations: int = 1

    def __post_init__(self) -> None:
        for name in ("reference", "target"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value:
                raise ValueError(f"{name} must be a non-empty symbol, got {value!r}")
        if self.reference == self.target:
            raise ValueError(f"a relation needs two anchors, got {self.target!r} twice")
        mean = check_mean(self.mean, f"relation {self.reference}->{self.target}")
        cov = check_covariance(
            self.cov,
            GROUPS[space_of(mean)].dim,
            f"covariance of relation {self.reference}->{self.target}",
        )
        cov.setflags(write=False)
        if not 0.0 <= self.probability <= 1.0:
            raise ValueError(f"probability must be in [0, 1], got {self.probability}")
        if self.observations < 1:
            raise ValueError(f"observations must be >= 1, got {self.observations}")
        if self.epoch < 0 or not np.isfinite(self.time):
            raise ValueError(f"bad epoch/time: {self.epoch}, {self.time}")
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "cov", cov)

    @property
    def space(self) -> Space:
        """Return the pose space of the signature."""
        return space_of(self.mean)

    def inverse(self) -> Relation:
        """Return the relation read the other way: ``γρ(b, a) = γρ(a, b)⁻¹``.

        Returns:
            The relation with reference and target swapped, mean inverted and
            covariance ``J Σ Jᵀ`` with ``J`` the Jacobian of the inverse.
        """
        inv, jac = GROUPS[self.space].inverse(self.mean)
        return Relation(
            self.target,
            self.reference,
            inv,
            propagate([jac], [self.cov]),  # Σ' = J⊖ Σ J⊖ᵀ
            self.epoch,
            self.time,
            self.probability,
            self.observations,
        )


@dataclass(frozen=True, slots=True)
class NetConfig:
    """Configuration of a relation net.

    Attributes:
        gate_probability: χ² probability of the gates that detect an unseen movement
            (a detection or eye-in-hand observation too far from the relation's
            prediction) or contradictory cycles.
        translation_tolerance: ``ε`` of Eq. 1 per translation axis, metres.
        rotation_tolerance: ``ε`` of Eq. 1 per rotation axis, radians.
        accuracy_mode: ``"region"`` or ``"axes"`` (see :mod:`anchoring.accuracy`).
    """

    gate_probability: float = 0.999
    translation_tolerance: float = 0.01
    rotation_tolerance: float = float(np.radians(5.0))
    accuracy_mode: str = "region"

    def __post_init__(self) -> None:
        if not 0.0 < self.gate_probability < 1.0:
            raise ValueError(
                f"gate_probability must be in (0, 1), got {self.gate_probability}"
            )
        if not (self.translation_tolerance > 0 and self.rotation_tolerance > 0):
            raise ValueError("tolerances must be positive")
        self.requirement(Space.SE2)  # validates accuracy_mode

    def requirement(self, space: Space, level: float = 0.95) -> AccuracyRequirement:
        """Return the Eq. 1 requirement for poses of ``space``.

        Args:
            space: The pose space.
            level: The required accuracy level.

        Returns:
            An :class:`AccuracyRequirement` with one tolerance per tangent axis.
        """
        t, r = self.translation_tolerance, self.rotation_tolerance
        eps = (t, t, r) if space is Space.SE2 else (t, t, t, r, r, r)
        return AccuracyRequirement(eps, level, self.accuracy_mode)

    def gate(self, space: Space) -> float:
        """Return the χ² threshold of the gates for poses of ``space``."""
        return gate_threshold(self.gate_probability, GROUPS[space].dim)


def relation_from(
    a: PoseEstimate, b: PoseEstimate, config: NetConfig | None = None
) -> Relation:
    """Create the relative anchor of ``b`` in the frame of ``a``.

    Args:
        a: The reference anchor's pose, grounded directly (detected or placed).
        b: The target anchor's pose, grounded in the same pose epoch.
        config: Supplies the Eq. 1 tolerances for ``ρ^prob``.

    Returns:
        ``γρ(a, b) = ⊖a ⊕ b`` with ``Σ = J_a Σ_a J_aᵀ + J_b Σ_b J_bᵀ`` (the two
        detections are independent).

    Raises:
        RelationError: If the anchors are the same, from different pose epochs
            (the robot moved between them, so their frames differ), of different
            pose spaces, or either was derived through relations (its error is
            already in the net; a relation from it would count that error twice).
    """
    config = config or NetConfig()
    if a.symbol == b.symbol:
        raise RelationError(f"a relation needs two anchors, got {a.symbol!r} twice")
    if a.epoch != b.epoch:
        raise RelationError(
            f"{a.symbol!r} (epoch {a.epoch}) and {b.symbol!r} (epoch {b.epoch}) were "
            "grounded from different robot poses; a relation needs the same pose epoch"
        )
    if a.space is not b.space:
        raise RelationError(
            f"{a.symbol!r} is {a.space.value} but {b.symbol!r} is {b.space.value}"
        )
    for est in (a, b):
        if est.source == "derived":
            raise RelationError(
                f"{est.symbol!r} was derived through relations; relate only anchors "
                "grounded directly (detected or placed) so no error is counted twice"
            )
    mean, j_a, j_b = GROUPS[a.space].relative(a.mean, b.mean)  # γρ = ⊖a ⊕ b
    cov = propagate([j_a, j_b], [a.cov, b.cov])  # Σρ = J_a Σ_a J_aᵀ + J_b Σ_b J_bᵀ
    prob = config.requirement(a.space).accuracy(cov)
    return Relation(a.symbol, b.symbol, mean, cov, a.epoch, max(a.time, b.time), prob)


def fuse_relation(
    mean: np.ndarray,
    cov: np.ndarray,
    observed: np.ndarray,
    noise: np.ndarray,
    space: Space = Space.SE2,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fuse an independent observation of a relation into it (Kalman update).

    Used for the eye-in-hand correction: during manipulation the hand camera observes
    the target relative to the reference directly, with noise ``R`` independent of
    the relation's own error. Broadcasts over leading axes (the Monte Carlo runs).

    Args:
        mean: Relation mean(s), ``(..., 3)`` or ``(..., 4, 4)``.
        cov: Relation covariance(s) ``P``, ``(..., d, d)``.
        observed: Observed relative pose(s) ``z``.
        noise: Observation covariance(s) ``R``.
        space: The pose space.

    Returns:
        ``(mean', P', d²)``: the refined relation and the innovation's squared
        Mahalanobis distance (for gating).

    >>> m, p, _ = fuse_relation(np.zeros(3), np.eye(3), np.ones(3), np.eye(3))
    >>> m.tolist(), np.diag(p).tolist()
    ([0.5, 0.5, 0.5], [0.5, 0.5, 0.5])
    """
    group = GROUPS[space]
    cov = np.asarray(cov, dtype=float)
    nu = group.difference(mean, observed)  # ν = z ⊟ m
    s = cov + noise  # S = P + R
    d2 = np.einsum("...i,...i->...", nu, np.linalg.solve(s, nu[..., None])[..., 0])
    gain = np.swapaxes(np.linalg.solve(s, cov), -1, -2)  # K = P S⁻¹ (S, P symmetric)
    new_mean = group.retract(mean, np.einsum("...ij,...j->...i", gain, nu))  # m ⊞ K ν
    eye_k = np.eye(group.dim) - gain
    new_cov = propagate([eye_k, gain], [cov, noise])  # Joseph: (I−K)P(I−K)ᵀ + K R Kᵀ
    return new_mean, new_cov, d2
