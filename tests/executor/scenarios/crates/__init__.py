"""A scenario added the way the README says, kept in the tests (not shipped).

Its world (``world.py``: a ``CustomWorld`` of two crates) and PDDL are in this
folder; the record binds the domain's actions to the default skills and declares
a run option. ``tests/conftest.py`` registers it for the whole test session with
the one line a shipped scenario has in ``executor/scenarios/__init__.py``, so
every test that goes over the registry runs it too.
"""

from pathlib import Path

from executor.scenario import RunOption, Scenario

SCENARIO = Scenario(
    name="crates",
    help="drive to the crate with the white label, one of two blue crates (a test's)",
    world="tests.executor.scenarios.crates.world:crates_world",
    pddl=Path(__file__).parent,
    standoff={"crate": 1.0},
    actions={"drive-to": ("gonear", (1,)), "look-at": ("observe", (1,))},
    options={
        "marked": RunOption(
            "the crate with the label: left, right or none (default: drawn)",
            str,
            "marked",
            metavar="CRATE",
        )
    },
    truth="tests.executor.scenarios.crates.truth:truth",
)
