"""SE(3) helpers on homogeneous 4x4 transforms, with any leading batch axes.

Names follow ``T_a_b``: the pose of frame b expressed in frame a (metres, radians).
"""

from __future__ import annotations

import numpy as np

from ._types import ArrayLike, Rotation, Transform
from .exceptions import InvalidTransformError

__all__ = [
    "invert_transform",
    "rotation_from_quaternion",
    "rotation_from_ypr",
    "rotation_onto_z",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "transform_from",
    "ypr_from_rotation",
]


def invert_transform(T_a_b: ArrayLike) -> Transform:
    """Rigid inverse ``T_b_a`` of ``T_a_b`` (shape ``(..., 4, 4)``), using ``Rᵀ``, not ``inv``."""
    T = np.asarray(T_a_b, dtype=np.float64)
    R_t = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros_like(T)
    out[..., :3, :3] = R_t
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", R_t, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def transform_from(R: ArrayLike, p: ArrayLike) -> Transform:
    """Homogeneous transform from a rotation ``R`` (3x3) and a translation ``p`` (3,), metres."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(R, dtype=np.float64)
    T[:3, 3] = np.asarray(p, dtype=np.float64)
    return T


def _axis_rotation(angle: float, i: int, j: int) -> Rotation:
    c, s = np.cos(angle), np.sin(angle)
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def rotation_x(angle: float) -> Rotation:
    """Rotation by ``angle`` radians about x."""
    return _axis_rotation(angle, 1, 2)


def rotation_y(angle: float) -> Rotation:
    """Rotation by ``angle`` radians about y."""
    return _axis_rotation(angle, 2, 0)


def rotation_z(angle: float) -> Rotation:
    """Rotation by ``angle`` radians about z."""
    return _axis_rotation(angle, 0, 1)


def rotation_from_ypr(yaw: float, pitch: float, roll: float) -> Rotation:
    """Yaw-pitch-roll rotation ``Rz(yaw) · Ry(pitch) · Rx(roll)``, radians."""
    return rotation_z(yaw) @ rotation_y(pitch) @ rotation_x(roll)


def rotation_from_quaternion(quaternion: ArrayLike) -> Rotation:
    """The rotation of a unit quaternion ``(w, x, y, z)``; raises InvalidTransformError unless
    its norm is 1 to 1e-6."""
    w, x, y, z = np.asarray(quaternion, dtype=np.float64)
    norm = float(np.sqrt(w * w + x * x + y * y + z * z))
    if abs(norm - 1.0) > 1e-6:
        raise InvalidTransformError(f"quaternion must have norm 1, has {norm:.6g}")
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rotation_onto_z(axis: ArrayLike) -> Rotation:
    """The smallest rotation whose z column is the unit vector ``axis`` (a joint's frame:
    z along the joint axis)."""
    axis = np.asarray(axis, dtype=np.float64)
    z = np.array([0.0, 0.0, 1.0])
    c = float(axis @ z)
    if c > 1 - 1e-12:
        return np.eye(3)
    if c < -1 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])  # Rx(π)
    k = np.cross(z, axis)
    s = float(np.linalg.norm(k))
    k /= s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def ypr_from_rotation(R: ArrayLike) -> tuple[float, float, float]:
    """(yaw, pitch, roll) with ``R = Rz(yaw) · Ry(pitch) · Rx(roll)`` (URDF's ``rpy`` reversed).

    Yaw comes first from the first column; pitch and roll are then read from R turned back
    by that yaw, so that the three always rebuild R to rounding, also at and near
    pitch = ±π/2 (where only yaw ∓ roll is defined; yaw is 0 exactly there).
    """
    M = np.asarray(R, dtype=np.float64)
    yaw = float(np.arctan2(M[1, 0], M[0, 0]))
    c, s = np.cos(yaw), np.sin(yaw)
    pitch = float(np.arctan2(-M[2, 0], c * M[0, 0] + s * M[1, 0]))
    roll = float(np.arctan2(s * M[0, 2] - c * M[1, 2], c * M[1, 1] - s * M[0, 1]))
    return yaw, pitch, roll
