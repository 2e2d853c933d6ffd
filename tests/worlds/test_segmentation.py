"""The pixel segmenter on scripted scenes: the faults a pixel segmenter makes by itself.

Each scene is a custom world rendered once; the segmenter sees its colour and
depth only, and the test compares its regions with the renderer's id buffer.
"""

from __future__ import annotations

import numpy as np

import worlds
from worlds.camera import Frame
from worlds.custom import CustomWorld, box, cylinder
from worlds.layout import Layout, Placed, Scenery
from worlds.segmentation import Segmentation, SegmenterConfig, segment

FLOOR = Scenery((3.0, 3.0, 0.01), (1.5, 0.0, -0.01), (0.6, 0.6, 0.55, 1.0))
ROBOT = worlds.RobotConfig(camera_pitch_deg=-20.0, nose_offset=None)
WHITE = (0.92, 0.92, 0.9, 1.0)


def _frame(*objects: Placed) -> tuple[Frame, dict[str, int], worlds.CameraConfig]:
    world = CustomWorld(Layout(objects, (FLOOR,)), robot=ROBOT, seed=0)
    with world:
        frame = world.head_frame(segmentation=True)
        bodies = {name: o.body for name, o in world._objects.items()}
        return frame, bodies, world.camera_config


def _segment(frame: Frame, config: worlds.CameraConfig) -> Segmentation:
    return segment(
        frame.rgb,
        frame.depth,
        frame.eye,
        frame.basis,
        config.fov_deg,
        config.far,
        config=SegmenterConfig(min_pixels=config.min_pixels),
    )


def _regions(frame: Frame, config: worlds.CameraConfig) -> np.ndarray:
    return _segment(frame, config).labels


def _cover(labels: np.ndarray, frame: Frame, body: int) -> dict[int, float]:
    """Return region -> share of the body's pixels it holds."""
    assert frame.seg is not None
    mine = (frame.seg & 0xFFFFFF) == body
    regions, counts = np.unique(labels[mine & (labels >= 0)], return_counts=True)
    return {int(r): c / mine.sum() for r, c in zip(regions, counts, strict=True)}


def test_touching_look_alikes_merge() -> None:
    a = box("a", "crate", (0.3, 0.3, 0.3), WHITE)
    b = box("b", "crate", (0.3, 0.3, 0.3), WHITE)
    frame, bodies, config = _frame(Placed(a, 2.0, 0.15), Placed(b, 2.0, -0.15))
    labels = _regions(frame, config)
    main_a = max(_cover(labels, frame, bodies["a"]).items(), key=lambda kv: kv[1])
    main_b = max(_cover(labels, frame, bodies["b"]).items(), key=lambda kv: kv[1])
    assert main_a[0] == main_b[0]  # one region for both
    assert main_a[1] > 0.9 and main_b[1] > 0.9


def test_look_alikes_apart_stay_apart() -> None:
    a = box("a", "crate", (0.3, 0.3, 0.3), WHITE)
    b = box("b", "crate", (0.3, 0.3, 0.3), WHITE)
    frame, bodies, config = _frame(Placed(a, 2.0, 0.3), Placed(b, 2.0, -0.3))
    labels = _regions(frame, config)
    main_a = max(_cover(labels, frame, bodies["a"]).items(), key=lambda kv: kv[1])
    main_b = max(_cover(labels, frame, bodies["b"]).items(), key=lambda kv: kv[1])
    assert main_a[0] != main_b[0]
    assert main_a[1] > 0.9 and main_b[1] > 0.9


def test_an_occluder_splits_an_object() -> None:
    crate = box("crate", "crate", (0.2, 0.8, 0.4), (0.1, 0.3, 0.8, 1.0))
    pole = cylinder("pole", "pole", 0.03, 0.9, (0.8, 0.2, 0.1, 1.0))
    frame, bodies, config = _frame(Placed(crate, 2.5, 0.0), Placed(pole, 1.5, 0.0))
    labels = _regions(frame, config)
    parts = [share for share in _cover(labels, frame, bodies["crate"]).values()]
    assert sum(share > 0.25 for share in parts) == 2  # two large parts


def test_a_thin_object_stays_whole() -> None:
    pole = cylinder("pole", "pole", 0.008, 0.8, (0.8, 0.2, 0.1, 1.0))
    frame, bodies, config = _frame(Placed(pole, 1.5, 0.0))
    assert frame.seg is not None
    width = np.count_nonzero(((frame.seg & 0xFFFFFF) == bodies["pole"]).any(axis=0))
    assert width <= 4  # a few pixels wide
    labels = _regions(frame, config)
    assert max(_cover(labels, frame, bodies["pole"]).values()) > 0.8


def test_an_object_at_the_image_border_is_a_region_touching_it() -> None:
    crate = box("crate", "crate", (0.3, 0.3, 0.3), (0.1, 0.6, 0.2, 1.0))
    frame, bodies, config = _frame(Placed(crate, 1.6, 1.2))  # cut by the left edge
    assert frame.seg is not None
    mine = (frame.seg & 0xFFFFFF) == bodies["crate"]
    assert mine[:, 0].any()
    labels = _regions(frame, config)
    region, share = max(
        _cover(labels, frame, bodies["crate"]).items(), key=lambda kv: kv[1]
    )
    assert share > 0.9
    assert (labels[:, 0] == region).any()


def test_an_object_on_the_floor_is_cut_from_it_at_the_crease() -> None:
    # Same colour as the floor: only the geometry (crease, depth jump) cuts.
    crate = box("crate", "crate", (0.3, 0.3, 0.3), (0.6, 0.6, 0.55, 1.0))
    frame, bodies, config = _frame(Placed(crate, 2.0, 0.0))
    labels = _regions(frame, config)
    region, share = max(
        _cover(labels, frame, bodies["crate"]).items(), key=lambda kv: kv[1]
    )
    assert share > 0.8
    assert frame.seg is not None
    floor = (frame.seg & 0xFFFFFF) != bodies["crate"]
    assert np.mean(labels[floor] == region) < 0.01


def test_region_counts_and_boxes_are_those_of_the_labels() -> None:
    a = box("a", "crate", (0.3, 0.3, 0.3), WHITE)
    pole = cylinder("pole", "pole", 0.03, 0.9, (0.8, 0.2, 0.1, 1.0))
    frame, _, config = _frame(Placed(a, 2.0, 0.4), Placed(pole, 1.5, 0.0))
    seg = _segment(frame, config)
    assert seg.count >= 3 and seg.labels.max() == seg.count - 1
    assert seg.pixels.tolist() == np.bincount(seg.labels[seg.labels >= 0]).tolist()
    for k in range(seg.count):
        rows, cols = np.nonzero(seg.labels == k)
        assert seg.bbox[k].tolist() == [cols.min(), rows.min(), cols.max(), rows.max()]
