"""The segmentation faults on synthetic frames (no pybullet)."""

import numpy as np

from worlds.camera import CameraConfig, Frame, Target
from worlds.detector_faults import corrupt, merge_lookalikes, split_by_occluder
from worlds.faults import Faults
from worlds.geometry import camera_basis
from worlds.scene import ObjectSpec

CONFIG = CameraConfig(width=40, height=30, min_pixels=4)


def spec(name, rgba=(0.9, 0.9, 0.9, 1.0), category="cup"):
    return ObjectSpec(name, category, "box", (0.05, 0.05, 0.05), rgba)


def frame(seg: np.ndarray) -> Frame:
    h, w = seg.shape
    return Frame(
        np.full((h, w, 3), 100, np.uint8),
        np.full((h, w), 2.0),
        seg,
        np.array([0.0, 0.0, 1.0]),
        camera_basis(0.0, -0.3),
    )


def scene():
    """Bodies 1 and 2 side by side (touching), body 3 far right, floor 0."""
    seg = np.zeros((30, 40), dtype=np.int64)
    seg[10:20, 5:12] = 1
    seg[10:20, 12:19] = 2
    seg[10:20, 30:37] = 3
    return seg


def target(body, s):
    return Target(s, (body,), np.zeros(3), 0.0)


def test_adjacent_look_alikes_merge_and_others_do_not():
    regions = [
        target(1, spec("a")),
        target(2, spec("b")),
        target(3, spec("c")),
    ]
    merged = merge_lookalikes(scene(), regions, 1.0, np.random.default_rng(0))
    assert [r.bodies for r in merged] == [(1, 2), (3,)]
    unlike = [target(1, spec("a")), target(2, spec("b", (0.1, 0.1, 0.9, 1.0)))]
    kept = merge_lookalikes(scene(), unlike, 1.0, np.random.default_rng(0))
    assert [r.bodies for r in kept] == [(1,), (2,)]


def test_split_hides_a_strip_and_makes_a_second_region():
    body, regions, fresh = split_by_occluder(
        scene(), [target(1, spec("a"))], 1.0, np.random.default_rng(0), 50
    )
    assert [r.bodies for r in regions] == [(1,), (50,)] and fresh == 51
    row = body[15, 5:12]
    assert (row == 1).any() and (row == -1).any() and (row == 50).any()
    assert (body == 2).sum() == (scene() == 2).sum()  # other regions untouched


def test_false_positives_are_painted_on_scenery_only():
    regions = [target(1, spec("a")), target(2, spec("b"))]
    faults = Faults(false_positives=5.0)
    f, out = corrupt(
        frame(scene()), regions, [], faults, CONFIG, np.random.default_rng(1)
    )
    spurious = out[2:]
    assert spurious
    for region in spurious:
        painted = f.seg == region.bodies[0]
        assert painted.sum() >= CONFIG.min_pixels
        assert not (painted & np.isin(scene(), [1, 2])).any()
        assert (f.rgb[painted] > 150).all()  # the look-alike's white, shaded


def test_confusion_adds_regions_of_other_classes():
    other = target(3, spec("t", category="table"))
    faults = Faults(confusion=1.0)
    _, out = corrupt(
        frame(scene()), [], [other], faults, CONFIG, np.random.default_rng(0)
    )
    assert out == [other]


def test_zero_rates_draw_nothing_and_change_nothing():
    rng = np.random.default_rng(3)
    before = rng.bit_generator.state
    regions = [target(1, spec("a"))]
    f, out = corrupt(frame(scene()), regions, [], Faults(), CONFIG, rng)
    assert rng.bit_generator.state == before
    assert out == regions and (f.seg == scene()).all()
