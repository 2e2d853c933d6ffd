import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import anchoring
import worlds
from executor.percepts import (
    VectorAttribute,
    convert,
    rotate_covariance,
    to_robot_frame,
    to_world_frame,
)

ODOUR = VectorAttribute("odour", ("odour_0", "odour_1"), normalise=True)


def percept(attributes, position=(1.0, 0.0, 0.5), cov=(0.04, 0.01, 0.01)):
    return worlds.Percept(
        percept_id=7,
        sensor="camera",
        timestamp=2.0,
        technique=worlds.Technique.COLOUR_SEGMENTATION,
        category="box",
        attributes=attributes,
        position=position,
        position_cov=((cov[0], 0, 0), (0, cov[1], 0), (0, 0, cov[2])),
        shape="tall",
    )


def test_conversion_moves_position_and_covariance_to_the_believed_frame() -> None:
    pose = worlds.Pose2D(1.0, 2.0, math.pi / 2)
    out = convert(percept({"hue": 10.0}), pose)
    assert isinstance(out, anchoring.Percept)
    np.testing.assert_allclose(out.position(), [1.0, 3.0, 0.5], atol=1e-12)
    cov = out.covariances[anchoring.POSITION]
    np.testing.assert_allclose(np.diag(cov), [0.01, 0.04, 0.01], atol=1e-7)
    assert out.attributes["hue"] == 10.0 and out.attributes["shape"] == "tall"
    assert out.id == "camera:7" and out.timestamp == 2.0


def test_vector_attributes_are_assembled_and_normalised() -> None:
    out = convert(
        percept({"odour_0": 3.0, "odour_1": 4.0}), worlds.Pose2D(0, 0, 0), [ODOUR]
    )
    np.testing.assert_allclose(out.attributes["odour"], [0.6, 0.8])


def test_a_zero_reading_leaves_the_odour_unobserved() -> None:
    out = convert(
        percept({"odour_0": 0.0, "odour_1": 0.0}), worlds.Pose2D(0, 0, 0), [ODOUR]
    )
    assert "odour" not in out.attributes


def test_partial_channels_are_an_error() -> None:
    with pytest.raises(ValueError, match="lacks channels"):
        convert(percept({"odour_0": 1.0}), worlds.Pose2D(0, 0, 0), [ODOUR])


@pytest.mark.parametrize(
    ("name", "channels"), [("", ("a", "b")), ("v", ("a",)), ("v", ("a", "a"))]
)
def test_vector_attribute_checks_fire(name, channels) -> None:
    with pytest.raises(ValueError):
        VectorAttribute(name, channels)


coords = st.floats(-10, 10, allow_nan=False)


@given(coords, coords, st.floats(-math.pi, math.pi), coords, coords)
def test_frames_are_inverse(x, y, yaw, px, py) -> None:
    pose = worlds.Pose2D(x, y, yaw)
    back = to_robot_frame(to_world_frame((px, py, 0.3), pose), pose)
    np.testing.assert_allclose(back, [px, py, 0.3], atol=1e-9)


@given(st.floats(-math.pi, math.pi), st.floats(0.001, 1), st.floats(0.001, 1))
def test_rotation_keeps_the_covariance_trace_and_symmetry(yaw, a, b) -> None:
    cov = np.diag([a, b, 0.5])
    out = rotate_covariance(cov, yaw)
    assert np.trace(out) == pytest.approx(np.trace(cov))
    np.testing.assert_allclose(out, out.T)
