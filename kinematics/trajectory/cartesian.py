"""A straight line in Cartesian space, followed by inverse kinematics on one branch: position
interpolated, orientation by the shortest rotation (SLERP), timed by a quintic or
trapezoidal law on the path parameter; each sample solved from the one before, within the
joint limits, stopped at the first sample that fails (as MoveIt's ``GetCartesianPath``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .. import _ik_kernel
from .._kernel import plan as _plan
from .._types import ArrayLike, FloatArray, Transform
from ..chain import Chain, position_bounds
from ..control import pose_error
from ..exceptions import ArgumentError
from ..forward import Frame, check_chain_configuration, jacobian, pose_and_jacobian
from ..ik import IK_ITERATIONS, LM_BIAS, inverse_kinematics
from ..jacobians import jacobian_derivative
from ..transforms import rotation_from_rotation_vector, rotation_vector
from ..validation import check_transform
from .joint import Trajectory, quintic, trapezoidal

__all__ = ["JUMP_THRESHOLD", "SINGULAR_TOLERANCE", "CartesianPath", "PathFailure",
           "cartesian_line", "line_poses"]

JUMP_THRESHOLD = 0.1
"""Default largest change of any joint between two samples (rad or m), MoveIt's absolute
jump threshold: beyond it the solution has left the branch (a wrist flip, an elbow)."""
SINGULAR_TOLERANCE = 1e-2
"""Where a path fails, a Jacobian whose smallest singular value is below this share of its
largest is singular. Measured on 2,000 q uniform within each built-in's limits: 5 % of them
have σ_min / σ_max below 0.002-0.011, half below 0.04-0.1 (the rows mix rad/s and m/s)."""
CONTINUOUS = 0.5
"""A step beyond the jump threshold that differs from the one the Jacobian predicts by less
than this share of it is continuous motion (the samples are too far apart), not a change of
branch."""
DAMPING = 1e-12
"""δ of the damped least squares that turns the line's twist into q̇ and q̈ (rad², m²)."""
AT_LIMIT = 1e-9
"""A joint this close to a position limit (rad or m) is held by it."""

Law = Literal["quintic", "trapezoidal"]
Reason = Literal["unreachable", "limit", "singularity", "jump"]


@dataclass(frozen=True)
class PathFailure:
    """Where a Cartesian path stops: the sample ``index`` and its time ``t`` (s), the
    ``reason`` and a sentence for a user."""

    index: int
    t: float
    reason: Reason
    message: str


@dataclass(frozen=True)
class CartesianPath:
    """A Cartesian line and its joint trajectory: ``poses`` (N, 4, 4) and path parameter
    ``s`` (N,) of every planned sample; ``trajectory`` the samples solved before ``failure``
    (None: all of them), with ``qd`` and ``qdd`` from the Jacobian and the line's twist."""

    poses: Transform
    s: FloatArray
    trajectory: Trajectory
    failure: PathFailure | None


def line_poses(start: ArrayLike, end: ArrayLike, s: ArrayLike) -> Transform:
    """Poses (N, 4, 4) at path parameters ``s`` (N,) in [0, 1] from ``start`` to ``end``
    (4, 4): the position on the straight segment, the rotation ``Ra exp(s log(Raᵀ Rb))``
    (the shortest rotation, SLERP; metres, base frame).

    Parameters
    ----------
    start : array_like, shape (4, 4)
        The pose at s = 0, metres.
    end : array_like, shape (4, 4)
        The pose at s = 1.
    s : array_like, shape (N,)
        Path parameters.

    Returns
    -------
    ndarray, shape (N, 4, 4)
        The poses, metres.
    """
    A, B = check_transform(start), check_transform(end)
    s_arr = np.asarray(s, dtype=np.float64)
    turn = rotation_vector(A[:3, :3].T @ B[:3, :3])  # θh on A's axes, θ ≤ π: the shortest
    poses = np.broadcast_to(np.eye(4), (s_arr.size, 4, 4)).copy()
    poses[:, :3, :3] = A[:3, :3] @ rotation_from_rotation_vector(s_arr[:, None] * turn)
    poses[:, :3, 3] = A[:3, 3] + s_arr[:, None] * (B[:3, 3] - A[:3, 3])
    return poses


def cartesian_line(
    chain: Chain, start: ArrayLike, end: ArrayLike, *, duration: float,
    law: Law = "quintic", q0: ArrayLike | None = None, frame: Frame | None = None,
    samples: int | None = None, rate: float | None = None,
    jump_threshold: float = JUMP_THRESHOLD, limits: ArrayLike | None = None,
    position_tolerance: float = 1e-6, angle_tolerance: float = 1e-5,
    singular_tolerance: float = SINGULAR_TOLERANCE,
) -> CartesianPath:
    """``frame`` (default: the last) on the straight line from the pose ``start`` to
    ``end`` (4, 4; base frame, metres) in ``duration`` s, the path parameter timed by the
    ``law`` (quintic or trapezoidal, at rest at both ends), sampled at ``samples`` (default
    100) or ``rate`` Hz; q at each sample by inverse kinematics within the joint limits (the
    chain's, or ``limits``): the first from ``q0`` (default: the middle of the limits) with
    random restarts, each later one from the sample before, on the same branch.

    It stops at the first sample that fails, and says why: ``unreachable`` (beyond the
    chain's reach, or no solution anywhere), ``limit`` (the line leaves the joint limits),
    ``singularity`` (the Jacobian where it stops has σ_min / σ_max below
    ``singular_tolerance``), ``jump`` (a joint moves more than ``jump_threshold`` rad or m
    between samples, or the pose is only reached on another branch); the samples before it
    are returned.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    start : array_like, shape (4, 4)
        The pose of ``frame`` at the start, base frame, metres.
    end : array_like, shape (4, 4)
        Its pose at the end.
    duration : float
        Seconds.
    law : {'quintic', 'trapezoidal'}
        The time law of the path parameter.
    q0 : array_like, shape (dof,), optional
        Where the first solve starts (rad, m): picks the branch.
    frame : str or int, optional
        A frame name or index 0..n (default: the last frame, the end-effector or the tool).
    samples : int, optional
        Samples in all, equally spaced from 0 to the duration (default 100).
    rate : float, optional
        Samples per second (Hz) instead: every 1 / rate s, the duration itself last.
    jump_threshold : float
        Rad or m per sample.
    limits : array_like, shape (2, dof), optional
        [lower, upper], within the chain's.
    position_tolerance : float
        Metres, at each sample.
    angle_tolerance : float
        Radians, at each sample.
    singular_tolerance : float
        Of σ_min / σ_max.

    Returns
    -------
    CartesianPath
        The poses, the path parameter, the joint trajectory solved and the failure, if any.
    """
    if law not in ("quintic", "trapezoidal"):
        raise ArgumentError(f"law: 'quintic' or 'trapezoidal', got {law!r}", location=("law",))
    if not jump_threshold > 0:
        raise ArgumentError(f"jump_threshold: positive, got {jump_threshold}",
                            location=("jump_threshold",))
    profile = (quintic if law == "quintic" else trapezoidal)(
        [0.0], [1.0], duration=duration, samples=samples, rate=rate)
    s = profile.q[:, 0]
    poses = line_poses(start, end, s)
    k = chain.n_links if frame is None else chain.frame_index(frame)
    lower, upper = position_bounds(chain, limits)
    seed = None if q0 is None else check_chain_configuration(chain, q0)
    if seed is not None and seed.ndim != 1:
        raise ArgumentError("q0: one configuration", location=("q0",))
    first = inverse_kinematics(chain, poses[0], frame=k, q0=seed, limits=limits,
                               position_tolerance=position_tolerance,
                               angle_tolerance=angle_tolerance)
    if not first.success:  # its closest pose found
        q, met = first.q[None], 0
    else:
        p = _plan(chain)
        rest, _, followed = _ik_kernel.follow(
            p.zero, p.kind, p.column, k, poses[1:], first.q, np.ascontiguousarray(lower),
            np.ascontiguousarray(upper), np.array(chain.revolute_mask), np.ones(6),
            position_tolerance, angle_tolerance, IK_ITERATIONS, LM_BIAS)
        met = followed + 1
        q = np.vstack([first.q[None], rest])
    steps = np.max(np.abs(np.diff(q[:met], axis=0)), axis=1, initial=0.0)
    jumps = np.flatnonzero(steps > jump_threshold)
    failure = None
    if jumps.size:
        i = int(jumps[0]) + 1
        failure = _jump(chain, k, q[i - 1], q[i], poses[i], jump_threshold,
                        singular_tolerance, i, float(profile.t[i]))
        met = i
    elif met < len(s):
        failure = _failed(chain, k, poses[met], None if met == 0 else q[met - 1], q[met],
                          lower, upper, limits, singular_tolerance, met, float(profile.t[met]),
                          first.reason if met == 0 and not first.reachable else None)
    t, solved = profile.t[:met], np.ascontiguousarray(q[:met])
    qd, qdd = _rates(chain, k, solved, _line_twist(poses[0], poses[-1]),
                     profile.qd[:met, 0], profile.qdd[:met, 0])
    return CartesianPath(poses=poses, s=s, failure=failure,
                         trajectory=Trajectory(t=t, q=solved, qd=qd, qdd=qdd,
                                               duration=float(t[-1]) if met else 0.0))


def _line_twist(start: Transform, end: Transform) -> FloatArray:
    """The line's twist per unit ṡ (6,): ``[Ra θh; pb − pa]`` (rad, m; base axes, angular
    first): the rotation turns about one fixed axis, the origin moves along one line."""
    turn = rotation_vector(start[:3, :3].T @ end[:3, :3])
    return np.concatenate([start[:3, :3] @ turn, end[:3, 3] - start[:3, 3]])


def _rates(chain: Chain, frame: int, q: FloatArray, direction: FloatArray, sd: FloatArray,
           sdd: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``q̇ = J⁺ ṡ ξ`` and ``q̈ = J⁺ (s̈ ξ − J̇ q̇)`` at each sample (N, dof), ξ the twist per
    unit ṡ: the rates of the path the solver follows, free of its tolerance's noise."""
    if not len(q):
        return np.zeros_like(q), np.zeros_like(q)
    J = jacobian(chain, q, frame)
    qd = _least_squares(J, sd[:, None] * direction)
    _, drift = jacobian_derivative(chain, q, qd, frame)
    return qd, _least_squares(J, sdd[:, None] * direction - drift)


def _least_squares(J: FloatArray, b: FloatArray) -> FloatArray:
    """``J⁺ b`` (N, dof) for J (N, 6, dof), b (N, 6), by the normal equations of the smaller
    side, damped by :data:`DAMPING` (finite at a singular sample; an SVD per sample took
    30 ms for 1,000 of the Panda's, this 2 ms)."""
    Jt = np.swapaxes(J, 1, 2)
    x: FloatArray
    if J.shape[2] >= 6:  # Jᵀ (J Jᵀ + δ I)⁻¹ b: the least-norm q̇
        x = np.einsum("nij,nj->ni", Jt, np.linalg.solve(
            J @ Jt + DAMPING * np.eye(6), b[..., None])[..., 0])
    else:
        x = np.linalg.solve(Jt @ J + DAMPING * np.eye(J.shape[2]),
                            np.einsum("nij,nj->ni", Jt, b)[..., None])[..., 0]
    return x


def _singular(chain: Chain, frame: int, q: FloatArray, tolerance: float) -> bool:
    sigma = np.linalg.svd(jacobian(chain, q, frame), compute_uv=False)  # min(6, dof)
    return bool(sigma[-1] < tolerance * sigma[0])


def _jump(chain: Chain, frame: int, before: FloatArray, after: FloatArray, goal: Transform,
          threshold: float, tolerance: float, index: int, t: float) -> PathFailure:
    """A step beyond the threshold: a singularity where the Jacobian at either end is
    singular, else a jump; continuous (the step the Jacobian at ``before`` asks for, ``J⁺``
    of the pose error) or to another branch, as the message says."""
    step = after - before
    size = float(np.max(np.abs(step)))
    if _singular(chain, frame, before, tolerance) or _singular(chain, frame, after, tolerance):
        return PathFailure(index, t, "singularity", f"a singularity at sample {index}: a joint "
                           f"moves {size:.4g} between samples, more than the threshold "
                           f"{threshold:.4g}")
    T, J = pose_and_jacobian(chain, before, frame)
    rho, e = pose_error(T, goal)
    predicted = np.linalg.pinv(J) @ np.concatenate([rho, e])
    how = ("continuously, faster than the samples allow" if np.linalg.norm(step - predicted)
           <= CONTINUOUS * np.linalg.norm(step) else "to another branch")
    joint = chain.joint_names[int(np.argmax(np.abs(step)))]
    return PathFailure(index, t, "jump", f"joint {joint} moves {size:.4g} at sample {index}, "
                       f"more than the threshold {threshold:.4g}: {how}")


def _failed(chain: Chain, frame: int, goal: Transform, before: FloatArray | None,
            closest: FloatArray, lower: FloatArray, upper: FloatArray,
            limits: ArrayLike | None, tolerance: float, index: int, t: float,
            beyond: str | list[str | None] | None) -> PathFailure:
    """Why the pose at sample ``index`` was not met from the sample ``before``."""
    if beyond is not None:
        return PathFailure(index, t, "unreachable", f"sample {index} is unreachable: {beyond}")
    anywhere = inverse_kinematics(chain, goal, frame=frame, q0=before, limits=limits)
    if not anywhere.reachable:
        return PathFailure(index, t, "unreachable",
                           f"sample {index} is unreachable: {anywhere.reason}")
    held = (np.abs(closest - lower) <= AT_LIMIT) | (np.abs(closest - upper) <= AT_LIMIT)
    if before is not None and _singular(chain, frame, before, tolerance):
        return PathFailure(index, t, "singularity", f"a singularity at sample {index}")
    if not anywhere.success:
        free = inverse_kinematics(chain, goal, frame=frame, q0=before,
                                  limits=np.array([np.full(chain.dof, -np.inf),
                                                   np.full(chain.dof, np.inf)]))
        if not free.success:
            return PathFailure(index, t, "unreachable", f"sample {index} is unreachable: no "
                               "solution found")
        return PathFailure(index, t, "limit", f"sample {index} lies beyond the joint limits")
    if held.any():
        joint = chain.joint_names[int(np.flatnonzero(held)[0])]
        return PathFailure(index, t, "limit", f"joint {joint} is held at its limit at "
                           f"sample {index}")
    return PathFailure(index, t, "jump", f"sample {index} is reached only on another branch")
