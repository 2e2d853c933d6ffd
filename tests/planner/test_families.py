"""One regression row per family of the shared benchmark set: solved and validated.

The fast rows (a small instance of every family, and wumpus10 in both domains, the smallest
wumpus the information-directed sensing is needed for) run with the suite; the largest
wumpus and cloghuge, each within the bench's 60 s on the development machine, with
``--slow``. ``anchorplan bench planner`` prints the same rows (its default selection).
"""

from __future__ import annotations

import pytest

from planner.bench import bench_one

from .cases import BENCH

# (domain file, problem file) in the shared set, as its INDEX.md names them.
FAST = {
    "blocks/blocks2": ("blocks/blocks2/d.pddl", "blocks/blocks2/p.pddl"),
    "clog/clog5": ("clog/clog5/d.pddl", "clog/clog5/p.pddl"),
    "colorballs/colorballs-02-2": (
        "colorballs/colorballs-02-2/d.pddl",
        "colorballs/colorballs-02-2/p.pddl",
    ),
    "ctp/p5": ("ctp/domain.pddl", "ctp/chain/p5.pddl"),
    "doors/doors5": ("doors/doors5/d.pddl", "doors/doors5/p.pddl"),
    "doors-prp/n05-clg": ("doors-prp/domain-clg.pddl", "doors-prp/problems/n05-clg.pddl"),
    "ebtcs/ebtcs-10": ("ebtcs/ebtcs-10/d.pddl", "ebtcs/ebtcs-10/p.pddl"),
    "elog/elog5": ("elog/elog5/domain.pddl", "elog/elog5/pfile5"),
    "localize/localize3": ("localize/localize3/d.pddl", "localize/localize3/p.pddl"),
    "medpks/medpks010": ("medpks/medpks010/d.pddl", "medpks/medpks010/p.pddl"),
    "rocksample/RockSample4-2": (
        "rocksample/RockSample4-2/d.pddl",
        "rocksample/RockSample4-2/p.pddl",
    ),
    "unix/unix1": ("unix/unix1/d.pddl", "unix/unix1/p.pddl"),
    "wumpus/wumpus05": ("wumpus/wumpus05/d.pddl", "wumpus/wumpus05/p.pddl"),
    "wumpus/wumpus10": ("wumpus/wumpus10/d.pddl", "wumpus/wumpus10/p.pddl"),
    "wumpus/wumpus10 (d-dead)": ("wumpus/wumpus10/d-dead.pddl", "wumpus/wumpus10/p.pddl"),
}
# Planned without any engine call: the greedy search and the one-package-at-a-time plans
# (cloghuge), the information-directed sensing positions (wumpus).
SLOW = {
    "clog/cloghuge": ("clog/cloghuge/d.pddl", "clog/cloghuge/p.pddl"),
    "wumpus/wumpus15": ("wumpus/wumpus15/d.pddl", "wumpus/wumpus15/p.pddl"),
    "wumpus/wumpus20 (d-dead)": ("wumpus/wumpus20/d-dead.pddl", "wumpus/wumpus20/p.pddl"),
    "wumpus/wumpus25": ("wumpus/wumpus25/d.pddl", "wumpus/wumpus25/p.pddl"),
    "wumpus/wumpus25 (d-dead)": ("wumpus/wumpus25/d-dead.pddl", "wumpus/wumpus25/p.pddl"),
}

pytestmark = pytest.mark.skipif(
    not (BENCH / "INDEX.md").is_file(), reason="no shared benchmark set"
)


def _row(name: str, files: tuple[str, str]):  # type: ignore[no-untyped-def]
    row = bench_one(name, BENCH / files[0], BENCH / files[1], "fast-downward", 120.0)
    assert row.solved, f"{name}: {row.status} {row.message}"
    assert row.validated, f"{name}: the plan is not valid"
    return row


@pytest.mark.parametrize("name", sorted(FAST))
def test_a_small_instance_of_every_family_is_solved_and_validated(name: str) -> None:
    _row(name, FAST[name])


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SLOW))
def test_the_largest_wumpus_and_cloghuge_are_solved_and_validated(name: str) -> None:
    row = _row(name, SLOW[name])
    assert row.classical_calls == 0  # every classical query answered in this process
