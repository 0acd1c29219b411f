"""Rotations as arrays: Euler angles, quaternions, matrices and axis-angle, vectorized.

Conventions (the environment files' and the thesis'):

- Euler angles are ``(rx, ry, rz)`` radians with R = Rz(rz) @ Ry(ry) @ Rx(rx): fixed-axis
  rotations about X, then Y, then Z (thesis eq. 5.1 with alpha = rz, beta = ry, gamma = rx).
- Quaternions are ``(w, x, y, z)`` (thesis eq. 5.2/5.3), unit length.
- Every function takes a leading batch shape: ``(..., 3)`` angles, ``(..., 4)`` quaternions,
  ``(..., 3, 3)`` matrices.
"""

from __future__ import annotations

import numpy as np

from vizmo.model.arrays import FloatArray


def euler_to_matrix(angles: np.ndarray) -> FloatArray:
    """Rotation matrices of Euler angles (rx, ry, rz): R = Rz Ry Rx (thesis eq. 5.1)."""
    a = np.asarray(angles, dtype=np.float64)
    cx, cy, cz = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    sx, sy, sz = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    m = np.empty(a.shape[:-1] + (3, 3))
    m[..., 0, 0] = cz * cy
    m[..., 0, 1] = cz * sy * sx - sz * cx
    m[..., 0, 2] = cz * sy * cx + sz * sx
    m[..., 1, 0] = sz * cy
    m[..., 1, 1] = sz * sy * sx + cz * cx
    m[..., 1, 2] = sz * sy * cx - cz * sx
    m[..., 2, 0] = -sy
    m[..., 2, 1] = cy * sx
    m[..., 2, 2] = cy * cx
    return m


def matrix_to_euler(matrix: np.ndarray) -> FloatArray:
    """Euler angles (rx, ry, rz) of rotation matrices; ry in [-pi/2, pi/2]. At gimbal lock
    (ry = +-pi/2) rx is set to 0 and rz carries the whole remaining rotation."""
    m = np.asarray(matrix, dtype=np.float64)
    cy = np.hypot(m[..., 0, 0], m[..., 1, 0])
    ry = np.arctan2(-m[..., 2, 0], cy)  # exact near +-pi/2, where arcsin loses digits
    regular = cy > 1e-9
    rx = np.where(regular, np.arctan2(m[..., 2, 1], m[..., 2, 2]), 0.0)
    rz = np.where(
        regular,
        np.arctan2(m[..., 1, 0], m[..., 0, 0]),
        np.arctan2(-m[..., 0, 1], m[..., 1, 1]),
    )
    return np.stack([rx, ry, rz], axis=-1)


def quaternion_multiply(p: np.ndarray, q: np.ndarray) -> FloatArray:
    """Hamilton products p * q of (w, x, y, z) quaternions."""
    p, q = np.asarray(p, dtype=np.float64), np.asarray(q, dtype=np.float64)
    pw, px, py, pz = np.moveaxis(p, -1, 0)
    qw, qx, qy, qz = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ],
        axis=-1,
    )


def euler_to_quaternion(angles: np.ndarray) -> FloatArray:
    """Quaternions of Euler angles: qz * qy * qx with each factor as in thesis eq. 5.2."""
    a = np.asarray(angles, dtype=np.float64) / 2.0
    zeros = np.zeros(a.shape[:-1])
    qx = np.stack([np.cos(a[..., 0]), np.sin(a[..., 0]), zeros, zeros], axis=-1)
    qy = np.stack([np.cos(a[..., 1]), zeros, np.sin(a[..., 1]), zeros], axis=-1)
    qz = np.stack([np.cos(a[..., 2]), zeros, zeros, np.sin(a[..., 2])], axis=-1)
    return quaternion_multiply(quaternion_multiply(qz, qy), qx)


def quaternion_to_matrix(quaternion: np.ndarray) -> FloatArray:
    """Rotation matrices of quaternions (thesis eq. 5.3); the input is normalized first."""
    q = np.asarray(quaternion, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - w * z)
    m[..., 0, 2] = 2 * (x * z + w * y)
    m[..., 1, 0] = 2 * (x * y + w * z)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - w * x)
    m[..., 2, 0] = 2 * (x * z - w * y)
    m[..., 2, 1] = 2 * (y * z + w * x)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def matrix_to_quaternion(matrix: np.ndarray) -> FloatArray:
    """Unit quaternions (w >= 0) of rotation matrices, by Shepperd's stable method: each
    matrix uses the formula of the largest of its trace, m00, m11, m22 (the first on ties).
    Written per component: numpy reduces over tiny last axes slowly."""
    m = np.asarray(matrix, dtype=np.float64)
    m00, m01, m02 = m[..., 0, 0], m[..., 0, 1], m[..., 0, 2]
    m10, m11, m12 = m[..., 1, 0], m[..., 1, 1], m[..., 1, 2]
    m20, m21, m22 = m[..., 2, 0], m[..., 2, 1], m[..., 2, 2]
    trace = m00 + m11 + m22
    best = np.maximum(np.maximum(trace, m00), np.maximum(m11, m22))
    use_w, use_x, use_y = trace == best, m00 == best, m11 == best
    use_x &= ~use_w
    use_y &= ~(use_w | use_x)
    d01, s01 = m10 - m01, m01 + m10
    d02, s02 = m02 - m20, m02 + m20
    d12, s12 = m21 - m12, m12 + m21
    w = np.select([use_w, use_x, use_y], [1 + trace, d12, d02], d01)
    x = np.select([use_w, use_x, use_y], [d12, 1 + 2 * m00 - trace, s01], s02)
    y = np.select([use_w, use_x, use_y], [d02, s01, 1 + 2 * m11 - trace], s12)
    z = np.select([use_w, use_x, use_y], [d01, s02, s12], 1 + 2 * m22 - trace)
    scale = np.where(w < 0, -1.0, 1.0) / np.sqrt(w * w + x * x + y * y + z * z)
    return np.stack([w * scale, x * scale, y * scale, z * scale], axis=-1)


def quaternion_to_euler(quaternion: np.ndarray) -> FloatArray:
    return matrix_to_euler(quaternion_to_matrix(quaternion))


def axis_angle_to_matrix(axis: np.ndarray, angle: np.ndarray | float) -> FloatArray:
    """Rotations by ``angle`` radians about ``axis`` (normalized here; a zero axis gives the
    identity), by Rodrigues' formula."""
    k = np.asarray(axis, dtype=np.float64)
    theta = np.asarray(angle, dtype=np.float64)
    norm = np.linalg.norm(k, axis=-1, keepdims=True)
    k = np.divide(k, norm, out=np.zeros_like(k), where=norm > 0)
    theta = np.where(norm[..., 0] > 0, theta, 0.0)
    x, y, z = np.moveaxis(k, -1, 0)
    zeros = np.zeros_like(x)
    cross = np.stack(
        [np.stack([zeros, -z, y], -1), np.stack([z, zeros, -x], -1), np.stack([-y, x, zeros], -1)],
        axis=-2,
    )
    s, c = np.sin(theta)[..., None, None], np.cos(theta)[..., None, None]
    outer = k[..., :, None] * k[..., None, :]
    rotation: FloatArray = c * np.eye(3) + s * cross + (1 - c) * outer
    return rotation


def matrix_to_axis_angle(matrix: np.ndarray) -> tuple[FloatArray, FloatArray]:
    """(axis (..., 3), angle (...)) with angle in [0, pi]; the axis is (0, 0, 1) for identity."""
    q = matrix_to_quaternion(matrix)
    vector = q[..., 1:]
    sin_half = np.linalg.norm(vector, axis=-1)
    angle = 2.0 * np.arctan2(sin_half, q[..., 0])
    safe = sin_half[..., None] > 1e-12
    axis = np.where(safe, vector / np.where(safe, sin_half[..., None], 1.0), [0.0, 0.0, 1.0])
    return axis, angle


def rigid_matrix(position: np.ndarray, rotation: np.ndarray) -> FloatArray:
    """(..., 4, 4) homogeneous transforms from positions (..., 3) and Euler angles (..., 3)."""
    p = np.asarray(position, dtype=np.float64)
    r = euler_to_matrix(rotation)
    m = np.zeros(r.shape[:-2] + (4, 4))
    m[..., :3, :3] = r
    m[..., :3, 3] = p
    m[..., 3, 3] = 1.0
    return m


def quaternion_angle(p: np.ndarray, q: np.ndarray) -> FloatArray:
    """The angle in [0, pi] of the rotation that takes p to q (the shortest way)."""
    dot = np.abs(np.sum(np.asarray(p) * np.asarray(q), axis=-1))
    return np.asarray(2.0 * np.arccos(np.clip(dot, 0.0, 1.0)))


def quaternion_slerp(p: np.ndarray, q: np.ndarray, t: np.ndarray | float) -> FloatArray:
    """Spherical interpolation from unit quaternions p (t = 0) to q (t = 1) the shortest way,
    broadcast over leading axes (``t`` without the last one)."""
    p, q = np.asarray(p, np.float64), np.asarray(q, np.float64)
    t = np.asarray(t, np.float64)[..., None]
    dot = np.sum(p * q, axis=-1, keepdims=True)
    q = np.where(dot < 0, -q, q)
    dot = np.abs(dot)
    omega = np.arccos(np.clip(dot, -1.0, 1.0))
    sin = np.sin(omega)
    close = sin < 1e-9
    safe = np.where(close, 1.0, sin)
    a = np.where(close, 1.0 - t, np.sin((1.0 - t) * omega) / safe)
    b = np.where(close, t, np.sin(t * omega) / safe)
    out = a * p + b * q
    return np.asarray(out / np.linalg.norm(out, axis=-1, keepdims=True))
