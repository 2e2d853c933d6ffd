"""The scenarios ``anchorplan run`` knows: one record each, registered in one mapping.

A scenario is one folder here (``executor/scenarios/<name>/``: its record in
``__init__.py``, its skills, extension, metrics and experiments beside it) and one
line below. Importing this module loads neither the simulator nor the planner: the
records name their heavy parts by entry point (see :mod:`executor.scenario`).

>>> list(SCENARIOS)
['suitcase', 'coffee', 'library', 'traffic']
"""

from __future__ import annotations

from executor.errors import SetupError
from executor.scenario import Scenario
from executor.scenarios.coffee import SCENARIO as COFFEE
from executor.scenarios.library import SCENARIO as LIBRARY
from executor.scenarios.suitcase import SCENARIO as SUITCASE
from executor.scenarios.traffic import SCENARIO as TRAFFIC

#: Scenario name -> its record, in the order they are listed and reported.
SCENARIOS: dict[str, Scenario] = {
    s.name: s for s in (SUITCASE, COFFEE, LIBRARY, TRAFFIC)
}


def scenario(name: str) -> Scenario:
    """Return the record of scenario ``name``.

    Raises:
        SetupError: If no scenario has that name, listing the known ones.
    """
    spec = SCENARIOS.get(name)
    if spec is None:
        raise SetupError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
    return spec
