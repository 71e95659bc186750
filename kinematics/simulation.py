"""Kinematic simulation: the cartesian control law of :mod:`kinematics.control` integrated by
Euler steps, joint limits clamped (and reported), one goal or a batch of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._types import ArrayLike, FloatArray, Transform
from .chain import Chain, joint_velocity_limits, position_bounds
from .control import joint_velocities, pose_error, reference_twist
from .exceptions import ArgumentError
from .forward import (
    Frame,
    check_chain_configuration,
    pose_and_jacobian,
)
from .validation import MAX_LENGTH

__all__ = [
    "Simulation",
    "simulate",
]


@dataclass(frozen=True)
class Simulation:
    """A kinematic simulation's time series (batch axis, if any, after time).

    ``t`` (T,) s; ``q`` (T, ..., dof); ``qdot`` (T - 1, ..., dof) the commanded velocities
    after the velocity limits; ``poses`` (T, ..., 4, 4) of the controlled frame;
    ``angular_error`` and ``linear_error`` (T, ...) the norms of ρ (rad) and e (m);
    ``converged`` (...) whether both fell within tolerance, ``steps`` (...) when (or the number
    of steps taken); ``clamped`` (..., dof) whether a joint was held at a position limit."""

    t: FloatArray
    q: FloatArray
    qdot: FloatArray
    poses: Transform
    angular_error: FloatArray
    linear_error: FloatArray
    converged: np.ndarray
    steps: np.ndarray
    clamped: np.ndarray


def simulate(
    chain: Chain, q0: ArrayLike, goal: ArrayLike, *, frame: Frame | None = None,
    dt: float = 0.01, duration: float = 10.0, k_a: float = 1.0, k_l: float = 1.0,
    damping: float = 0.0, tolerance: tuple[float, float] = (1e-4, 1e-3),
    limits: ArrayLike | None = None, velocity_limits: ArrayLike | None = None,
    max_angular: float | None = None, max_linear: float | None = None,
) -> Simulation:
    """Drive ``frame`` (default: the last, e.g. the tool) from ``q0`` to the pose ``goal``
    (``(4, 4)``, or ``(N, 4, 4)`` with ``q0`` ``(N, dof)`` for a batch) by the cartesian
    control law and Euler steps ``q ← clamp(q + q̇* dt)``, until ``duration`` or until the
    linear and angular errors are within ``tolerance`` (m, rad).

    Position limits (``limits`` = [lower, upper], default the chain's) clamp q and are
    reported; ``velocity_limits`` (dof,; default the chain's, where it has them) scale q̇*
    down uniformly so that no joint exceeds its limit (the direction of motion is kept).

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q0 : array_like, shape (dof,) or (N, dof)
        The start: rad, m.
    goal : array_like, shape (4, 4) or (N, 4, 4)
        The goal pose(s) of ``frame``, base frame, metres.
    frame : str or int, optional
        A frame name or index 0..n (default: the last frame, the end-effector or the tool).
    dt : float
        The Euler step, s.
    duration : float
        The longest run, s.
    k_a : float
        Angular gain, 1/s.
    k_l : float
        Linear gain, 1/s.
    damping : float
        λ of the damped least squares (0: the pseudo-inverse).
    tolerance : (float, float)
        Arrival: metres, radians.
    limits : array_like, shape (2, dof), optional
        [lower, upper] (default: the chain's).
    velocity_limits : array_like, shape (dof,), optional
        rad/s, m/s (default: the chain's).
    max_angular : float, optional
        Saturation, rad/s.
    max_linear : float, optional
        Saturation, m/s.

    Returns
    -------
    Simulation
        The time series: t (T,), q (T, ..., dof), q̇ (T - 1, ..., dof), poses (T, ..., 4, 4),
        the error norms, arrival.
    """
    q = np.array(check_chain_configuration(chain, q0))
    T_goal = np.asarray(goal, dtype=np.float64)
    if T_goal.shape != (*q.shape[:-1], 4, 4):
        raise ArgumentError(f"goal: expected shape {(*q.shape[:-1], 4, 4)} for q0 of "
                                 f"shape {q.shape}, got {T_goal.shape}", location=("goal",))
    if not dt > 0 or not duration > 0:
        raise ArgumentError("dt and duration must be positive", location=("dt",))
    lower, upper = position_bounds(chain, limits)
    v_max = (joint_velocity_limits(chain) if velocity_limits is None
             else np.asarray(velocity_limits, dtype=np.float64))
    k = chain.n_links if frame is None else chain.frame_index(frame)
    steps = int(np.ceil(duration / dt))
    qs, qdots, poses, ang, lin = [], [], [], [], []
    done = np.zeros(q.shape[:-1], dtype=bool)
    when = np.full(q.shape[:-1], steps, dtype=np.int64)
    clamped = np.zeros(q.shape, dtype=bool)
    prismatic = list(chain.prismatic_columns)
    for step in range(steps + 1):
        T, J = pose_and_jacobian(chain, q, k)
        rho, e = pose_error(T, T_goal)
        a, b = np.linalg.norm(rho, axis=-1), np.linalg.norm(e, axis=-1)
        qs.append(q.copy())
        poses.append(np.array(T))
        ang.append(a)
        lin.append(b)
        reached = (b <= tolerance[0]) & (a <= tolerance[1]) & ~done
        when = np.where(reached, step, when)
        done |= reached
        if step == steps or done.all():
            break
        qdot = joint_velocities(J, reference_twist(
            rho, e, k_a=k_a, k_l=k_l, max_angular=max_angular, max_linear=max_linear),
            damping=damping)
        if v_max is not None:
            ratio = np.max(np.abs(qdot) / v_max, axis=-1, keepdims=True)
            qdot = qdot / np.maximum(ratio, 1.0)
        qdot = np.where(done[..., None], 0.0, qdot)  # arrived: hold still
        qdots.append(qdot)
        moved = q + qdot * dt
        q = np.clip(moved, lower, upper)
        clamped |= q != moved
        if not (np.abs(q[..., prismatic]) <= MAX_LENGTH).all() or not np.isfinite(q).all():
            raise ArgumentError(
                f"the simulation diverges at t = {(step + 1) * dt:g} s (a joint beyond "
                f"{MAX_LENGTH:g} m or float64): Euler steps overshoot where a gain times dt "
                f"exceeds 2 (k_l dt = {k_l * dt:g}, k_a dt = {k_a * dt:g}); take a smaller "
                "dt or smaller gains", location=("dt",))
    count = len(qs)
    return Simulation(t=np.arange(count, dtype=np.float64) * dt, q=np.array(qs),
                      qdot=np.array(qdots), poses=np.array(poses), angular_error=np.array(ang),
                      linear_error=np.array(lin), converged=done, steps=when,
                      clamped=clamped)
