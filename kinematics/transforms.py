"""SO(3) and SE(3): rotations and rigid transforms, with any leading batch axes.

The one home of the package's rotation helpers: elementary rotations, yaw-pitch-roll both
ways, quaternions both ways, the rotation vector both ways (exponential and logarithm of
SO(3)), skew and vee, the rigid inverse. Names follow ``T_a_b``: the pose of frame b expressed
in frame a (metres, radians). Rotation matrices are ``(..., 3, 3)``, transforms
``(..., 4, 4)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._types import ArrayLike, FloatArray, Rotation, Transform
from .exceptions import InvalidTransformError

__all__ = [
    "invert_transform",
    "quaternion_from_rotation",
    "rotation_from_quaternion",
    "rotation_from_rotation_vector",
    "rotation_from_ypr",
    "rotation_onto_z",
    "rotation_vector",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "skew",
    "transform_from",
    "vee",
    "ypr_from_rotation",
]


def invert_transform(T_a_b: ArrayLike) -> Transform:
    """Rigid inverse ``T_b_a`` of ``T_a_b`` (shape ``(..., 4, 4)``), using ``Rᵀ``, not ``inv``.

    Parameters
    ----------
    T_a_b : array_like, shape (..., 4, 4)
        Rigid transform(s).

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``T_b_a``.
    """
    T = np.asarray(T_a_b, dtype=np.float64)
    R_t = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros_like(T)
    out[..., :3, :3] = R_t
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", R_t, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def transform_from(R: ArrayLike, p: ArrayLike) -> Transform:
    """Homogeneous transform from a rotation ``R`` (3x3) and a translation ``p`` (3,), metres.

    Parameters
    ----------
    R : array_like, shape (3, 3)
        Rotation.
    p : array_like, shape (3,)
        Translation, metres.

    Returns
    -------
    ndarray, shape (4, 4)
        The homogeneous transform.
    """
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
    """Rotation by ``angle`` radians about x.

    Parameters
    ----------
    angle : float
        Radians.

    Returns
    -------
    ndarray, shape (3, 3)
        Rotation matrix.
    """
    return _axis_rotation(angle, 1, 2)


def rotation_y(angle: float) -> Rotation:
    """Rotation by ``angle`` radians about y.

    Parameters
    ----------
    angle : float
        Radians.

    Returns
    -------
    ndarray, shape (3, 3)
        Rotation matrix.
    """
    return _axis_rotation(angle, 2, 0)


def rotation_z(angle: float) -> Rotation:
    """Rotation by ``angle`` radians about z.

    Parameters
    ----------
    angle : float
        Radians.

    Returns
    -------
    ndarray, shape (3, 3)
        Rotation matrix.
    """
    return _axis_rotation(angle, 0, 1)


def rotation_from_ypr(yaw: float, pitch: float, roll: float) -> Rotation:
    """Yaw-pitch-roll rotation ``Rz(yaw) · Ry(pitch) · Rx(roll)``, radians.

    Parameters
    ----------
    yaw : float
        Radians.
    pitch : float
        Radians.
    roll : float
        Radians.

    Returns
    -------
    ndarray, shape (3, 3)
        Rotation matrix.
    """
    return rotation_z(yaw) @ rotation_y(pitch) @ rotation_x(roll)


def rotation_from_quaternion(quaternion: ArrayLike) -> Rotation:
    """The rotation of a unit quaternion ``(w, x, y, z)``; raises InvalidTransformError unless
    its norm is 1 to 1e-6.

    Parameters
    ----------
    quaternion : array_like, shape (4,)
        ``(w, x, y, z)``, unit.

    Returns
    -------
    ndarray, shape (3, 3)
        Rotation matrix.
    """
    w, x, y, z = np.asarray(quaternion, dtype=np.float64)
    norm = float(np.sqrt(w * w + x * x + y * y + z * z))
    if abs(norm - 1.0) > 1e-6:
        raise InvalidTransformError(f"quaternion must have norm 1, has {norm:.6g}")
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rotation_onto_z(axis: ArrayLike) -> Rotation:
    """The smallest rotation whose z column is the unit vector ``axis`` (a joint's frame:
    z along the joint axis).

    Parameters
    ----------
    axis : array_like, shape (3,)
        A unit vector.

    Returns
    -------
    ndarray, shape (3, 3)
        R with ``R[:, 2] = axis``, turning about ``z × axis`` (Rx(π) when axis is −z).
    """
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
    K = skew(k)
    return np.eye(3) + s * K + (1 - c) * K @ K


def ypr_from_rotation(R: ArrayLike) -> tuple[Any, Any, Any]:
    """(yaw, pitch, roll) with ``R = Rz(yaw) · Ry(pitch) · Rx(roll)`` (URDF's ``rpy`` reversed),
    radians: floats for one rotation ``(3, 3)``, arrays ``(...)`` for a batch ``(..., 3, 3)``.

    Yaw comes first from the first column; pitch and roll are then read from R turned back
    by that yaw, so that the three always rebuild R to rounding, also at and near
    pitch = ±π/2 (where only yaw ∓ roll is defined; yaw is 0 exactly there).

    Parameters
    ----------
    R : array_like, shape (3, 3) or (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    (yaw, pitch, roll)
        Radians: floats for one rotation, arrays (...) for a batch.
    """
    M = np.asarray(R, dtype=np.float64)
    yaw = np.arctan2(M[..., 1, 0], M[..., 0, 0])
    c, s = np.cos(yaw), np.sin(yaw)
    pitch = np.arctan2(-M[..., 2, 0], c * M[..., 0, 0] + s * M[..., 1, 0])
    roll = np.arctan2(s * M[..., 0, 2] - c * M[..., 1, 2], c * M[..., 1, 1] - s * M[..., 0, 1])
    if M.ndim == 2:
        return float(yaw), float(pitch), float(roll)
    return yaw, pitch, roll


def skew(v: ArrayLike) -> FloatArray:
    """``[v]×`` ``(..., 3, 3)`` of vectors ``(..., 3)``: ``skew(a) @ b == a × b``.

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Vectors.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Skew-symmetric matrices.
    """
    a = np.asarray(v, dtype=np.float64)
    out = np.zeros((*a.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -a[..., 2], a[..., 1], -a[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = a[..., 2], -a[..., 1], a[..., 0]
    return out


def vee(M: ArrayLike) -> FloatArray:
    """The vector ``(M[2,1], M[0,2], M[1,0])`` ``(..., 3)`` of 3x3 matrices: the inverse of
    :func:`skew` on skew-symmetric ones (of their lower triangle otherwise).

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        Matrices.

    Returns
    -------
    ndarray, shape (..., 3)
        Vectors.
    """
    A = np.asarray(M, dtype=np.float64)
    return np.stack([A[..., 2, 1], A[..., 0, 2], A[..., 1, 0]], axis=-1)


def rotation_from_rotation_vector(v: ArrayLike) -> Rotation:
    """``exp([θh]×)`` ``(..., 3, 3)`` of rotation vectors ``θh`` ``(..., 3)`` (radians), by
    Rodrigues' formula ``I + sin θ [h]× + (1 − cos θ) [h]×²``, with the series of
    ``sin θ / θ`` and ``(1 − cos θ) / θ²`` near θ = 0.

    Parameters
    ----------
    v : array_like, shape (..., 3)
        θh, radians.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Rotation matrices.
    """
    w = np.asarray(v, dtype=np.float64)
    theta = np.linalg.norm(w, axis=-1)[..., None, None]
    small = theta < 1e-6
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta ** 2 / 6, np.sin(safe) / safe)
    b = np.where(small, 0.5 - theta ** 2 / 24, (1.0 - np.cos(safe)) / safe ** 2)
    W = skew(w)
    R: Rotation = np.eye(3) + a * W + b * (W @ W)
    return R


def quaternion_from_rotation(R: ArrayLike) -> FloatArray:
    """Unit quaternion ``(..., 4)`` = ``(w, x, y, z)`` of rotation matrices ``(..., 3, 3)``,
    w ≥ 0 (Shepperd's method: from the largest of the four squared components).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray, shape (..., 4)
        ``(w, x, y, z)``, unit, w ≥ 0.
    """
    M = np.asarray(R, dtype=np.float64)
    trace = M[..., 0, 0] + M[..., 1, 1] + M[..., 2, 2]
    candidates = np.stack([trace, M[..., 0, 0], M[..., 1, 1], M[..., 2, 2]], axis=-1)
    best = np.argmax(candidates, axis=-1)
    out = np.empty((*M.shape[:-2], 4))
    m = {(i, j): M[..., i, j] for i in range(3) for j in range(3)}
    options = [
        np.stack([1 + trace, m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]], -1),
        np.stack([m[2, 1] - m[1, 2], 1 + 2 * m[0, 0] - trace, m[0, 1] + m[1, 0],
                  m[0, 2] + m[2, 0]], -1),
        np.stack([m[0, 2] - m[2, 0], m[0, 1] + m[1, 0], 1 + 2 * m[1, 1] - trace,
                  m[1, 2] + m[2, 1]], -1),
        np.stack([m[1, 0] - m[0, 1], m[0, 2] + m[2, 0], m[1, 2] + m[2, 1],
                  1 + 2 * m[2, 2] - trace], -1),
    ]
    for index, option in enumerate(options):
        chosen = best == index
        out[chosen] = option[chosen]
    out /= np.linalg.norm(out, axis=-1, keepdims=True)
    return np.where(out[..., :1] < 0, -out, out)


def rotation_vector(R: ArrayLike) -> FloatArray:
    """``θ h`` of rotation matrices ``(..., 3, 3)`` (θ in [0, π]): accurate near θ = 0 (series
    of θ / sin θ) and near θ = π, where the skew part vanishes and the axis comes from the
    symmetric part instead, ``h hᵀ = ((R + Rᵀ)/2 − cos θ I) / (1 − cos θ)``, signed by the
    skew part.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray, shape (..., 3)
        θh, radians, θ in [0, π].
    """
    M = np.asarray(R, dtype=np.float64)
    axial = vee(M - np.swapaxes(M, -1, -2)) / 2  # sin θ · h
    s = np.linalg.norm(axial, axis=-1)
    c = np.clip((np.trace(M, axis1=-2, axis2=-1) - 1) / 2, -1.0, 1.0)
    theta = np.arctan2(s, c)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(s > 1e-12, theta / s, 1.0 + theta ** 2 / 6)  # θ/sin θ, its series
    result: FloatArray = axial * scale[..., None]
    near_pi = c < -0.99
    if np.any(near_pi):
        sym = (M[near_pi] + np.swapaxes(M[near_pi], -1, -2)) / 2
        cn = c[near_pi][..., None, None]
        B = (sym - cn * np.eye(3)) / (1 - cn)  # = h hᵀ exactly
        column = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
        h = B[np.arange(len(B)), :, column]
        h /= np.linalg.norm(h, axis=-1, keepdims=True)
        sign = np.sign(np.sum(h * axial[near_pi], axis=-1))
        h *= np.where(sign == 0, 1.0, sign)[..., None]
        result[near_pi] = h * theta[near_pi][..., None]
    return result
