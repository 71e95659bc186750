"""Inverse kinematics by damped least squares (Levenberg–Marquardt) within the joint limits,
compiled (:mod:`kinematics._ik_kernel`), with a mask for partial goals, seeded random
restarts and several distinct solutions on request.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _ik_kernel
from ._kernel import plan as _plan
from ._types import ArrayLike, FloatArray
from .chain import Chain, JointType, finite_bounds, position_bounds
from .exceptions import ArgumentError
from .forward import (
    Frame,
    base_transforms,
    check_chain_configuration,
)

__all__ = [
    "DISTINCT",
    "IK_ITERATIONS",
    "IK_RESTARTS",
    "LM_BIAS",
    "IKResult",
    "inverse_kinematics",
]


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
    return finite_bounds(chain, lower, upper, angle=np.pi, travel=0.5)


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
    :data:`LM_BIAS`; T. Sugihara, "Solvability-unconcerned inverse kinematics by the
    Levenberg–Marquardt method", IEEE Trans. Robotics 27(5), 2011). Each angle is first
    turned by whole turns into its limits where it can; even attempts then clamp the step
    into the limits, odd attempts step freely and count only if they end within them. An
    attempt ends after ``max_iterations``, or after 8 without progress; then the next of
    ``restarts`` starts, seeded by ``seed``, uniform within the limits (revolute joints
    without limits in [−π, π]). The first start is ``q0`` (default: the middle of each
    joint's limits, or 0). Success is checked by the forward kinematics; a goal not met
    answers with the closest pose found, and a goal farther than the chain can reach is
    marked ``reachable`` False with its reason.

    ``solutions`` > 1 (one goal): up to that many distinct solutions, the nearest to q0
    first; every restart is then an independent attempt.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    goal : array_like, shape (4, 4) or (N, 4, 4)
        The goal pose(s) of ``frame`` in the base, metres.
    frame : str or int, optional
        A frame name or index 0..n (default: the last frame, the end-effector or the tool).
    q0 : array_like, shape (dof,) or (N, dof), optional
        Where the first attempt starts (default: the middle of the limits).
    mask : array_like, shape (6,), optional
        Weights on ``wx wy wz vx vy vz`` (zeros on the angular rows: a position-only goal).
    position_tolerance : float
        Metres.
    angle_tolerance : float
        Radians.
    max_iterations : int
        Iterations per attempt.
    restarts : int
        Random restarts after the first attempt.
    seed : int
        Seed of the random starts (results are reproducible).
    limits : array_like, shape (2, dof), optional
        [lower, upper] within the chain's own (default: the chain's).
    solutions : int
        Distinct solutions wanted, for one goal.
    threads : int
        Threads for a batch of goals.

    Returns
    -------
    IKResult
        q (dof,) or (N, dof), success, iterations, errors (m, rad), reachability, and the
        solutions asked for.
    """
    goals, batch = _goals(goal, solutions)
    lower, upper = position_bounds(chain, limits)
    W = _weights(mask)
    first = _first_starts(chain, q0, goals.shape[0], lower, upper)
    k = chain.n_links if frame is None else chain.frame_index(frame)
    p = _plan(chain)
    revolute = np.array(chain.revolute_mask)  # writable: the kernel's compiled signature
    sample_low, sample_high = _sampling_box(chain, lower, upper)

    def run(goals_: FloatArray, first_: FloatArray, attempts_: int) -> tuple[FloatArray,
                                                                             FloatArray]:
        return _ik_kernel.solve(p.zero, p.kind, p.column, k, goals_, first_, attempts_, seed,
                                sample_low, sample_high, lower, upper, revolute, W,
                                position_tolerance, angle_tolerance, max_iterations, LM_BIAS,
                                threads=threads)

    found = None
    if solutions == 1:  # random starts drawn in the kernel: memory O(N · dof)
        q, out = run(goals, first, restarts + 1)
    else:  # each start an attempt of its own: every solution it finds is kept
        starts = np.vstack([first[:1], _random_q(chain, np.random.default_rng(seed), restarts,
                                                 lower, upper)])
        qs, outs = run(np.repeat(goals, restarts + 1, axis=0), starts, 1)
        q, out, found = _distinct_solutions(qs, outs, first[0], solutions,
                                            position_tolerance, angle_tolerance)
    # the kernel's own forward pass measured the errors; success is within the limits too
    success, iterations = out[:, 0] > 0, out[:, 1].astype(np.int64)
    pos_err, ang_err = out[:, 2], out[:, 3]
    reachable, reasons = _reachability(chain, k, goals, W, lower, upper, limits is not None,
                                       position_tolerance)
    if batch:
        return IKResult(q=q, success=success, iterations=iterations, position_error=pos_err,
                        angle_error=ang_err, reachable=reachable, reason=reasons)
    return IKResult(q=q[0], success=success[0], iterations=iterations[0],
                    position_error=pos_err[0], angle_error=ang_err[0],
                    reachable=reachable[0], reason=reasons[0], solutions=found)


def _goals(goal: ArrayLike, solutions: int) -> tuple[FloatArray, bool]:
    """The goals as ``(N, 4, 4)`` and whether they were a batch (``solutions`` > 1 asks for
    one goal)."""
    T_goal = np.asarray(goal, dtype=np.float64)
    batch = T_goal.ndim == 3
    goals = T_goal if batch else T_goal[None]
    if goals.shape[1:] != (4, 4):
        raise ArgumentError(f"goal: expected (4, 4) or (N, 4, 4), got {T_goal.shape}",
                            location=("goal",))
    if solutions < 1 or (solutions > 1 and batch):
        raise ArgumentError("solutions: at least 1, and more than 1 for one goal only",
                            location=("solutions",))
    return goals, batch


def _weights(mask: ArrayLike | None) -> FloatArray:
    """W of the weighted error ``rᵀ W r``: the 6 mask weights on ``wx wy wz vx vy vz``."""
    W = np.ones(6) if mask is None else np.asarray(mask, dtype=np.float64)
    if W.shape != (6,) or np.any(W < 0) or not np.any(W > 0):
        raise ArgumentError("mask: expected 6 non-negative weights, not all zero",
                            location=("mask",))
    return W


def _first_starts(chain: Chain, q0: ArrayLike | None, N: int, lower: FloatArray,
                  upper: FloatArray) -> FloatArray:
    """Each goal's first start ``(N, dof)``: ``q0``, else the middle of each joint's limits
    (0 where a joint has none)."""
    if q0 is not None:
        first = np.array(check_chain_configuration(chain, q0), dtype=np.float64)
        return np.broadcast_to(first, (N, chain.dof)).copy()
    finite = np.isfinite(lower) & np.isfinite(upper)
    middle = np.clip(np.zeros(chain.dof), lower, upper)
    middle[finite] = (lower[finite] + upper[finite]) / 2
    return np.tile(middle, (N, 1))


def _distinct_solutions(qs: FloatArray, outs: FloatArray, q0: FloatArray, most: int,
                        position_tolerance: float, angle_tolerance: float
                        ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Of one goal's independent attempts (``qs``, their kernel ``outs``), up to ``most``
    successes that differ by more than :data:`DISTINCT`, the nearest to ``q0`` first; the
    answer's q (the nearest, or the closest pose found) and its outcome row."""
    kept: list[int] = []  # rows of distinct solutions
    for row in np.flatnonzero(outs[:, 0] > 0):
        if all(np.abs(qs[row] - qs[other]).max() > DISTINCT for other in kept):
            kept.append(int(row))
    kept.sort(key=lambda row: float(np.linalg.norm(qs[row] - q0)))
    found = qs[kept[:most]].reshape(-1, qs.shape[1])
    best = kept[0] if kept else int(np.argmin(outs[:, 2] / position_tolerance
                                              + outs[:, 3] / angle_tolerance))
    out = np.array([[float(bool(kept)), outs[:, 1].sum(), outs[best, 2], outs[best, 3]]])
    return qs[best:best + 1], out, found


def _reachability(chain: Chain, k: int, goals: FloatArray, W: FloatArray, lower: FloatArray,
                  upper: FloatArray, callers_limits: bool, position_tolerance: float
                  ) -> tuple[np.ndarray, list[str | None]]:
    """Which goals lie within the chain's reach (a bound from the first moving joint's
    origin, :func:`_reach_bound`), and why each other one does not."""
    # the chain's own limits: computed once per frame; a caller's: each time (a memo keyed by
    # them would grow without bound on a chain shared by every request)
    origin, bound = (_reach_bound(chain, k, upper, lower) if callers_limits else
                     chain.memo(f"reach {k}", lambda c: _reach_bound(c, k, upper, lower)))
    distance = np.linalg.norm(goals[:, :3, 3] - origin, axis=-1)
    reachable = ~(np.any(W[3:] > 0) & (distance > bound * (1 + 1e-9) + position_tolerance))
    reasons: list[str | None] = [
        None if ok else f"the goal is {d:.4g} m from the first joint's origin; the chain "
        f"reaches at most {bound:.4g} m" for ok, d in zip(reachable, distance, strict=True)]
    return reachable, reasons


def _random_q(chain: Chain, rng: np.random.Generator, count: int, lower: FloatArray,
              upper: FloatArray) -> FloatArray:
    """Uniform q within :func:`_sampling_box`."""
    low, high = _sampling_box(chain, lower, upper)
    return low + (high - low) * rng.random((count, chain.dof))
