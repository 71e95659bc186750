"""The course's cartesian control law, one configuration or a batch (batch axis first).

The pose error of a frame at pose ``T`` towards ``T_goal`` is ``(ρ, e)`` with ``e = p_goal − p``
(metres, base axes) and ``ρ = θ h`` the rotation vector of ``R_goal Rᵀ`` (radians, base axes;
the course's "vector lemma"): turning the frame by ρ brings it onto the goal. The reference
twist is ``ν* = [k_a ρ; k_l e]`` (angular first), the joint velocities ``q̇* = J⁺ ν*``
(``shared/DESIGN.md``).
"""

from __future__ import annotations

import numpy as np

from ._types import ArrayLike, FloatArray, Jacobian
from .transforms import rotation_vector

__all__ = ["joint_velocities", "pose_error", "reference_twist"]


def pose_error(T: ArrayLike, T_goal: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """``(ρ, e)`` from pose ``T`` to ``T_goal`` (both ``(..., 4, 4)`` in the base frame):
    ρ the rotation vector of ``R_goal Rᵀ`` (rad, base axes), e = ``p_goal − p`` (m).

    Parameters
    ----------
    T : array_like, shape (..., 4, 4)
        The current pose(s), base frame.
    T_goal : array_like, shape (..., 4, 4)
        The goal pose(s), base frame.

    Returns
    -------
    (ndarray, ndarray)
        ρ (..., 3), rad, and e (..., 3), m, both on the base axes.
    """
    A, G = np.asarray(T, dtype=np.float64), np.asarray(T_goal, dtype=np.float64)
    R_err = G[..., :3, :3] @ np.swapaxes(A[..., :3, :3], -1, -2)
    return rotation_vector(R_err), G[..., :3, 3] - A[..., :3, 3]


def _saturated(v: FloatArray, limit: float | None) -> FloatArray:
    if limit is None:
        return v
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    scaled: FloatArray = v * np.minimum(1.0, limit / np.maximum(norm, 1e-300))
    return scaled


def reference_twist(angular: ArrayLike, linear: ArrayLike, *, k_a: float, k_l: float,
                    feedforward: ArrayLike | None = None, max_angular: float | None = None,
                    max_linear: float | None = None) -> FloatArray:
    """The cartesian control law ``ν* = [k_a ρ; k_l e] + ν_goal`` (``(..., 6)``, rad/s and m/s,
    angular first), each part's norm then saturated at ``max_angular`` / ``max_linear``.

    Parameters
    ----------
    angular : array_like, shape (..., 3)
        ρ, rad.
    linear : array_like, shape (..., 3)
        e, m.
    k_a : float
        Angular gain, 1/s.
    k_l : float
        Linear gain, 1/s.
    feedforward : array_like, shape (..., 6), optional
        The goal's own twist, rad/s and m/s.
    max_angular : float, optional
        Saturation of the angular part, rad/s.
    max_linear : float, optional
        Saturation of the linear part, m/s.

    Returns
    -------
    ndarray, shape (..., 6)
        ν*, angular first: rad/s, m/s.
    """
    twist = np.concatenate([k_a * np.asarray(angular, dtype=np.float64),
                            k_l * np.asarray(linear, dtype=np.float64)], axis=-1)
    if feedforward is not None:
        twist = twist + np.asarray(feedforward, dtype=np.float64)
    return np.concatenate([_saturated(twist[..., :3], max_angular),
                           _saturated(twist[..., 3:], max_linear)], axis=-1)


def joint_velocities(J: Jacobian, twist: ArrayLike, *, damping: float = 0.0) -> FloatArray:
    """``q̇ = J⁺ ν``: the plain pseudo-inverse (``damping`` 0, as the course uses), or the
    damped least squares ``Jᵀ (J Jᵀ + λ² I)⁻¹ ν`` with ``λ = damping``, which stays bounded
    near singularities at the price of a tracking error of order λ².

    Parameters
    ----------
    J : array_like, shape (..., 6, dof)
        The Jacobian.
    twist : array_like, shape (..., 6)
        The twist wanted, angular first: rad/s, m/s.
    damping : float
        λ of the damped least squares (0: the plain pseudo-inverse).

    Returns
    -------
    ndarray, shape (..., dof)
        q̇: rad/s (revolute), m/s (prismatic).
    """
    J_arr = np.asarray(J, dtype=np.float64)
    nu = np.asarray(twist, dtype=np.float64)
    if damping == 0.0:
        plain: FloatArray = np.einsum("...ij,...j->...i", np.linalg.pinv(J_arr), nu)
        return plain
    JJt = J_arr @ np.swapaxes(J_arr, -1, -2) + damping ** 2 * np.eye(J_arr.shape[-2])
    damped: FloatArray = np.einsum("...ji,...j->...i", J_arr,
                                   np.linalg.solve(JJt, nu[..., None])[..., 0])
    return damped
