"""Where other symbols' anchors place their objects: a look-alike there is taken.

Look-alikes are told apart by where they are. Every new image has new percept
ids, so a percept lying where another symbol's anchor places its object is that
object, compared by position: the percept is *claimed*, and not anchored to a
second symbol. A claim is the planar χ² gate of the anchor's position
(:func:`executor.resolution.priors.near_prior`). A claim is on look-alikes
only: a percept the symbol looked for fits better than the claimant (the green
box beside the red box's anchor) is not claimed (:func:`partition`'s ``keeps``).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

import anchoring
from executor.resolution.priors import MOVED_STD, near_prior, position_covariance


@dataclass(frozen=True, slots=True)
class Claim:
    """Where another symbol's anchor places its object.

    Attributes:
        symbol: The claimant.
        gate: The planar gate of its anchor's position.
    """

    symbol: str
    gate: anchoring.SpatialPrior


@dataclass(frozen=True, slots=True)
class LeftOut:
    """A percept left out because another symbol's anchor claims it.

    Attributes:
        percept: The percept.
        claimant: The symbol whose anchor places its object there.
    """

    percept: anchoring.Percept
    claimant: str


#: Whether a claimant keeps a percept it claims: (claimant, percept) -> bool.
Keeps = Callable[[str, anchoring.Percept], bool]


def claims(
    anchors: Mapping[str, anchoring.Anchor],
    types: Mapping[str, str],
    category: str,
    *,
    skip: Collection[str] = (),
    obsolete_only: bool = False,
    near: Sequence[np.ndarray] = (),
) -> list[Claim]:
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
        out.append(Claim(symbol, claim))
    return out


def partition(
    percepts: Sequence[anchoring.Percept],
    claimed: Sequence[Claim],
    params: anchoring.FindParams,
    keeps: Keeps | None = None,
) -> tuple[tuple[anchoring.Percept, ...], tuple[LeftOut, ...]]:
    """Return the percepts no claim holds, and those left out with their claimant.

    A percept inside a claim's planar χ² gate is left out, unless ``keeps`` says
    the claimant does not keep it (None: every claimant keeps what its gate
    holds).
    """
    if not claimed:
        return tuple(percepts), ()
    free, left = [], []
    for percept in percepts:
        position = percept.position()
        claimant = None
        if position is not None:
            cov = position_covariance(percept, params)
            for claim in claimed:
                if claim.gate.admits(position, cov) and (
                    keeps is None or keeps(claim.symbol, percept)
                ):
                    claimant = claim.symbol
                    break
        if claimant is None:
            free.append(percept)
        else:
            left.append(LeftOut(percept, claimant))
    return tuple(free), tuple(left)


def outside(
    percepts: Sequence[anchoring.Percept],
    claimed: Sequence[Claim],
    params: anchoring.FindParams,
) -> tuple[anchoring.Percept, ...]:
    """Return the percepts inside no claim's planar χ² gate (in order)."""
    return partition(percepts, claimed, params)[0]
