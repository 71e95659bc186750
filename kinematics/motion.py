"""Motion: the course's next assignment (a tool frame, cartesian control, kinematic
simulation) and inverse kinematics, built on the forward kinematics and the Jacobian.

Conventions (``shared/DESIGN.md``): the pose error of a frame at pose ``T`` towards ``T_goal``
is ``(ρ, e)`` with ``e = p_goal − p`` (metres, base axes) and ``ρ = θ h`` the rotation vector
of ``R_goal Rᵀ`` (radians, base axes; the course's "vector lemma"): turning the frame by ρ
brings it onto the goal. The reference twist is ``ν* = [k_a ρ; k_l e]`` (angular first), the
joint velocities ``q̇* = J⁺ ν*``. Every function takes one configuration or a batch (batch
axis first), and the batch runs vectorised.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _ik_kernel
from ._kernel import plan as _plan
from ._types import ArrayLike, FloatArray, Jacobian, Transform
from .chain import Chain, JointType, Link
from .exceptions import ConfigurationError
from .forward import (
    Frame,
    base_transforms,
    check_chain_configuration,
    pose_and_jacobian,
)
from .transforms import rotation_from_ypr, transform_from

__all__ = [
    "IKResult",
    "Simulation",
    "inverse_kinematics",
    "joint_limits",
    "joint_velocities",
    "pose_error",
    "reference_twist",
    "rotation_vector",
    "simulate",
    "with_tool",
]


def with_tool(chain: Chain, eTt: ArrayLike | None = None, *, ypr: ArrayLike | None = None,
              origin: ArrayLike | None = None, name: str = "t") -> Chain:
    """``chain`` with a tool frame rigidly attached to its last frame, given as ``eTt`` (4x4)
    or as a yaw-pitch-roll rotation ``Rz(ψ) Ry(θ) Rx(φ)`` (radians) and an origin (metres,
    in the end-effector's axes). The tool becomes the last frame: every function's default."""
    if eTt is None:
        angles = np.zeros(3) if ypr is None else np.asarray(ypr, dtype=np.float64)
        if angles.shape != (3,):
            raise ConfigurationError(f"ypr: expected 3 angles, got shape {angles.shape}",
                                     location=("ypr",))
        eTt = transform_from(rotation_from_ypr(*angles),
                             np.zeros(3) if origin is None else origin)
    return Chain(links=(*chain.links, Link(np.asarray(eTt, dtype=np.float64), JointType.FIXED,
                                           name=name)),
                 name=chain.name, base_name=chain.base_name)


def _vee(M: FloatArray) -> FloatArray:
    """The vector ``(M[2,1], M[0,2], M[1,0])`` of (the skew part of) 3x3 matrices."""
    return np.stack([M[..., 2, 1], M[..., 0, 2], M[..., 1, 0]], axis=-1)


def rotation_vector(R: ArrayLike) -> FloatArray:
    """``θ h`` of rotation matrices ``(..., 3, 3)`` (θ in [0, π]): accurate near θ = 0 (series
    of θ / sin θ) and near θ = π, where the skew part vanishes and the axis comes from the
    symmetric part instead, ``h hᵀ = ((R + Rᵀ)/2 − cos θ I) / (1 − cos θ)``, signed by the
    skew part."""
    M = np.asarray(R, dtype=np.float64)
    skew = _vee(M - np.swapaxes(M, -1, -2)) / 2  # sin θ · h
    s = np.linalg.norm(skew, axis=-1)
    c = np.clip((np.trace(M, axis1=-2, axis2=-1) - 1) / 2, -1.0, 1.0)
    theta = np.arctan2(s, c)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(s > 1e-12, theta / s, 1.0 + theta ** 2 / 6)  # θ/sin θ, its series
    result = skew * scale[..., None]
    near_pi = c < -0.99
    if np.any(near_pi):
        sym = (M[near_pi] + np.swapaxes(M[near_pi], -1, -2)) / 2
        cn = c[near_pi][..., None, None]
        B = (sym - cn * np.eye(3)) / (1 - cn)  # = h hᵀ exactly
        column = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
        h = B[np.arange(len(B)), :, column]
        h /= np.linalg.norm(h, axis=-1, keepdims=True)
        sign = np.sign(np.sum(h * skew[near_pi], axis=-1))
        h *= np.where(sign == 0, 1.0, sign)[..., None]
        result[near_pi] = h * theta[near_pi][..., None]
    return result


def pose_error(T: ArrayLike, T_goal: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """``(ρ, e)`` from pose ``T`` to ``T_goal`` (both ``(..., 4, 4)`` in the base frame):
    ρ the rotation vector of ``R_goal Rᵀ`` (rad, base axes), e = ``p_goal − p`` (m)."""
    A, G = np.asarray(T, dtype=np.float64), np.asarray(T_goal, dtype=np.float64)
    R_err = G[..., :3, :3] @ np.swapaxes(A[..., :3, :3], -1, -2)
    return rotation_vector(R_err), G[..., :3, 3] - A[..., :3, 3]


def _saturated(v: FloatArray, limit: float | None) -> FloatArray:
    if limit is None:
        return v
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return v * np.minimum(1.0, limit / np.maximum(norm, 1e-300))


def reference_twist(angular: ArrayLike, linear: ArrayLike, *, k_a: float, k_l: float,
                    feedforward: ArrayLike | None = None, max_angular: float | None = None,
                    max_linear: float | None = None) -> FloatArray:
    """The cartesian control law ``ν* = [k_a ρ; k_l e] + ν_goal`` (``(..., 6)``, rad/s and m/s,
    angular first), each part's norm then saturated at ``max_angular`` / ``max_linear``."""
    twist = np.concatenate([k_a * np.asarray(angular, dtype=np.float64),
                            k_l * np.asarray(linear, dtype=np.float64)], axis=-1)
    if feedforward is not None:
        twist = twist + np.asarray(feedforward, dtype=np.float64)
    return np.concatenate([_saturated(twist[..., :3], max_angular),
                           _saturated(twist[..., 3:], max_linear)], axis=-1)


def joint_velocities(J: Jacobian, twist: ArrayLike, *, damping: float = 0.0) -> FloatArray:
    """``q̇ = J⁺ ν``: the plain pseudo-inverse (``damping`` 0, as the course uses), or the
    damped least squares ``Jᵀ (J Jᵀ + λ² I)⁻¹ ν`` with ``λ = damping``, which stays bounded
    near singularities at the price of a tracking error of order λ²."""
    J_arr = np.asarray(J, dtype=np.float64)
    nu = np.asarray(twist, dtype=np.float64)
    if damping == 0.0:
        return np.einsum("...ij,...j->...i", np.linalg.pinv(J_arr), nu)
    JJt = J_arr @ np.swapaxes(J_arr, -1, -2) + damping ** 2 * np.eye(J_arr.shape[-2])
    return np.einsum("...ji,...j->...i", J_arr, np.linalg.solve(JJt, nu[..., None])[..., 0])


def joint_limits(chain: Chain) -> tuple[FloatArray, FloatArray]:
    """(lower, upper) of every joint, in q order, from the chain's limits (±inf where none)."""
    lower, upper = np.full(chain.dof, -np.inf), np.full(chain.dof, np.inf)
    for col, j in enumerate(chain.moving_links):
        limits = chain.links[j - 1].limits
        if limits is not None:
            lower[col] = -np.inf if limits.lower is None else limits.lower
            upper[col] = np.inf if limits.upper is None else limits.upper
    return lower, upper


def joint_velocity_limits(chain: Chain) -> FloatArray | None:
    """Every joint's velocity limit in q order (rad/s or m/s; inf where none), or None when
    the chain has none at all."""
    limits = [chain.links[j - 1].limits for j in chain.moving_links]
    speeds = [None if lim is None else lim.velocity for lim in limits]
    if all(v is None for v in speeds):
        return None
    return np.array([np.inf if v is None else v for v in speeds])


def _bounds(chain: Chain, limits: ArrayLike | None) -> tuple[FloatArray, FloatArray]:
    if limits is None:
        return joint_limits(chain)
    bounds = np.asarray(limits, dtype=np.float64)
    if bounds.shape != (2, chain.dof) or np.any(bounds[0] > bounds[1]):
        raise ConfigurationError(f"limits: expected [lower, upper] with {chain.dof} values "
                                 "each, lower ≤ upper", location=("limits",))
    return bounds[0], bounds[1]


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
    """
    q = np.array(check_chain_configuration(chain, q0))
    T_goal = np.asarray(goal, dtype=np.float64)
    if T_goal.shape != (*q.shape[:-1], 4, 4):
        raise ConfigurationError(f"goal: expected shape {(*q.shape[:-1], 4, 4)} for q0 of "
                                 f"shape {q.shape}, got {T_goal.shape}", location=("goal",))
    if not dt > 0 or not duration > 0:
        raise ConfigurationError("dt and duration must be positive", location=("dt",))
    lower, upper = _bounds(chain, limits)
    v_max = (joint_velocity_limits(chain) if velocity_limits is None
             else np.asarray(velocity_limits, dtype=np.float64))
    k = chain.n_links if frame is None else chain.frame_index(frame)
    steps = int(np.ceil(duration / dt))
    qs, qdots, poses, ang, lin = [], [], [], [], []
    done = np.zeros(q.shape[:-1], dtype=bool)
    when = np.full(q.shape[:-1], steps, dtype=np.int64)
    clamped = np.zeros(q.shape, dtype=bool)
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
    count = len(qs)
    return Simulation(t=np.arange(count, dtype=np.float64) * dt, q=np.array(qs),
                      qdot=np.array(qdots), poses=np.array(poses), angular_error=np.array(ang),
                      linear_error=np.array(lin), converged=done, steps=when,
                      clamped=clamped)


@dataclass(frozen=True)
class IKResult:
    """Inverse kinematics' answer: ``q`` (..., dof) — the solution, or the closest pose found
    —, ``success`` (...), ``iterations`` (...) (summed over restarts), the final
    ``position_error`` (m) and ``angle_error`` (rad) of the components the mask keeps, and
    ``reachable`` (...): False where the goal lies beyond the chain's reach (``reason`` then
    says by how much). ``solutions`` (k, dof), for one goal asked for several: distinct
    solutions, each verified, the nearest to q0 first."""

    q: FloatArray
    success: np.ndarray
    iterations: np.ndarray
    position_error: FloatArray
    angle_error: FloatArray
    reachable: np.ndarray = field(default_factory=lambda: np.array(True))
    reason: list[str | None] | str | None = None
    solutions: FloatArray | None = None


LM_BIAS = 1e-9
"""The floor of the Levenberg–Marquardt damping (rad², m²): far below the squared singular
values of a working arm's Jacobian, so that convergence stays fast even for goals close to a
singularity, yet not zero there. Measured: a floor of 1e-6 left 1.9 % of the Stanford arm's
random goals (those with the wrist near the base axis) short of 1e-6 m after 11 × 100
iterations; 1e-9 solves all of them, in a third of the time."""
IK_ITERATIONS, IK_RESTARTS = 50, 100
"""Defaults: iterations per attempt (an attempt also ends after 8 without progress) and
random restarts. Measured on the built-in robots within their published limits (1,000
random goals each, benchmarks/bench_motion.py): 100 % success; with 10 restarts the Panda
reaches 95 %."""
DISTINCT = 1e-3
"""Two solutions are distinct when some joint differs by more than this (rad or m)."""


def _reach_bound(chain: Chain, frame: int, upper: FloatArray, lower: FloatArray
                 ) -> tuple[FloatArray, float]:
    """The origin of the first moving joint (fixed by the links before it, in the base
    frame) and an upper bound of the distance from it to ``frame``'s origin (metres): the
    links' translations after it, plus each prismatic joint's largest travel."""
    moving = [j for j in chain.moving_links if j <= frame]
    if not moving:
        return np.zeros(3), 0.0
    first = moving[0]
    origin = np.asarray(base_transforms(chain, np.zeros(chain.dof))[first])[:3, 3]
    bound = float(np.linalg.norm(chain.zero_transforms[first:frame, :3, 3], axis=1).sum())
    for col, j in enumerate(chain.moving_links):
        if j <= frame and chain.joint_types[j - 1] is JointType.PRISMATIC:
            bound += max(abs(lower[col]), abs(upper[col]))  # inf without limits
    return origin, bound


def _sampling_box(chain: Chain, lower: FloatArray, upper: FloatArray
                  ) -> tuple[FloatArray, FloatArray]:
    """Where random starts are drawn: within the limits; joints without a limit in [−π, π]
    (revolute) or [−0.5, 0.5] m (prismatic)."""
    span = chain.memo("random span", lambda c: np.where(
        np.isin(np.arange(c.dof), c.prismatic_columns), 0.5, np.pi))
    return np.where(np.isfinite(lower), lower, -span), np.where(np.isfinite(upper), upper, span)


def inverse_kinematics(
    chain: Chain, goal: ArrayLike, *, frame: Frame | None = None, q0: ArrayLike | None = None,
    mask: ArrayLike | None = None, position_tolerance: float = 1e-6,
    angle_tolerance: float = 1e-5, max_iterations: int = IK_ITERATIONS,
    restarts: int = IK_RESTARTS, seed: int = 0, limits: ArrayLike | None = None,
    solutions: int = 1, threads: int = 1,
) -> IKResult:
    """q that puts ``frame`` (default: the last) at ``goal`` (``(4, 4)`` or ``(N, 4, 4)``),
    within the joint limits (the chain's, or ``limits``), by compiled Levenberg–Marquardt
    (:mod:`._ik_kernel`).

    Each iteration solves ``(Jᵀ W J + λ I) Δq = Jᵀ W r`` for the pose error ``r = [ρ; e]``,
    with W the ``mask`` (6 weights on ``wx wy wz vx vy vz``, default all 1; e.g. zeros on the
    angular rows for position only) and λ by Sugihara's rule ``λ = ½ rᵀ W r + w`` (w =
    :data:`LM_BIAS`). Each angle is first turned by whole turns into its limits where it
    can; even attempts then clamp the step into the limits, odd attempts step freely and
    count only if they end within them. An attempt ends after ``max_iterations``, or after 8
    without progress; then the next of ``restarts`` starts, seeded by ``seed``,
    uniform within the limits (revolute joints without limits in [−π, π]). The first start
    is ``q0`` (default: the middle of each joint's limits, or 0). Success is checked by the
    forward kinematics; a goal not met answers with the closest pose found, and a goal
    farther than the chain can reach is marked ``reachable`` False with its reason.

    ``solutions`` > 1 (one goal): up to that many distinct solutions, the nearest to q0
    first; every restart is then an independent attempt.
    """
    T_goal = np.asarray(goal, dtype=np.float64)
    batch = T_goal.ndim == 3
    goals = T_goal if batch else T_goal[None]
    if goals.shape[1:] != (4, 4):
        raise ConfigurationError(f"goal: expected (4, 4) or (N, 4, 4), got {T_goal.shape}",
                                 location=("goal",))
    if solutions < 1 or (solutions > 1 and batch):
        raise ConfigurationError("solutions: at least 1, and more than 1 for one goal only",
                                 location=("solutions",))
    N = goals.shape[0]
    lower, upper = _bounds(chain, limits)
    W = np.ones(6) if mask is None else np.asarray(mask, dtype=np.float64)
    if W.shape != (6,) or np.any(W < 0) or not np.any(W > 0):
        raise ConfigurationError("mask: expected 6 non-negative weights, not all zero",
                                 location=("mask",))
    if q0 is None:
        finite = np.isfinite(lower) & np.isfinite(upper)
        middle = np.clip(np.zeros(chain.dof), lower, upper)
        middle[finite] = (lower[finite] + upper[finite]) / 2
        first = np.tile(middle, (N, 1))
    else:
        first = np.array(check_chain_configuration(chain, q0), dtype=np.float64)
        first = np.broadcast_to(first, (N, chain.dof)).copy()
    k = chain.n_links if frame is None else chain.frame_index(frame)
    p = _plan(chain)
    revolute = chain.memo("revolute mask", lambda c: ~np.isin(np.arange(c.dof),
                                                            c.prismatic_columns))
    attempts = restarts + 1
    sample_low, sample_high = _sampling_box(chain, lower, upper)

    def run(goals_: FloatArray, first_: FloatArray, attempts_: int, seed_: int
            ) -> tuple[FloatArray, FloatArray]:
        return _ik_kernel.solve(p.zero, p.kind, p.column, k, goals_, first_, attempts_, seed_,
                                sample_low, sample_high, lower, upper, revolute, W,
                                position_tolerance, angle_tolerance, max_iterations, LM_BIAS,
                                threads=threads)

    found = None
    if solutions == 1:  # random starts drawn in the kernel: memory O(N · dof)
        q, out = run(goals, first, attempts, seed)
    else:  # each start an attempt of its own: every solution it finds is kept
        rng = np.random.default_rng(seed)
        starts = np.vstack([first[:1], _random_q(chain, rng, attempts - 1, lower, upper)])
        qs, outs = run(np.repeat(goals, attempts, axis=0), starts, 1, seed)
        kept: list[int] = []  # rows of distinct solutions
        for row in np.flatnonzero(outs[:, 0] > 0):
            if all(np.abs(qs[row] - qs[other]).max() > DISTINCT for other in kept):
                kept.append(int(row))
        kept.sort(key=lambda row: float(np.linalg.norm(qs[row] - first[0])))
        found = qs[kept[:solutions]].reshape(-1, chain.dof)
        best = kept[0] if kept else int(np.argmin(outs[:, 2] / position_tolerance
                                                  + outs[:, 3] / angle_tolerance))
        q = qs[best:best + 1]  # the nearest solution, or the closest pose found
        out = np.array([[float(bool(kept)), outs[:, 1].sum(), outs[best, 2], outs[best, 3]]])
    # the kernel's own forward pass measured the errors; success is within the limits too
    success = out[:, 0] > 0
    pos_err, ang_err = out[:, 2], out[:, 3]
    # the chain's own limits: computed once per frame; a caller's: each time (a memo keyed by
    # them would grow without bound on a chain shared by every request)
    origin, bound = (_reach_bound(chain, k, upper, lower) if limits is not None else
                     chain.memo(f"reach {k}", lambda c: _reach_bound(c, k, upper, lower)))
    distance = np.linalg.norm(goals[:, :3, 3] - origin, axis=-1)
    reachable = ~(np.any(W[3:] > 0) & (distance > bound * (1 + 1e-9) + position_tolerance))
    reasons: list[str | None] = [
        None if ok else f"the goal is {d:.4g} m from the first joint's origin; the chain "
        f"reaches at most {bound:.4g} m" for ok, d in zip(reachable, distance, strict=True)]
    iterations = out[:, 1].astype(np.int64)
    if batch:
        return IKResult(q=q, success=success, iterations=iterations, position_error=pos_err,
                        angle_error=ang_err, reachable=reachable, reason=reasons)
    return IKResult(q=q[0], success=success[0], iterations=iterations[0],
                    position_error=pos_err[0], angle_error=ang_err[0],
                    reachable=reachable[0], reason=reasons[0], solutions=found)


def _random_q(chain: Chain, rng: np.random.Generator, count: int, lower: FloatArray,
              upper: FloatArray) -> FloatArray:
    """Uniform q within :func:`_sampling_box`."""
    low, high = _sampling_box(chain, lower, upper)
    return low + (high - low) * rng.random((count, chain.dof))
