import pytest

import worlds
from worlds import WORLDS, check_world, make_world


@pytest.mark.parametrize("name", sorted(WORLDS))
def test_every_world_passes_the_contract_check(name: str) -> None:
    check_world(make_world(name, seed=3), seed=3)


def test_unknown_world_lists_the_known_ones() -> None:
    with pytest.raises(ValueError, match="known worlds: clutter, coffee, library"):
        make_world("kitchen")


def test_unexpected_parameter_is_bad_input() -> None:
    with pytest.raises(ValueError, match="invalid parameters for world 'suitcase'"):
        make_world("suitcase", colour="red")


def test_a_closed_world_refuses_to_sense() -> None:
    world = make_world("coffee", seed=0)
    world.close()
    with pytest.raises(RuntimeError, match="closed"):
        world.sense(worlds.CameraRequest("cup"))


def test_context_manager_closes() -> None:
    with make_world("clutter", n=2, seed=0) as world:
        assert world.sense(worlds.CameraRequest("thing"))
    with pytest.raises(RuntimeError, match="closed"):
        world.pose_belief()


@pytest.mark.parametrize("seed", [-1, "one"])
def test_a_bad_seed_is_rejected_before_anything_starts(seed) -> None:
    import pybullet as p

    before = sum(p.isConnected(physicsClientId=c) for c in range(16))
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        make_world("coffee", seed=seed)
    assert sum(p.isConnected(physicsClientId=c) for c in range(16)) == before
