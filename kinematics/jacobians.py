"""Jacobians beyond the geometric one: what they give and how they are written.

- :func:`twist` — the twist ``ν = [ω; v] = J q̇`` of a frame's origin, or of a point fixed to
  the frame (``v_p = v_o + ω × r``), and :func:`point_jacobian`, the Jacobian of such a point;
- :func:`jacobian_derivative` — ``J̇(q, q̇)`` and the drift ``J̇ q̇`` from the analytic formula;
- :func:`analytic_jacobian` — rates of ZYX yaw-pitch-roll, URDF roll-pitch-yaw or a unit
  quaternion instead of ω;
- :func:`radians` — q given in degrees for its revolute joints, converted.

Everything takes one configuration ``(dof,)`` or a batch ``(N, dof)`` (batch axis first) and
is in metres, radians and seconds; ``degrees=True`` reads revolute q (and q̇) in degrees (and
degrees per second), converted at the boundary: results are always in radians. Unless said
otherwise, vectors are on the base axes and rows are angular first ``[wx wy wz vx vy vz]``.
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np

from . import _kernel
from ._types import ArrayLike, FloatArray, Jacobian
from .chain import Chain
from .conventions import Reference, RowOrder, express_jacobian
from .exceptions import ArgumentError, ConfigurationError, RepresentationSingularityError
from .forward import (
    Frame,
    check_chain_configuration,
    check_joint_rates,
    pose_and_jacobian,
)
from .transforms import (
    quaternion_from_rotation,
    ypr_from_rotation,
)

__all__ = [
    "ANGLE_ROWS",
    "SINGULAR_PITCH",
    "AngleSet",
    "RepresentationSingularityError",
    "analytic_jacobian",
    "jacobian_derivative",
    "point_jacobian",
    "radians",
    "twist",
]


class AngleSet(StrEnum):
    """How an analytic Jacobian writes the orientation's rate."""

    ZYX = "zyx"
    """Yaw-pitch-roll ``R = Rz(ψ) Ry(θ) Rx(φ)`` (the course's YPR); rows ψ̇, θ̇, φ̇."""
    RPY = "rpy"
    """URDF's roll-pitch-yaw about fixed x, y, z: the same angles; rows φ̇, θ̇, ψ̇."""
    QUATERNION = "quaternion"
    """A unit quaternion ``(w, x, y, z)``, w ≥ 0; four rate rows."""


ANGLE_ROWS = {
    AngleSet.ZYX: ("yaw_rate", "pitch_rate", "roll_rate"),
    AngleSet.RPY: ("roll_rate", "pitch_rate", "yaw_rate"),
    AngleSet.QUATERNION: ("qw_rate", "qx_rate", "qy_rate", "qz_rate"),
}


_IDENTITY = np.eye(4)


SINGULAR_PITCH = 1e-6
"""|cos θ| below this is a representation singularity of ZYX / RPY angles."""


def radians(chain: Chain, q: ArrayLike) -> FloatArray:
    """q (or q̇) given in degrees for its revolute entries (and metres for its prismatic
    ones), checked and converted to radians.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Degrees (revolute) and metres (prismatic).

    Returns
    -------
    ndarray, shape like q
        Radians and metres.
    """
    return _radians(chain, check_chain_configuration(chain, q), True)


def _radians(chain: Chain, values: FloatArray, degrees: bool) -> FloatArray:
    """Checked q (or q̇) with its revolute entries converted from degrees when ``degrees``."""
    if not degrees:
        return values
    array = values.copy()
    revolute = chain.revolute_mask
    array[..., revolute] = np.deg2rad(array[..., revolute])
    array.setflags(write=False)
    return array


def _checked(chain: Chain, q: ArrayLike, qdot: ArrayLike | None,
             degrees: bool) -> tuple[FloatArray, FloatArray | None]:
    """q, and q̇ of the same shape, checked, in radians."""
    q_arr = _radians(chain, check_chain_configuration(chain, q), degrees)
    if qdot is None:
        return q_arr, None
    qd = _radians(chain, check_joint_rates(chain, qdot), degrees)
    if qd.shape != q_arr.shape:
        raise ConfigurationError(f"qdot: shape {qd.shape} does not match q's {q_arr.shape}",
                                 location=("qdot",))
    return q_arr, qd


def _offset(point: ArrayLike | None) -> FloatArray | None:
    if point is None:
        return None
    r = np.asarray(point, dtype=np.float64)
    if r.shape != (3,) or not np.isfinite(r).all():
        raise ArgumentError(f"point: expected 3 finite numbers (metres, in the frame's "
                                 f"axes), got shape {r.shape}", location=("point",))
    return r


def point_jacobian(
    chain: Chain, q: ArrayLike, frame: Frame | None = None, point: ArrayLike | None = None,
    *, reference: Reference | str = Reference.BASE, rows: RowOrder | str = RowOrder.ANGULAR_FIRST,
    degrees: bool = False,
) -> Jacobian:
    """Geometric Jacobian ``(..., 6, dof)`` of the point ``point`` (metres, on the axes of
    ``frame``; default its origin) fixed to ``frame``: ``J_v,p = J_v − [r]× J_ω`` with ``r``
    the offset on the base axes.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.
    frame : str or int, optional
        A frame name or index 0..n (default: the last frame, the end-effector or the tool).
    point : array_like, shape (3,), optional
        A point fixed to ``frame``, metres on its axes (default: its origin).
    reference : {'base', 'frame'}
        The axes the rows are expressed on: the base's (default) or the frame's own.
    rows : {'angular_first', 'linear_first'}
        Row order: ``wx wy wz vx vy vz`` (default) or linear first.
    degrees : bool
        Read revolute q (and q̇) in degrees (and degrees per second).

    Returns
    -------
    ndarray, shape (..., 6, dof)
        Angular rows in rad/s and linear rows in m/s per unit q̇.
    """
    q_arr, _ = _checked(chain, q, None, degrees)
    return _point_jacobian(chain, q_arr, frame, _offset(point), reference, rows)[0]


def _point_jacobian(chain: Chain, q: FloatArray, frame: Frame | None, r: FloatArray | None,
                    reference: Reference | str, rows: RowOrder | str) -> tuple[Jacobian,
                                                                                  FloatArray]:
    """(the Jacobian in the requested layout, the point's pose ``(..., 4, 4)``)."""
    k = chain.n_links if frame is None else chain.frame_index(frame)
    pose, J = pose_and_jacobian(chain, q, k)
    if r is not None:
        r_base = pose[..., :3, :3] @ r
        J[..., 3:, :] -= np.cross(r_base[..., None, :], J[..., :3, :], axisb=-2, axisc=-2)
        pose[..., :3, 3] += r_base
    return express_jacobian(J, pose, reference, rows), pose


def twist(
    chain: Chain, q: ArrayLike, qdot: ArrayLike, frame: Frame | None = None,
    point: ArrayLike | None = None, *, reference: Reference | str = Reference.BASE,
    rows: RowOrder | str = RowOrder.ANGULAR_FIRST, degrees: bool = False,
) -> FloatArray:
    """Twist ``(..., 6)`` of ``frame`` (default the last) — of its origin, or of ``point``
    fixed to it — when the joints move at ``qdot`` (rad/s, m/s): ``ν = J q̇``, angular
    velocity in rad/s and linear velocity in m/s, on the base axes (``reference="frame"``:
    on the frame's own axes).

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.
    qdot : array_like, shape like q
        Joint velocities: rad/s (revolute), m/s (prismatic).
    frame : str or int, optional
        A frame name or index 0..n (default: the last frame, the end-effector or the tool).
    point : array_like, shape (3,), optional
        A point fixed to ``frame``, metres on its axes (default: its origin).
    reference : {'base', 'frame'}
        The axes the rows are expressed on: the base's (default) or the frame's own.
    rows : {'angular_first', 'linear_first'}
        Row order: ``wx wy wz vx vy vz`` (default) or linear first.
    degrees : bool
        Read revolute q (and q̇) in degrees (and degrees per second).

    Returns
    -------
    ndarray, shape (..., 6)
        ν: rad/s and m/s.
    """
    q_arr, qd = _checked(chain, q, qdot, degrees)
    assert qd is not None
    J = _point_jacobian(chain, q_arr, frame, _offset(point), reference, rows)[0]
    result: FloatArray = np.einsum("...ij,...j->...i", J, qd)
    return result


def jacobian_derivative(
    chain: Chain, q: ArrayLike, qdot: ArrayLike, frame: Frame | None = None,
    point: ArrayLike | None = None, *, reference: Reference | str = Reference.BASE,
    rows: RowOrder | str = RowOrder.ANGULAR_FIRST, degrees: bool = False,
) -> tuple[Jacobian, FloatArray]:
    """``(J̇, J̇ q̇)``: the time derivative ``(..., 6, dof)`` of the geometric Jacobian of
    ``frame`` along ``qdot``, and the drift term ``(..., 6)`` (rad/s², m/s²).

    Analytic: column j of a revolute joint is ``[ż_j ; ż_j × (p_k − p_j) + z_j × (ṗ_k −
    ṗ_j)]``, of a prismatic one ``[0 ; ż_j]``, with ``ż_j = ω_j × z_j`` (ω_j the angular
    velocity of frame j) and ``ṗ`` the velocities of the origins. For a ``point`` fixed to
    the frame (offset ``r`` on the base axes), ``J̇_v,p = J̇_v − [ṙ]× J_ω − [r]× J̇_ω`` with
    ``ṙ = ω_k × r``. With ``reference="frame"`` it is the derivative of the frame-projected
    Jacobian ``R_bkᵀ J``: ``R_bkᵀ (J̇ − [ω_k]× J)``.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.
    qdot : array_like, shape like q
        Joint velocities: rad/s (revolute), m/s (prismatic).
    frame : str or int, optional
        A frame name or index 0..n (default: the last frame, the end-effector or the tool).
    point : array_like, shape (3,), optional
        A point fixed to ``frame``, metres on its axes (default: its origin).
    reference : {'base', 'frame'}
        The axes the rows are expressed on: the base's (default) or the frame's own.
    rows : {'angular_first', 'linear_first'}
        Row order: ``wx wy wz vx vy vz`` (default) or linear first.
    degrees : bool
        Read revolute q (and q̇) in degrees (and degrees per second).

    Returns
    -------
    (ndarray, ndarray)
        J̇ of shape (..., 6, dof) and the drift J̇ q̇ of shape (..., 6), rad/s² and m/s².
    """
    q_arr, qd = _checked(chain, q, qdot, degrees)
    assert qd is not None
    k = chain.n_links if frame is None else chain.frame_index(frame)
    Jd = _kernel.jacobian_derivative(chain, q_arr, qd, k)
    r = _offset(point)
    if r is None and Reference(reference) is Reference.BASE:
        Jd = express_jacobian(Jd, _IDENTITY, Reference.BASE, rows)  # rows only: no pose
        return Jd, np.einsum("...ij,...j->...i", Jd, qd)
    pose, J = pose_and_jacobian(chain, q_arr, k)
    # ω_k, the angular velocity of frame k, is the angular part of its twist
    omega_k = np.einsum("...ij,...j->...i", J[..., :3, :], qd)

    def crossed(vector: FloatArray, block: FloatArray) -> FloatArray:
        """``vector × column`` for every column of a (..., 3, dof) block."""
        return np.swapaxes(np.cross(vector[..., None, :], np.swapaxes(block, -1, -2)), -1, -2)

    if r is not None:
        r_base = pose[..., :3, :3] @ r
        Jd[..., 3:, :] -= crossed(np.cross(omega_k, r_base), J[..., :3, :]) \
            + crossed(r_base, Jd[..., :3, :])
        J[..., 3:, :] -= crossed(r_base, J[..., :3, :])
    if Reference(reference) is Reference.FRAME:  # d/dt (R_bkᵀ J) = R_bkᵀ (J̇ − [ω_k]× J)
        Jd = Jd - np.concatenate([crossed(omega_k, J[..., :3, :]),
                                  crossed(omega_k, J[..., 3:, :])], axis=-2)
    Jd = express_jacobian(Jd, pose, reference, rows)
    return Jd, np.einsum("...ij,...j->...i", Jd, qd)


def analytic_jacobian(
    chain: Chain, q: ArrayLike, frame: Frame | None = None, representation: AngleSet | str =
    AngleSet.ZYX, *, point: ArrayLike | None = None, degrees: bool = False,
) -> tuple[Jacobian, tuple[str, ...]]:
    """The analytic Jacobian of ``frame`` (or of ``point`` fixed to it) and its row labels:
    ``J_a = blockdiag(E⁻¹, I) · J`` (angle rates first, then ``vx vy vz`` on the base axes),
    ``(..., 6, dof)`` for ZYX and RPY, ``(..., 7, dof)`` for quaternion rates
    (``q̇uat = ½ [0; ω] ⊗ quat``, ω on the base axes).

    Raises :class:`RepresentationSingularityError` where ZYX/RPY angles are singular
    (|cos pitch| < :data:`SINGULAR_PITCH`).

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.
    frame : str or int, optional
        A frame name or index 0..n (default: the last frame, the end-effector or the tool).
    representation : {'zyx', 'rpy', 'quaternion'}
        The orientation's rates: ZYX yaw-pitch-roll (default), URDF roll-pitch-yaw, or a unit
        quaternion.
    point : array_like, shape (3,), optional
        A point fixed to ``frame``, metres on its axes (default: its origin).
    degrees : bool
        Read revolute q (and q̇) in degrees (and degrees per second).

    Returns
    -------
    (ndarray, tuple of str)
        ``J_a`` of shape (..., 6, dof) (ZYX, RPY) or (..., 7, dof) (quaternion), and its row
        labels.
    """
    kind = AngleSet(representation)
    q_arr, _ = _checked(chain, q, None, degrees)
    J, pose = _point_jacobian(chain, q_arr, frame, _offset(point), Reference.BASE,
                              RowOrder.ANGULAR_FIRST)
    R = pose[..., :3, :3]
    if kind is AngleSet.QUATERNION:
        w, x, y, z = np.moveaxis(quaternion_from_rotation(R), -1, 0)
        E_inv = 0.5 * np.stack([np.stack([-x, -y, -z], -1), np.stack([w, z, -y], -1),
                                np.stack([-z, w, x], -1), np.stack([y, -x, w], -1)], -2)
    else:
        yaw, pitch, _ = ypr_from_rotation(R)
        cp = np.cos(pitch)
        if np.any(np.abs(cp) < SINGULAR_PITCH):
            raise RepresentationSingularityError(
                f"{kind.value} angles are singular at pitch = ±π/2 (here |cos pitch| = "
                f"{float(np.min(np.abs(cp))):.2g}): their rates are not defined; use "
                "representation 'quaternion' or the geometric Jacobian")
        cy, sy, tp = np.cos(yaw), np.sin(yaw), np.tan(pitch)
        zero, one = np.zeros_like(cy), np.ones_like(cy)
        # ω = E [ψ̇ θ̇ φ̇], E = [[0, -sψ, cψ cθ], [0, cψ, sψ cθ], [1, 0, -sθ]]; its inverse:
        E_inv = np.stack([np.stack([cy * tp, sy * tp, one], -1),
                          np.stack([-sy, cy, zero], -1),
                          np.stack([cy / cp, sy / cp, zero], -1)], -2)
        if kind is AngleSet.RPY:
            E_inv = E_inv[..., ::-1, :]
    rates = E_inv @ J[..., :3, :]
    return np.concatenate([rates, J[..., 3:, :]], axis=-2), (*ANGLE_ROWS[kind], "vx", "vy",
                                                              "vz")
