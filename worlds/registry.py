"""The registry of worlds by name, and the one way to make one."""

from __future__ import annotations

from collections.abc import Callable

from worlds.clutter import ClutterWorld
from worlds.coffee import CoffeeWorld
from worlds.library import LibraryWorld
from worlds.suitcase import SuitcaseWorld
from worlds.traffic import TrafficWorld
from worlds.world import BulletWorld

#: World name -> its class; every entry is run through ``check_world`` by the tests.
WORLDS: dict[str, Callable[..., BulletWorld]] = {
    "suitcase": SuitcaseWorld,
    "coffee": CoffeeWorld,
    "library": LibraryWorld,
    "traffic": TrafficWorld,
    "clutter": ClutterWorld,
}


def make_world(name: str, **params: object) -> BulletWorld:
    """Create the world registered as ``name``.

    Args:
        name: A key of :data:`WORLDS`.
        **params: Keyword parameters of that world (``seed``, ``gui``, ``n``…).

    Returns:
        The world, reset with ``seed`` (default 0).

    Raises:
        ValueError: For an unknown name (the message lists the known ones) or
            invalid parameters.
    """
    if name not in WORLDS:
        raise ValueError(
            f"unknown world {name!r}; known worlds: {', '.join(sorted(WORLDS))}"
        )
    try:
        return WORLDS[name](**params)
    except TypeError as error:
        # An unexpected keyword is bad input, reported as such.
        raise ValueError(f"invalid parameters for world {name!r}: {error}") from error
