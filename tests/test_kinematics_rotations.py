"""Rotation conversions: round trips (hypothesis) and values known by hand."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from vizmo.kinematics.rotations import (
    axis_angle_to_matrix,
    euler_to_matrix,
    euler_to_quaternion,
    matrix_to_axis_angle,
    matrix_to_euler,
    matrix_to_quaternion,
    quaternion_angle,
    quaternion_slerp,
    quaternion_to_euler,
    quaternion_to_matrix,
)

angle = st.floats(-math.pi, math.pi, allow_nan=False)
# Away from gimbal lock, where Euler angles are unique.
pitch = st.floats(-math.pi / 2 + 1e-3, math.pi / 2 - 1e-3, allow_nan=False)
euler = st.tuples(angle, pitch, angle).map(np.array)
unit = st.floats(-1, 1, allow_nan=False)
axis = st.tuples(unit, unit, unit).filter(lambda v: np.linalg.norm(v) > 1e-3).map(np.array)


def rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def same_rotation(p: np.ndarray, q: np.ndarray) -> bool:
    """Quaternions q and -q are the same rotation."""
    return bool(np.allclose(p, q, atol=1e-9) or np.allclose(p, -q, atol=1e-9))


def same_angles(x: np.ndarray, a: np.ndarray) -> bool:
    """Equal as angles: -pi and pi are one angle."""
    return bool(np.allclose(np.angle(np.exp(1j * (x - a))), 0.0, atol=1e-7))


@given(euler)
def test_euler_matrix_is_rz_ry_rx(a: np.ndarray) -> None:
    assert np.allclose(euler_to_matrix(a), rz(a[2]) @ ry(a[1]) @ rx(a[0]))


@given(euler)
def test_euler_matrix_euler(a: np.ndarray) -> None:
    assert same_angles(matrix_to_euler(euler_to_matrix(a)), a)


@given(euler)
def test_euler_quaternion_matrix_agree(a: np.ndarray) -> None:
    q = euler_to_quaternion(a)
    assert math.isclose(np.linalg.norm(q), 1.0)
    assert np.allclose(quaternion_to_matrix(q), euler_to_matrix(a))
    assert same_rotation(matrix_to_quaternion(euler_to_matrix(a)), q)
    assert same_angles(quaternion_to_euler(q), a)


@given(axis, st.floats(0, math.pi, allow_nan=False))
def test_axis_angle_round_trip(k: np.ndarray, theta: float) -> None:
    m = axis_angle_to_matrix(k, theta)
    assert np.allclose(m @ m.T, np.eye(3)) and math.isclose(np.linalg.det(m), 1.0)
    back_axis, back_angle = matrix_to_axis_angle(m)
    assert np.allclose(axis_angle_to_matrix(back_axis, back_angle), m, atol=1e-9)
    assert math.isclose(float(back_angle), theta, abs_tol=1e-7)
    if 1e-6 < theta < math.pi - 1e-6:
        assert np.allclose(back_axis, k / np.linalg.norm(k), atol=1e-6)


@given(euler, euler, st.floats(0, 1, allow_nan=False))
def test_slerp_moves_along_the_shortest_arc(a: np.ndarray, b: np.ndarray, t: float) -> None:
    p, q = euler_to_quaternion(a), euler_to_quaternion(b)
    total = float(quaternion_angle(p, q))
    mid = quaternion_slerp(p, q, t)
    assert math.isclose(float(quaternion_angle(p, mid)), t * total, abs_tol=1e-6)
    assert math.isclose(float(quaternion_angle(mid, q)), (1 - t) * total, abs_tol=1e-6)


@settings(max_examples=20)
@given(st.lists(euler, min_size=1, max_size=5))
def test_batches_match_single_calls(angles: list[np.ndarray]) -> None:
    batch = np.stack(angles)
    matrices = euler_to_matrix(batch)
    quaternions = matrix_to_quaternion(matrices)
    for a, m, q in zip(angles, matrices, quaternions, strict=True):
        assert np.allclose(m, euler_to_matrix(a))
        assert np.allclose(q, matrix_to_quaternion(euler_to_matrix(a)))


def test_known_values() -> None:
    quarter = euler_to_matrix(np.array([0, 0, math.pi / 2]))
    assert np.allclose(quarter @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(euler_to_quaternion(np.array([math.pi, 0, 0])), [0, 1, 0, 0])
    axis_, angle_ = matrix_to_axis_angle(rx(0.5) @ ry(0.0))
    assert np.allclose(axis_, [1, 0, 0]) and math.isclose(float(angle_), 0.5)
    # Gimbal lock: ry = pi/2 puts the whole remaining rotation in rz.
    locked = euler_to_matrix(np.array([0.3, math.pi / 2, 0.2]))
    assert np.allclose(euler_to_matrix(matrix_to_euler(locked)), locked)
