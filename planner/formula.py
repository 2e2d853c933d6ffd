"""Ground propositional formulas over atom indices, and their compilation to fast tests.

A state is a Python ``int`` used as a bit set: bit ``i`` is set when atom ``i`` holds. A
formula is a small tuple tree; :func:`compile_test` turns it into a closure ``state -> bool``,
with a two-mask fast path for conjunctions of literals (the common case in PDDL).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

Formula = tuple  # ("T",) | ("F",) | ("atom", i) | ("not", f) | ("and", fs) | ("or", fs)
Test = Callable[[int], bool]

TRUE: Formula = ("T",)
FALSE: Formula = ("F",)


def atom(index: int) -> Formula:
    """Return the formula of atom ``index``."""
    return ("atom", index)


def negate(f: Formula) -> Formula:
    """Return ``not f``, simplified.

    >>> negate(TRUE)
    ('F',)
    >>> negate(negate(atom(3)))
    ('atom', 3)
    """
    if f == TRUE:
        return FALSE
    if f == FALSE:
        return TRUE
    if f[0] == "not":
        return f[1]
    return ("not", f)


def conjoin(parts: Iterable[Formula]) -> Formula:
    """Return the conjunction of ``parts``, flattened and simplified.

    >>> conjoin([TRUE, atom(1), ("and", (atom(2),))])
    ('and', (('atom', 1), ('atom', 2)))
    >>> conjoin([atom(1), FALSE])
    ('F',)
    """
    out: list[Formula] = []
    for p in parts:
        if p == FALSE:
            return FALSE
        if p == TRUE:
            continue
        if p[0] == "and":
            out.extend(p[1])
        else:
            out.append(p)
    if not out:
        return TRUE
    if len(out) == 1:
        return out[0]
    return ("and", tuple(dict.fromkeys(out)))


def disjoin(parts: Iterable[Formula]) -> Formula:
    """Return the disjunction of ``parts``, flattened and simplified.

    >>> disjoin([FALSE, atom(1)])
    ('atom', 1)
    >>> disjoin([atom(1), TRUE])
    ('T',)
    """
    out: list[Formula] = []
    for p in parts:
        if p == TRUE:
            return TRUE
        if p == FALSE:
            continue
        if p[0] == "or":
            out.extend(p[1])
        else:
            out.append(p)
    if not out:
        return FALSE
    if len(out) == 1:
        return out[0]
    return ("or", tuple(dict.fromkeys(out)))


def atoms_of(f: Formula) -> frozenset[int]:
    """Return every atom index mentioned in ``f``.

    >>> sorted(atoms_of(("or", (atom(1), negate(atom(4))))))
    [1, 4]
    """
    tag = f[0]
    if tag == "atom":
        return frozenset((f[1],))
    if tag == "not":
        return atoms_of(f[1])
    if tag in ("and", "or"):
        out: set[int] = set()
        for g in f[1]:
            out |= atoms_of(g)
        return frozenset(out)
    return frozenset()


def literal_masks(f: Formula) -> tuple[int, int] | None:
    """Return (positive mask, negative mask) if ``f`` is a conjunction of literals.

    >>> literal_masks(("and", (atom(0), negate(atom(2)))))
    (1, 4)
    >>> literal_masks(("or", (atom(0), atom(1)))) is None
    True
    """
    parts = f[1] if f[0] == "and" else (f,)
    pos = neg = 0
    for p in parts:
        if p == TRUE:
            continue
        if p[0] == "atom":
            pos |= 1 << p[1]
        elif p[0] == "not" and p[1][0] == "atom":
            neg |= 1 << p[1][1]
        else:
            return None
    return pos, neg


def assign(f: Formula, fixed: int, state: int) -> Formula:
    """Return ``f`` with the atoms of ``fixed`` (a mask) replaced by their value in ``state``.

    >>> assign(("and", (atom(0), atom(1))), 0b01, 0b01)
    ('atom', 1)
    >>> assign(("and", (atom(0), atom(1))), 0b01, 0b00)
    ('F',)
    """
    tag = f[0]
    if tag == "atom":
        if fixed >> f[1] & 1:
            return TRUE if state >> f[1] & 1 else FALSE
        return f
    if tag == "not":
        return negate(assign(f[1], fixed, state))
    if tag == "and":
        return conjoin(assign(g, fixed, state) for g in f[1])
    if tag == "or":
        return disjoin(assign(g, fixed, state) for g in f[1])
    return f


def evaluate(f: Formula, state: int) -> bool:
    """Evaluate ``f`` on ``state`` (slow path; :func:`compile_test` is faster).

    >>> evaluate(("and", (atom(0), negate(atom(1)))), 0b01)
    True
    """
    tag = f[0]
    if tag == "atom":
        return bool(state >> f[1] & 1)
    if tag == "T":
        return True
    if tag == "F":
        return False
    if tag == "not":
        return not evaluate(f[1], state)
    if tag == "and":
        return all(evaluate(g, state) for g in f[1])
    return any(evaluate(g, state) for g in f[1])


def compile_test(f: Formula) -> Test:
    """Compile ``f`` into a closure ``state -> bool``.

    >>> test = compile_test(("and", (atom(0), negate(atom(1)))))
    >>> test(0b01), test(0b11)
    (True, False)
    """
    if f == TRUE:
        return lambda s: True
    if f == FALSE:
        return lambda s: False
    masks = literal_masks(f)
    if masks is not None:
        pos, neg = masks
        if not neg:
            return lambda s: s & pos == pos
        return lambda s: s & pos == pos and not s & neg
    if f[0] == "not":
        inner = compile_test(f[1])
        return lambda s: not inner(s)
    subs = tuple(compile_test(g) for g in f[1])
    if f[0] == "and":
        return lambda s: all(t(s) for t in subs)
    return lambda s: any(t(s) for t in subs)
