"""Formulas compiled once: the atoms they read, their test and their literal masks.

The belief's queries and transitions ask about the same preconditions, goals and
conditions again and again; each formula (an interned tuple, :mod:`planner.formula`) is
compiled on first use and kept for the process.
"""

from __future__ import annotations

from planner import formula as fm
from planner.formula import Formula

_ATOMS: dict[Formula, int] = {}
_TESTS: dict[Formula, fm.Test] = {}
_LITERALS: dict[Formula, tuple[int, int] | None] = {}


def atoms_mask(f: Formula) -> int:
    """Return the atoms ``f`` reads (bit mask).

    >>> atoms_mask(fm.conjoin([fm.atom(0), fm.negate(fm.atom(3))]))
    9
    """
    m = _ATOMS.get(f)
    if m is None:
        m = 0
        for a in fm.atoms_of(f):
            m |= 1 << a
        _ATOMS[f] = m
    return m


def test_of(f: Formula) -> fm.Test:
    """Return the compiled test of ``f`` (:func:`planner.formula.compile_test`)."""
    t = _TESTS.get(f)
    if t is None:
        t = _TESTS[f] = fm.compile_test(f)
    return t


def literals_of(f: Formula) -> tuple[int, int] | None:
    """Return ``f``'s literal masks (:func:`planner.formula.literal_masks`), if a conjunction."""
    if f not in _LITERALS:
        _LITERALS[f] = fm.literal_masks(f)
    return _LITERALS[f]
