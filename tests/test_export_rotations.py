"""The export's rotation helpers against MuJoCo's own quaternion functions, for random rotations and
at gimbal lock: the Z-X-Y Euler angles of BVH rebuild the rotation they came from."""

from __future__ import annotations

import mujoco
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wallclimb.outputs.export.rotations import Z_UP_TO_Y_UP, Z_UP_TO_Y_UP_QUAT, euler_zxy_deg, quat_mul, quat_to_mat

angles = st.floats(-179.0, 179.0, allow_nan=False)


def axis_angle_mat(axis: tuple[float, float, float], deg: float) -> np.ndarray:
    q = np.empty(4)
    mujoco.mju_axisAngle2Quat(q, np.array(axis, dtype=np.float64), np.radians(deg))
    m = np.empty(9)
    mujoco.mju_quat2Mat(m, q)
    return m.reshape(3, 3)


def zxy(a: float, b: float, c: float) -> np.ndarray:
    return axis_angle_mat((0, 0, 1), a) @ axis_angle_mat((1, 0, 0), b) @ axis_angle_mat((0, 1, 0), c)


@settings(max_examples=200, deadline=None)
@given(angles, st.floats(-90.0, 90.0), angles)
def test_euler_zxy_rebuilds_the_rotation(a: float, b: float, c: float) -> None:
    r = zxy(a, b, c)
    np.testing.assert_allclose(zxy(*euler_zxy_deg(r)), r, atol=1e-9)


def test_gimbal_lock_still_rebuilds_the_rotation() -> None:
    for b in (90.0, -90.0):
        r = zxy(30.0, b, 40.0)
        np.testing.assert_allclose(zxy(*euler_zxy_deg(r)), r, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.floats(-1, 1), min_size=8, max_size=8).filter(
        lambda v: min(np.linalg.norm(v[:4]), np.linalg.norm(v[4:])) > 0.1
    )
)
def test_quaternions_agree_with_mujoco(v: list[float]) -> None:
    a = np.array(v[:4]) / np.linalg.norm(v[:4])
    b = np.array(v[4:]) / np.linalg.norm(v[4:])
    expect = np.empty(4)
    mujoco.mju_mulQuat(expect, a, b)
    np.testing.assert_allclose(quat_mul(a, b), expect, atol=1e-12)
    m = np.empty(9)
    mujoco.mju_quat2Mat(m, a)
    np.testing.assert_allclose(quat_to_mat(a), m.reshape(3, 3), atol=1e-12)


def test_z_up_to_y_up() -> None:
    np.testing.assert_allclose(Z_UP_TO_Y_UP @ [0, 0, 1], [0, 1, 0])  # up is +Y
    np.testing.assert_allclose(Z_UP_TO_Y_UP @ [0, 1, 0], [1, 0, 0])  # the climber's left is +X
    np.testing.assert_allclose(Z_UP_TO_Y_UP @ [1, 0, 0], [0, 0, 1])  # the climber faces +Z (glTF front)
    np.testing.assert_allclose(quat_to_mat(Z_UP_TO_Y_UP_QUAT), Z_UP_TO_Y_UP, atol=1e-15)
    assert np.linalg.det(Z_UP_TO_Y_UP) == 1.0
