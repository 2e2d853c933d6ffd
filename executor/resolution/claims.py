"""Where other symbols' anchors place their objects: a look-alike there is taken.

Look-alikes are told apart by where they are. Every new image has new percept
ids, so a percept lying where another symbol's anchor places its object is that
object, compared by position: the percept is *claimed*, and not anchored to a
second symbol. A claim is the planar χ² gate of the anchor's position
(:func:`executor.resolution.priors.near_prior`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence

import numpy as np

import anchoring
from executor.resolution.priors import MOVED_STD, near_prior, position_covariance


def claims(
    anchors: Mapping[str, anchoring.Anchor],
    types: Mapping[str, str],
    category: str,
    *,
    skip: Collection[str] = (),
    obsolete_only: bool = False,
    near: Sequence[np.ndarray] = (),
) -> list[anchoring.SpatialPrior]:
    """Return the claims of the anchors of ``category`` (in the anchors' order).

    Args:
        anchors: Symbol -> anchor (the manager's).
        types: Symbol -> object type.
        category: The class of the percepts to be claimed.
        skip: Symbols that claim nothing (the symbol itself; objects the robot
            moved since, whose last position is stale).
        obsolete_only: Only obsolete anchors claim (a live anchor tracks its
            own object).
        near: Planar points an anchor within :data:`MOVED_STD` of claims nothing
            from: both denote one object.
    """
    out = []
    for symbol, anchor in anchors.items():
        if symbol in skip or types.get(symbol) != category:
            continue
        if obsolete_only and anchor.status is not anchoring.AnchorStatus.OBSOLETE:
            continue
        claim = near_prior(anchor)
        if claim is None:
            continue
        if any(np.hypot(*(claim.mean - here)) < MOVED_STD for here in near):
            continue
        out.append(claim)
    return out


def outside(
    percepts: Sequence[anchoring.Percept],
    claimed: Sequence[anchoring.SpatialPrior],
    params: anchoring.FindParams,
) -> tuple[anchoring.Percept, ...]:
    """Return the percepts inside no claim's planar χ² gate (in order)."""
    if not claimed:
        return tuple(percepts)
    free = []
    for percept in percepts:
        position = percept.position()
        if position is not None:
            cov = position_covariance(percept, params)
            if any(claim.admits(position, cov) for claim in claimed):
                continue
        free.append(percept)
    return tuple(free)
