"""Every registered scenario's world: the world contract, its tables, honest percepts.

The list of worlds comes from the registry: a scenario added with its own world
(a factory in its folder) is checked here without another edit.
"""

import dataclasses

import pytest

from executor.scenarios import SCENARIOS
from worlds import CameraRequest, NoseRequest, Scenario, check_world


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_every_scenario_world_passes_the_contract_check(name: str) -> None:
    check_world(SCENARIOS[name].make_world(seed=3), seed=3)


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_every_scenario_world_exposes_its_grounding_and_descriptions(name: str) -> None:
    with SCENARIOS[name].make_world(seed=0) as world:
        assert isinstance(world, Scenario)
        table, described = world.grounding(), world.descriptions()
        names = set(world.object_names())
    assert set(described) <= names
    for symbol, description in described.items():
        assert description["type"] in table, symbol
        assert isinstance(description["predicates"], frozenset)
        assert description["predicates"] <= set(table[description["type"]]), symbol
    for entries in table.values():
        for entry in entries.values():
            assert {"attribute", "membership", "params"} <= set(entry)


def _body_ids(world) -> set[int]:
    return {o.body for o in world._objects.values()} | {
        o.label for o in world._objects.values() if o.label is not None
    }


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_no_percept_field_holds_a_body_id_or_an_object_name(name: str) -> None:
    with SCENARIOS[name].make_world(seed=2) as world:
        names = set(world.object_names()) - set(world.categories)
        bodies = _body_ids(world)
        percepts = [p for c in world.categories for p in world.sense(CameraRequest(c))]
        if world.robot_config.nose_offset is not None:
            percepts += world.sense(NoseRequest())
    assert percepts
    for percept in percepts:
        for f in dataclasses.fields(percept):
            value = getattr(percept, f.name)
            if isinstance(value, str):
                assert value not in names, f.name
            if isinstance(value, int) and not isinstance(value, bool):
                assert value not in bodies, f.name
        for key, value in percept.attributes.items():
            assert key not in names
            assert isinstance(value, float)


def test_an_unexpected_world_parameter_is_bad_input() -> None:
    with pytest.raises(ValueError, match="invalid parameters for world 'suitcase'"):
        SCENARIOS["suitcase"].make_world(colour="red")
