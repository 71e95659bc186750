"""Numerical differentiation of the forward kinematics: a check on analytic Jacobians."""

from __future__ import annotations

import numpy as np

from ._types import ArrayLike, Jacobian
from .chain import Chain
from .exceptions import ConfigurationError
from .forward import Frame, check_chain_configuration, forward_kinematics
from .transforms import vee

__all__ = ["numerical_jacobian"]


def numerical_jacobian(
    chain: Chain, q: ArrayLike, frame: Frame | None = None, *, step: float = 1e-6
) -> Jacobian:
    """Central-difference Jacobian of ``frame`` (default: last) at one configuration q.

    Base projection, angular rows first, like :func:`kinematics.jacobian`: linear rows are
    ``dp/dq``, angular rows the axial vector of ``dR/dq · Rᵀ``. All ``2·dof`` perturbed
    configurations go through the forward kinematics as one batch. Shape ``(6, dof)``.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,)
        One configuration: radians (revolute), metres (prismatic).
    frame : str or int, optional
        A frame name or index 0..n (default: the last frame, the end-effector or the tool).
    step : float
        The difference step, rad or m.

    Returns
    -------
    ndarray, shape (6, dof)
        Base axes, angular rows first.
    """
    q_arr = check_chain_configuration(chain, q)
    if q_arr.ndim != 1:
        raise ConfigurationError("numerical_jacobian takes one configuration, shape (dof,)")
    k = chain.n_links if frame is None else chain.frame_index(frame)
    offsets = np.eye(chain.dof) * step
    batch = np.concatenate([q_arr + offsets, q_arr - offsets, q_arr[None]])
    poses = forward_kinematics(chain, batch).base_transforms[:, k]
    plus, minus, here = poses[: chain.dof], poses[chain.dof : -1], poses[-1]
    derivative = (plus - minus) / (2 * step)  # (dof, 4, 4)
    spin = derivative[:, :3, :3] @ here[:3, :3].T  # (dof, 3, 3), skew-symmetric up to O(h²)
    angular = vee(0.5 * (spin - np.swapaxes(spin, -1, -2))).T  # (3, dof)
    return np.vstack([angular, derivative[:, :3, 3].T])
