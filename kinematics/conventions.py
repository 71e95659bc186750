"""Jacobian conventions: reference frame of the projection and row order."""

from __future__ import annotations

from enum import StrEnum

import numpy as np

from ._types import Jacobian, Transform

__all__ = ["Reference", "RowOrder", "express_jacobian", "row_labels"]


class Reference(StrEnum):
    """Frame on which the Jacobian's rows are projected (the velocity is always of the origin
    of the chosen frame)."""

    BASE = "base"
    """Base frame axes: Pinocchio's LOCAL_WORLD_ALIGNED, the course's convention."""
    FRAME = "frame"
    """The chosen frame's own axes: Pinocchio's LOCAL, the Robotics Toolbox's ``jacobe``."""


class RowOrder(StrEnum):
    """Order of the six twist rows."""

    ANGULAR_FIRST = "angular_first"
    """``[ωx ωy ωz vx vy vz]``: the course, MATLAB's Robotics System Toolbox, Drake."""
    LINEAR_FIRST = "linear_first"
    """``[vx vy vz ωx ωy ωz]``: Pinocchio, the Robotics Toolbox, ROS."""


_LABELS: dict[str, tuple[str, ...]] = {  # keyed by members, found by values too
    RowOrder.ANGULAR_FIRST: ("wx", "wy", "wz", "vx", "vy", "vz"),
    RowOrder.LINEAR_FIRST: ("vx", "vy", "vz", "wx", "wy", "wz"),
}


def row_labels(rows: RowOrder | str = RowOrder.ANGULAR_FIRST) -> tuple[str, ...]:
    """Labels of the six rows: ``w`` angular (rad/s per unit q̇), ``v`` linear (m/s).

    Parameters
    ----------
    rows : {'angular_first', 'linear_first'}
        Row order: ``wx wy wz vx vy vz`` (default) or linear first.

    Returns
    -------
    tuple of str
        Six labels.
    """
    try:  # a StrEnum member hashes and compares as its value
        return _LABELS[rows]
    except (KeyError, TypeError):
        return _LABELS[RowOrder(rows)]  # ValueError for anything else


def express_jacobian(
    J_base: Jacobian,
    T_b_k: Transform,
    reference: Reference | str = Reference.BASE,
    rows: RowOrder | str = RowOrder.ANGULAR_FIRST,
) -> Jacobian:
    """Re-express a base-projected, angular-first Jacobian ``(..., 6, dof)``.

    ``T_b_k`` (``(..., 4, 4)``) is the pose of the Jacobian's frame, needed for
    :attr:`Reference.FRAME`, where both blocks are rotated by ``R_b_kᵀ``.

    Parameters
    ----------
    J_base : ndarray, shape (..., 6, dof)
        Base axes, angular rows first.
    T_b_k : ndarray, shape (..., 4, 4)
        The pose of the Jacobian's frame in the base.
    reference : {'base', 'frame'}
        The axes the rows are expressed on: the base's (default) or the frame's own.
    rows : {'angular_first', 'linear_first'}
        Row order: ``wx wy wz vx vy vz`` (default) or linear first.

    Returns
    -------
    ndarray, shape (..., 6, dof)
        The Jacobian in the layout asked for.
    """
    J = J_base
    if Reference(reference) is Reference.FRAME:
        R_k_b = np.swapaxes(T_b_k[..., :3, :3], -1, -2)
        J = np.concatenate([R_k_b @ J[..., :3, :], R_k_b @ J[..., 3:, :]], axis=-2)
    if RowOrder(rows) is RowOrder.LINEAR_FIRST:
        J = np.concatenate([J[..., 3:, :], J[..., :3, :]], axis=-2)
    return J
