"""The scenarios ``anchorplan run`` knows: one record each, registered in one mapping.

A scenario is one folder here (``executor/scenarios/<name>/``: its record in
``__init__.py``, its skills, extension, metrics and experiments beside it) and one
line in :data:`REGISTERED`, the entry point of its record. Importing this module
loads neither the simulator nor the planner: the records name their heavy parts
by entry point (see :mod:`executor.scenario`). Only the command line and the
tests look scenarios up here; the runner, the reports and the experiments are
handed the records.

>>> scenario("suitcase").world
'worlds.suitcase:SuitcaseWorld'
>>> scenario("kitchen")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
executor.errors.SetupError: unknown scenario 'kitchen'; known: suitcase, ...
"""

from __future__ import annotations

from executor.errors import SetupError
from executor.scenario import Scenario, load

#: The registered scenarios, one line each: the entry point of its record, in the
#: order they are listed and reported.
REGISTERED: tuple[str, ...] = (
    "executor.scenarios.suitcase:SCENARIO",
    "executor.scenarios.coffee:SCENARIO",
    "executor.scenarios.library:SCENARIO",
    "executor.scenarios.traffic:SCENARIO",
)

#: Scenario name -> its record, in the order of :data:`REGISTERED`.
SCENARIOS: dict[str, Scenario] = {}


def register(entry: str | Scenario) -> Scenario:
    """Add a scenario's record (or the entry point of one) to :data:`SCENARIOS`.

    Raises:
        ValueError: If the entry point does not name a :class:`Scenario`, or a
            scenario of that name is registered already.
    """
    record = load(entry) if isinstance(entry, str) else entry
    if not isinstance(record, Scenario):
        raise ValueError(f"{entry!r} is not a scenario record")
    if record.name in SCENARIOS:
        raise ValueError(f"a scenario {record.name!r} is registered already")
    SCENARIOS[record.name] = record
    return record


for _entry in REGISTERED:
    register(_entry)


def scenario(name: str) -> Scenario:
    """Return the record of scenario ``name``.

    Raises:
        SetupError: If no scenario has that name, listing the known ones.
    """
    spec = SCENARIOS.get(name)
    if spec is None:
        raise SetupError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
    return spec
