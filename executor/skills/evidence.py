"""What one reading says of an atom beyond its truth value: its degree, or nothing.

A sensing skill reports each observed atom's truth value; comparing candidates
(``executor.verification.comparison``) also needs the degree a reading gave it, undecided
ones too, and whether the reading found nothing to sense there at all.
"""

from __future__ import annotations

import math

import numpy as np

import anchoring
from executor.symbols import SymbolTable


def evidence_of(
    atom: str, percept: anchoring.Percept, table: SymbolTable
) -> tuple[float, bool]:
    """Return the reading's degree of a unary ``atom`` and whether it sensed nothing.

    The degree is the grounding's evidence (a learned smell's probability,
    undecided readings included; NaN where its gates reject the reading); a
    grounding without that distinction gives its degree. The flag is a learned
    smell's clean air: nothing odorous where the reading was taken.
    """
    predicate, *args = atom.split()
    grounding = table.grounding.lookup(predicate, table.types.get(args[0]))
    value = percept.attributes.get(grounding.attribute)
    if value is None or isinstance(value, str):
        return math.nan, False
    membership = grounding.membership
    evidence = getattr(membership, "evidence", None)
    if evidence is None:
        return grounding.degree(value), False
    values = grounding.select(np.asarray(value, dtype=float)[None, ...])
    clean_air = getattr(membership, "clean_air", None)
    nothing = bool(clean_air(values)[0]) if clean_air is not None else False
    return float(evidence(values)[0]), nothing
