import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worlds.geometry import (
    Pose2D,
    camera_basis,
    linear_depth,
    project,
    wrap_angle,
)

coord = st.floats(-50.0, 50.0)
angle = st.floats(-10.0, 10.0)
poses = st.builds(Pose2D, coord, coord, angle)


@pytest.mark.parametrize(
    "bad",
    [(float("nan"), 0.0, 0.0), (0.0, float("inf"), 0.0), (0.0, 0.0, float("nan"))],
)
def test_a_pose_with_nan_is_rejected(bad: tuple) -> None:
    with pytest.raises(ValueError, match="finite"):
        Pose2D(*bad)


@given(poses)
def test_inverse_undoes_compose(pose: Pose2D) -> None:
    identity = pose.compose(pose.inverse())
    assert abs(identity.x) < 1e-9 and abs(identity.y) < 1e-9
    assert abs(wrap_angle(identity.yaw)) < 1e-9


@given(poses, st.lists(st.tuples(coord, coord, coord), min_size=1, max_size=5))
def test_frame_changes_round_trip(pose: Pose2D, points: list) -> None:
    pts = np.array(points)
    assert np.allclose(pose.from_frame(pose.to_frame(pts)), pts, atol=1e-9)


@given(st.floats(-1e4, 1e4))
def test_wrapped_angles_stay_in_range(a: float) -> None:
    w = wrap_angle(a)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-6)


@given(st.floats(-math.pi, math.pi), st.floats(-math.pi / 2, math.pi / 2))
def test_camera_basis_is_orthonormal(yaw: float, pitch: float) -> None:
    b = camera_basis(yaw, pitch)
    assert np.allclose(b @ b.T, np.eye(3), atol=1e-9)
    assert np.allclose(np.cross(b[1], b[0]), b[2], atol=1e-9)


@given(st.floats(0.0, 1.0))
def test_linear_depth_lies_between_the_clip_planes(d: float) -> None:
    z = float(linear_depth(np.array([d]), 0.05, 20.0)[0])
    assert 0.05 - 1e-12 <= z <= 20.0 + 1e-9


def test_projection_puts_the_optical_axis_at_the_image_centre() -> None:
    eye = np.array([0.0, 0.0, 1.0])
    basis = camera_basis(0.3, -0.2)
    uv, z = project((eye + 2.0 * basis[0])[None, :], eye, basis, 60.0, 320, 240)
    assert np.allclose(uv[0], (160.0, 120.0)) and math.isclose(z[0], 2.0)
