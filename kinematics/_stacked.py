"""Direct kinematics on stacks of 4x4 matrices: the path for one configuration and small batches.

Every array keeps the public layout, ``(..., n + 1, 4, 4)``, so there is no conversion step and
one configuration costs a few dozen small numpy calls. For large batches see ``_soa``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._types import FloatArray, Jacobian, Transform
from .chain import Chain

_IDENTITY = np.eye(4)

# (z × r)_i = sum over a, b of eps[i, a, b] z_a r_b, as a (9, 3) matrix acting on z_a r_b
_EPSILON = np.zeros((3, 3, 3))
for _i, _a, _b in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    _EPSILON[_i, _a, _b], _EPSILON[_i, _b, _a] = 1.0, -1.0
_LEVI_CIVITA = _EPSILON.reshape(3, 9).T.copy()


class _Plan(NamedTuple):
    """What the stacked path precomputes once per chain."""

    basis: FloatArray  # (n, 16, 4): iTj(q) flattened = basis @ [1, cos θ, sin θ, d]
    theta_select: FloatArray  # (dof, n): θ of every link = q @ theta_select
    d_select: FloatArray  # (dof, n): prismatic displacement of every link
    moving_links: np.ndarray  # (dof,) 1-based link index of each q entry
    joints_up_to: list[int]  # per frame k = 0..n: how many moving joints are at or before k
    revolute_mask: np.ndarray  # (dof, 1) bool: q entry is a revolute joint
    revolute_only_up_to: list[bool]  # per frame k: every moving joint up to k is revolute


def _build_plan(chain: Chain) -> _Plan:
    n, dof = chain.n_links, chain.dof
    T0 = chain.zero_transforms
    # iTj_0 · Rz(θ) · Tz(d): columns 0 and 1 mix by (cos θ, sin θ); column 3 gains d · column 2.
    basis = np.zeros((n, 4, 4, 4))
    basis[:, :, 0, 1] = T0[:, :, 0]
    basis[:, :, 0, 2] = T0[:, :, 1]
    basis[:, :, 1, 1] = T0[:, :, 1]
    basis[:, :, 1, 2] = -T0[:, :, 0]
    basis[:, :, 2, 0] = T0[:, :, 2]
    basis[:, :, 3, 0] = T0[:, :, 3]
    basis[:, :, 3, 3] = T0[:, :, 2]
    theta_select = np.zeros((dof, n))
    d_select = np.zeros((dof, n))
    revolute_mask = np.ones((dof, 1), dtype=bool)
    revolute_mask[list(chain.prismatic_columns)] = False
    for col, link in enumerate(chain.moving_links):
        target = theta_select if revolute_mask[col, 0] else d_select
        target[col, link - 1] = 1.0
    joints_up_to = [sum(1 for j in chain.moving_links if j <= k) for k in range(n + 1)]
    return _Plan(
        basis.reshape(n, 16, 4),
        theta_select,
        d_select,
        np.array(chain.moving_links, dtype=np.intp),
        joints_up_to,
        revolute_mask,
        [bool(revolute_mask[:count].all()) for count in joints_up_to],
    )


def _plan(chain: Chain) -> _Plan:
    return chain.memo("stacked_plan", _build_plan)


def link_transforms(chain: Chain, q: FloatArray) -> Transform:
    """``iTj(q)`` of every link, shape ``(..., n, 4, 4)``; q already checked."""
    plan = _plan(chain)
    theta = q @ plan.theta_select
    v = np.empty((*theta.shape, 4))
    v[..., 0] = 1.0
    np.cos(theta, out=v[..., 1])
    np.sin(theta, out=v[..., 2])
    v[..., 3] = q @ plan.d_select
    flat = np.matmul(plan.basis, v[..., None])
    return flat.reshape(*theta.shape, 4, 4)


def base_transforms(chain: Chain, q: FloatArray) -> tuple[Transform, Transform]:
    """``bTk(q)`` for k = 0..n (k = 0 is the identity), shape ``(..., n + 1, 4, 4)``, and the
    link transforms they were built from, ``(..., n, 4, 4)``.

    The running product ``bT1 · 1T2 ⋯`` is an inclusive scan, done in ``ceil(log2 n)`` batched
    matmuls (Hillis-Steele: step d multiplies each partial product by the one d links
    before it) instead of n - 1 single ones: fewer numpy calls for one configuration.
    """
    links = link_transforms(chain, q)
    n = chain.n_links
    poses = np.empty((*links.shape[:-3], n + 1, 4, 4))
    poses[..., 0, :, :] = _IDENTITY
    scan = poses[..., 1:, :, :]
    scan[...] = links
    step = 1
    while step < n:  # the right side is computed in full before it is written back
        scan[..., step:, :, :] = scan[..., :-step, :, :] @ scan[..., step:, :, :]
        step *= 2
    return poses, links


def jacobian_from_poses(chain: Chain, poses: Transform, frame: int) -> Jacobian:
    """Geometric Jacobian of frame ``frame``, base projection, angular rows first.

    ``poses`` is the output of :func:`base_transforms`. Shape ``(..., 6, dof)``. Column j is
    ``[z_j ; z_j × (p_k - p_j)]`` for a revolute joint and ``[0 ; z_j]`` for a prismatic one.
    """
    plan = _plan(chain)
    count = plan.joints_up_to[frame]
    J = np.zeros((*poses.shape[:-3], 6, chain.dof))
    if count == 0:
        return J
    joints = poses[..., plan.moving_links[:count], :3, :]  # (..., m, 3, 4)
    z = joints[..., 2]  # (..., m, 3): joint axes in the base frame
    r = poses[..., frame, None, :3, 3] - joints[..., 3]  # (..., m, 3): p_k - p_j
    outer = z[..., :, None] * r[..., None, :]  # (..., m, 3, 3): z_a r_b
    cross = outer.reshape((*outer.shape[:-2], 9)) @ _LEVI_CIVITA  # (..., m, 3): z × r
    if plan.revolute_only_up_to[frame]:
        angular, linear = z, cross
    else:
        revolute = plan.revolute_mask[:count]
        angular, linear = np.where(revolute, z, 0.0), np.where(revolute, cross, z)
    J[..., :3, :count] = np.swapaxes(angular, -1, -2)
    J[..., 3:, :count] = np.swapaxes(linear, -1, -2)
    return J
