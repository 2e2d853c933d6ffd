"""A factor of a belief: the joint values of a set of atoms no other factor touches."""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Factor:
    """The joint values of a set of atoms that no other factor touches.

    Attributes:
        mask: the atoms (bit mask).
        values: the admissible joint values, each a subset of ``mask``.
    """

    mask: int
    values: frozenset[int]

    def __post_init__(self) -> None:
        if not self.values:
            raise ValueError("a factor needs at least one value")
        if any(v & ~self.mask for v in self.values):
            raise ValueError("a factor value sets bits outside its mask")

    def ordered(self) -> tuple[int, ...]:
        """Return the values in increasing order (the order ``Belief.nth`` counts in)."""
        return tuple(sorted(self.values))


def mask_of(factors: Iterable[Factor]) -> int:
    """Return the atoms of ``factors`` (bit mask)."""
    m = 0
    for f in factors:
        m |= f.mask
    return m


def merge(factors: Sequence[Factor]) -> Factor:
    """Return the product of ``factors`` as one factor."""
    if len(factors) == 1:
        return factors[0]
    values = frozenset(
        sum(combo) for combo in itertools.product(*(f.values for f in factors))
    )
    return Factor(mask_of(factors), values)
