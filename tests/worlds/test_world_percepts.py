import copy
import dataclasses
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worlds import CameraRequest, Percept, Technique, make_world
from worlds.percepts import diagonal_cov, symmetric_psd

GOOD = dict(
    percept_id=7,
    sensor="camera",
    timestamp=0.0,
    technique=Technique.MARKER,
    category="cup",
    attributes={"hue": 10.0},
    position=(1.0, 0.0, 0.5),
    position_cov=diagonal_cov((0.01, 0.01, 0.01)),
    bbox=(0, 0, 3, 4),
    shape="compact",
)


@pytest.fixture(scope="module")
def coffee():
    with make_world("coffee", seed=5) as world:
        yield world


def test_a_valid_percept_is_frozen_hashable_and_picklable() -> None:
    percept = Percept(**GOOD)
    with pytest.raises(dataclasses.FrozenInstanceError):
        percept.sensor = "nose"  # type: ignore[misc]
    with pytest.raises(TypeError):
        percept.attributes["hue"] = 0.0  # type: ignore[index]
    assert pickle.loads(pickle.dumps(percept)) == percept
    assert copy.deepcopy(percept) == percept
    assert len({percept, Percept(**GOOD)}) == 1


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"percept_id": -1}, "percept_id"),
        ({"sensor": ""}, "sensor"),
        ({"technique": "marker"}, "Technique"),
        ({"timestamp": float("nan")}, "timestamp"),
        ({"position": (0.0, float("nan"), 0.0)}, "position"),
        ({"position": (0.0, 0.0)}, "position"),
        ({"attributes": {"hue": float("inf")}}, "hue"),
        ({"attributes": {"hue": "green"}}, "hue"),
        (
            {"position_cov": ((1.0, 2.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))},
            "symmetric",
        ),
        ({"position_cov": diagonal_cov((-1.0, 1.0, 1.0))}, "semi-definite"),
        ({"position_cov": ((1.0, 0.0), (0.0, 1.0))}, "3×3"),
        ({"shape": "blob"}, "shape"),
        ({"bbox": (5, 0, 3, 4)}, "bbox"),
    ],
)
def test_invalid_percepts_are_rejected(change: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Percept(**{**GOOD, **change})


def test_percept_ids_are_fresh_every_cycle(coffee) -> None:
    first = coffee.sense(CameraRequest("cup"))
    second = coffee.sense(CameraRequest("cup"))
    ids = [p.percept_id for p in first + second]
    assert len(ids) == len(set(ids)) == 4


def test_percept_order_does_not_follow_the_bodies(coffee) -> None:
    # With ids assigned in a shuffled order, the left cup is not always the lower id.
    lefts = []
    for _ in range(12):
        a, b = sorted(coffee.sense(CameraRequest("cup")), key=lambda p: p.percept_id)
        lefts.append(a.position[1] > b.position[1])
    assert 0 < sum(lefts) < len(lefts)


def test_the_oracle_reports_the_technique_variance() -> None:
    with make_world("coffee", seed=5, detector="oracle") as coffee:
        (table,) = coffee.sense(CameraRequest("table"))
    assert table.technique is Technique.COLOUR_SEGMENTATION
    assert np.allclose(np.diag(table.position_cov), (0.001, 0.0008, 0.001))


def test_the_pixel_detector_reports_the_calibrated_covariance() -> None:
    with make_world("coffee", seed=5, detector="pixels") as coffee:
        (table,) = coffee.sense(CameraRequest("table"))
        entry = coffee._pixels.errors("camera", "table")
        noise = coffee._pixels.sensors["table"].noise
    assert table.technique is Technique.COLOUR_SEGMENTATION
    cov = np.asarray(table.position_cov)
    # A bin's estimate variances along and across the ray and vertically (its
    # view's, or its distance's), the sensor noise's on top.
    bins = [b for row in entry.views for b in row if b is not None]
    bins += [b for b in entry.bins if b is not None]
    match = [
        b
        for b in bins
        if np.trace(cov) == pytest.approx(sum(b.var) + sum(noise.position_var))
        and cov[2, 2] == pytest.approx(b.var[2] + noise.position_var[2])
    ]
    assert match


@given(st.tuples(*[st.floats(0.0, 10.0)] * 3), st.integers(0, 10**9))
def test_diagonal_covariances_are_valid_percept_covariances(variances, pid) -> None:
    percept = Percept(
        **{**GOOD, "percept_id": pid, "position_cov": diagonal_cov(variances)}
    )
    cov = np.asarray(percept.position_cov)
    assert np.allclose(cov, cov.T) and np.linalg.eigvalsh(cov).min() >= 0.0


@given(
    st.lists(st.floats(-1.0, 1.0), min_size=9, max_size=9),
    st.floats(-0.5, 0.5),
)
def test_the_psd_check_agrees_with_the_eigenvalues(entries, shift) -> None:
    a = np.reshape(entries, (3, 3))
    cov = a @ a.T + shift * np.eye(3)  # symmetric; definite, singular or not
    rows = tuple(tuple(float(v) for v in row) for row in cov)
    assert symmetric_psd(rows) == bool(np.linalg.eigvalsh(cov).min() >= -1e-12)
