"""Defined hidden atoms (wumpus's stench and breeze) kept out of the belief's factors."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.belief.derived import Definition, find_definitions
from planner.belief.factored import initial_belief, iter_worlds
from planner.belief.initial import _solve_group, world_structure
from planner.belief.progression import progress, split
from planner.belief.queries import known, known_applicable, satisfying
from planner.formula import compile_test
from planner.grounding.ground import ground
from planner.reading.pddl import read_problem

from ..cases import BENCH

WUMPUS = BENCH / "wumpus"

pytestmark = pytest.mark.skipif(
    not WUMPUS.is_dir(), reason="the shared benchmark set is not here"
)


def wumpus(n: str, domain: str = "d.pddl"):
    return ground(read_problem(WUMPUS / n / domain, WUMPUS / n / "p.pddl"))


@pytest.fixture(scope="module")
def w05():
    return wumpus("wumpus05")


def test_stench_and_breeze_are_definitions_and_the_diagonals_the_factors(w05):
    definitions, kept = find_definitions(w05)
    labels = {w05.atom_label(d.atom).split()[0] for d in definitions.items}
    assert labels == {"stench", "breeze"}
    assert len(definitions.items) == 20
    components, _ = world_structure(w05)
    assert sorted(len(c) for c in components) == [6, 6, 6]  # one per diagonal
    assert len(kept) < len(w05.disjunctions)


def test_the_worlds_are_those_of_all_constraints_enumerated_jointly(w05):
    cons = [("oneof", c) for c in w05.oneof] + [("or", c) for c in w05.disjunctions]
    joint = {w05.init | m for m in _solve_group(list(w05.hidden), cons, 1 << 17)}
    assert set(iter_worlds(w05)) == joint and len(joint) == 216


def test_wumpus25_has_6_to_the_23_worlds_in_23_factors():
    task = wumpus("wumpus25")
    belief = initial_belief(task)
    assert belief.count == 6**23
    assert len(belief.factors) == 23
    assert belief.lazy and belief.lazy & belief.free == belief.lazy


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.lists(st.integers(0, 10_000), max_size=10))
def test_lazy_atoms_give_the_same_belief_as_the_listed_worlds(choices):
    task = W05
    belief = initial_belief(task)
    states = set(iter_worlds(task))
    useful = [a for a in task.actions if a.name != "grab"]
    for choice in choices:
        assert set(belief) == states and belief.count == len(states)
        for s in states:
            assert s in belief
        for f in (task.goal, *(a.pre for a in useful[:12])):
            test = compile_test(f)
            assert known(belief, f) == all(test(s) for s in states)
            assert satisfying(belief, f) == sum(test(s) for s in states)
        applicable = [a for a in useful if known_applicable(a, belief)]
        action = applicable[choice % len(applicable)]
        if action.is_sensing:
            parts = split(action, belief)
            key = sorted(parts)[choice % len(parts)]
            belief = parts[key]
            states = {
                s
                for s in states
                if tuple(bool(s >> a & 1) for a in action.observes) == key
            }
        else:
            belief = progress(action, belief)
            states = {action.apply(s) for s in states}
    assert set(belief) == states
    mask = sum(1 << a for a in task.hidden[: len(task.hidden) // 2])
    projected = belief.project(mask)
    for s in states:
        found = projected.matching(s, mask)
        assert found is not None and found in projected
        assert (found ^ s) & mask == 0


W05 = wumpus("wumpus05") if WUMPUS.is_dir() else None


def test_a_definition_checks_what_it_reads():
    with pytest.raises(ValueError, match="at least one"):
        Definition(atom=1, pos=0, neg=0, negated=False)
    with pytest.raises(ValueError, match="its own atom"):
        Definition(atom=1, pos=0b10, neg=0, negated=False)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.sets(st.integers(0, 7), min_size=1, max_size=8), min_size=1, max_size=3
    ),
    st.integers(0, 2**9 - 1),
    st.integers(0, 2**9 - 1),
    st.integers(0, 2**9 - 1),
    st.booleans(),
)
def test_settle_finds_a_definition_constant_exactly_when_it_is(
    factor_values, known, pos, neg, negated
):
    from itertools import product

    from planner.belief.derived import Definitions
    from planner.belief.factor import Factor
    from planner.belief.factored import settle

    # Factors over disjoint 3-atom blocks (atoms 0-8), values given as 3-bit patterns;
    # the defined atom is 9 and reads any of atoms 0-8 (pos and neg disjoint).
    factors = []
    for k, values in enumerate(factor_values):
        shifted = frozenset(v << 3 * k for v in values)
        mask = 0
        for v in shifted:
            mask |= v
        both = [a for a in range(3 * k, 3 * k + 3) if any(v >> a & 1 for v in shifted)
                and not all(v >> a & 1 for v in shifted)]
        if not both:
            continue
        keep = sum(1 << a for a in both)
        factors.append(Factor(keep, frozenset(v & keep for v in shifted)))
    free = 0
    for f in factors:
        free |= f.mask
    known &= ~free & (2**9 - 1)
    neg &= ~pos
    if not (pos | neg):
        pos = 1
    d = Definition(atom=9, pos=pos, neg=neg, negated=negated)
    if not d.reads & free:
        return
    seen = {
        d.value(known | sum(combo)) for combo in product(*(f.values for f in factors))
    }
    defs = Definitions((d,))
    after_known, lazy = settle(known, factors, 1 << 9, defs, -1)
    if len(seen) == 1:
        assert lazy == 0 and bool(after_known >> 9 & 1) == seen.pop()
    else:
        assert lazy == 1 << 9 and not after_known >> 9 & 1
