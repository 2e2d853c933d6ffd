"""The pixel detector's percept path reads no id buffer and no body id.

Every registered world runs its head camera (each class) and its hand camera
with ``detector="pixels"`` while two watches are on: the id buffer of every
rendered frame is an array that records which module touches it, and the
world's object table (bodies, label bodies, true poses) records which function
reads it. Only the evaluators (the traffic world's percept-source record, the library
world's record of what each hand-camera image showed, the coffee world's record
of the cups each head-camera image's percepts were) and the oracle detector may
read either.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest

import worlds
import worlds.camera_sensing as world_module
from worlds.contract import CameraRequest, HandCameraRequest
from worlds.geometry import Pose2D

#: Who may read the id buffer or the object table during ``sense``: the oracle,
#: its faults, the simulated person (worlds.disturbances) and the evaluators.
ALLOWED_MODULES = {"worlds.oracle", "worlds.detector_faults", "worlds.disturbances"}
ALLOWED_FUNCTIONS = {
    ("worlds.traffic.scenario", "_acquired"),
    ("worlds.library.scenario", "_hand_acquired"),
    ("worlds.library.scenario", "_hand_detected"),
    ("worlds.coffee.scenario", "_head_detected"),
}

READS: list[tuple[str, str]] = []


def _caller() -> tuple[str, str]:
    frame = sys._getframe(2)
    while frame.f_globals.get("__name__", "").startswith(("numpy", __name__)):
        frame = frame.f_back  # type: ignore[assignment]
    return frame.f_globals.get("__name__", "?"), frame.f_code.co_name


class WatchedIds(np.ndarray):
    """An id buffer that records every module that computes with it."""

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):  # noqa: D105
        READS.append(_caller())
        args = [np.asarray(x) if isinstance(x, WatchedIds) else x for x in inputs]
        return getattr(ufunc, method)(*args, **kwargs)

    def __getitem__(self, key):  # noqa: D105
        READS.append(_caller())
        return np.asarray(self)[key]

    def __array_function__(self, func, types, args, kwargs):  # noqa: D105
        READS.append(_caller())
        plain = [np.asarray(a) if isinstance(a, WatchedIds) else a for a in args]
        return func(*plain, **kwargs)


class WatchedObjects(dict):
    """The world's object table, recording every function that reads it."""

    def _note(self) -> None:
        READS.append(_caller())

    def __getitem__(self, key):  # noqa: D105
        self._note()
        return super().__getitem__(key)

    def __iter__(self) -> Iterator:  # noqa: D105
        self._note()
        return super().__iter__()

    def values(self):  # noqa: D102
        self._note()
        return super().values()

    def items(self):  # noqa: D102
        self._note()
        return super().items()

    def get(self, key, default=None):  # noqa: D102
        self._note()
        return super().get(key, default)


def _watched_render(original):
    def render(*args, **kwargs):
        frame = original(*args, **kwargs)
        if frame.seg is None:
            return frame
        return replace(frame, seg=frame.seg.view(WatchedIds))

    return render


WORLD_PARAMS = {"library": {"n": 4}}


@pytest.mark.parametrize("name", sorted(worlds.WORLDS))
def test_pixel_percept_path_reads_no_ids(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(world_module, "render", _watched_render(world_module.render))
    world = worlds.make_world(
        name, seed=3, detector="pixels", **WORLD_PARAMS.get(name, {})
    )
    with world:
        graspable = [
            (o.spec.category, o.position)
            for o in world._objects.values()
            if o.spec.graspable
        ]
        world._objects = WatchedObjects(world._objects)
        READS.clear()
        seen = 0
        for category in world.categories:
            seen += len(world.sense(CameraRequest(category)))
        for category, position in graspable[:1]:
            # Stand 0.6 m before it (a move, not a read of the object table).
            world._truth = world._belief = Pose2D(position[0] - 0.6, position[1], 0.0)
            local = world._truth.to_frame(np.asarray([position]))[0]
            seen += len(world.sense(HandCameraRequest(category, tuple(local))))
        reads = list(READS)
    assert seen > 0, "the pixel detector saw nothing: the test would be vacuous"
    bad = sorted(
        {
            (module, function)
            for module, function in reads
            if module not in ALLOWED_MODULES
            and (module, function) not in ALLOWED_FUNCTIONS
        }
    )
    assert not bad, f"the percept path read ids or bodies in {bad}"


def test_the_watch_catches_the_oracle(monkeypatch: pytest.MonkeyPatch) -> None:
    """The same watch sees the oracle read the id buffer and the object table."""
    monkeypatch.setattr(world_module, "render", _watched_render(world_module.render))
    with worlds.make_world("coffee", seed=3, detector="oracle") as world:
        world._objects = WatchedObjects(world._objects)
        READS.clear()
        world.sense(CameraRequest("cup"))
        modules = {module for module, _ in READS}
    assert "worlds.oracle" in modules
    assert "worlds.camera_sensing" in modules  # _targets: true classes and bodies
