import dataclasses

import pytest

import worlds
from worlds import WORLDS, WorldCheckError, check_world, make_world
from worlds.clutter import ClutterWorld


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


class LeakyWorld(ClutterWorld):
    """Puts an object's name on its percepts, which the check must catch."""

    def _camera(self, category):
        return tuple(
            dataclasses.replace(p, sensor="obj0") for p in super()._camera(category)
        )


class RestlessWorld(ClutterWorld):
    """Ignores the seed, so two resets differ."""

    def reset(self, seed):
        super().reset(seed + int(self.__dict__.setdefault("_calls", 0)))
        self._calls += 1


@pytest.mark.parametrize(
    ("world_class", "message"),
    [(LeakyWorld, "sensor holds 'obj0'"), (RestlessWorld, "different percepts")],
)
def test_the_check_catches_a_broken_world(world_class, message: str) -> None:
    with pytest.raises(WorldCheckError, match=message):
        check_world(world_class(n=2, seed=0), seed=0)
