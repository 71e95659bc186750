"""The compiled inverse kinematics: damped least squares (Levenberg–Marquardt) in one loop per
goal, on the forward kernel's own pose and Jacobian (:func:`._kernel._configuration`).

For goal ``bTg = [Rg | pg]`` and the frame's pose ``[R | p]`` at q, each iteration forms

- the error ``r = [ρ; e]``: ``e = pg − p`` and ``ρ`` the rotation vector of ``Rg Rᵀ`` (base
  axes), each row weighted by the mask ``W``;
- the damped normal equations ``(Jᵀ W J + λ I) Δq = Jᵀ W r``, with Sugihara's damping
  ``λ = ½ rᵀ W r + w`` (w = the bias): Gauss–Newton fast near the goal, never singular;
- ``q ← q + Δq``, each revolute angle brought to the turn of itself that lies within its
  limits (the same pose); then, in even attempts, clamped into the limits (a projected step),
  while odd attempts step freely and count only if they end within the limits.

Measured (1,000 goals per built-in robot from q uniform within its published limits): the
projected step alone solves 99.6-99.9 % of the Puma's goals however many restarts it gets (a
bound holds it away from the solution), free steps alone 99.5 % of the Panda's; alternating
the two solves 100 % of every robot's, in less time than either.

A goal met within both tolerances (and the limits) is done; an attempt also ends after
:data:`STALL` iterations without progress, and the next start is drawn here, uniform within
the limits, from the seed, the goal's index and the attempt (:func:`_uniform`): the same
starts however the batch is threaded, and no array of starts in memory. The best q of all
attempts is kept, so a goal not reached still answers with the closest pose found within
the limits.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ._compiled import compiled
from ._kernel import _configuration
from ._types import FloatArray

__all__ = ["follow", "solve", "warm_up"]

TWO_PI = 2.0 * math.pi
STALL = 8
"""Iterations without a 1 % fall of the error after which an attempt gives way to the next
start."""


@compiled(inline=True)
def _rotation_vector(m00: float, m01: float, m02: float, m10: float, m11: float, m12: float,
                     m20: float, m21: float, m22: float) -> tuple[float, float, float]:
    """The rotation vector θ·h of the rotation M: exact near 0 (first order) and near π
    (read off the symmetric part), ``atan2`` between."""  # pragma: no cover (compiled)
    vx, vy, vz = 0.5 * (m21 - m12), 0.5 * (m02 - m20), 0.5 * (m10 - m01)
    s = math.sqrt(vx * vx + vy * vy + vz * vz)
    c = 0.5 * (m00 + m11 + m22 - 1.0)
    if s < 1e-12 and c > 0.0:
        return vx, vy, vz
    theta = math.atan2(s, c)
    if c > -0.999:
        k = theta / s
        return k * vx, k * vy, k * vz
    # near π: the axis from M + Mᵀ = 2 cos θ I + 2 (1 − cos θ) h hᵀ
    d = 1.0 - c
    hx = math.sqrt(max((m00 - c) / d, 0.0))
    hy = math.sqrt(max((m11 - c) / d, 0.0))
    hz = math.sqrt(max((m22 - c) / d, 0.0))
    if hx >= hy and hx >= hz:
        hy, hz = math.copysign(hy, m01 + m10), math.copysign(hz, m02 + m20)
    elif hy >= hz:
        hx, hz = math.copysign(hx, m01 + m10), math.copysign(hz, m12 + m21)
    else:
        hx, hy = math.copysign(hx, m02 + m20), math.copysign(hy, m12 + m21)
    if hx * vx + hy * vy + hz * vz < 0.0:  # the sense of sin θ h
        hx, hy, hz = -hx, -hy, -hz
    norm = math.sqrt(hx * hx + hy * hy + hz * hz)
    return theta * hx / norm, theta * hy / norm, theta * hz / norm


_GOLDEN, _MIX1, _MIX2 = 0x9E3779B97F4A7C15, 0xBF58476D1CE4E5B9, 0x94D049BB133111EB


@compiled(inline=True)
def _uniform(seed: int, goal: int, attempt: int, joint: int) -> float:
    """A uniform number in [0, 1) that depends only on its four arguments (SplitMix64 of
    their combination): the same random starts however the goals are split or threaded."""
    # pragma: no cover (compiled)
    x = (np.uint64(seed) * np.uint64(_GOLDEN) + np.uint64(goal) * np.uint64(_MIX1)
         + np.uint64(attempt) * np.uint64(_MIX2) + np.uint64(joint))
    z = x + np.uint64(_GOLDEN)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(_MIX1)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(_MIX2)
    z = z ^ (z >> np.uint64(31))
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@compiled(inline=True)
def _into_window(value: float, low: float, high: float) -> float:
    """The same angle, turned by whole turns to lie in [low, high] where it can; else in
    [−π, π) for an unlimited joint, or as it is."""  # pragma: no cover (compiled)
    if math.isinf(low) and math.isinf(high):
        return value - TWO_PI * math.floor((value + math.pi) / TWO_PI)
    if value > high:
        value -= TWO_PI * math.ceil((value - high) / TWO_PI)
    if value < low:
        value += TWO_PI * math.ceil((low - value) / TWO_PI)
    return value


@compiled(inline=True)
def _errors(pose: FloatArray, goal: FloatArray, r: FloatArray, sw: FloatArray
            ) -> tuple[float, float]:
    """``r = √W [ρ; e]`` for the frame's ``pose`` and the ``goal``, and the norms of ρ and e
    over the rows the mask keeps."""  # pragma: no cover (compiled)
    m = np.empty((3, 3))
    for a in range(3):
        for b in range(3):  # Rg Rᵀ
            m[a, b] = goal[a, 0] * pose[b, 0] + goal[a, 1] * pose[b, 1] + goal[a, 2] * pose[b, 2]
    rx, ry, rz = _rotation_vector(m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2],
                                  m[2, 0], m[2, 1], m[2, 2])
    r[0], r[1], r[2] = rx, ry, rz
    for a in range(3):
        r[3 + a] = goal[a, 3] - pose[a, 3]
    angle = position = 0.0
    for a in range(6):
        if sw[a] > 0.0:
            if a < 3:
                angle += r[a] * r[a]
            else:
                position += r[a] * r[a]
        r[a] *= sw[a]
    return math.sqrt(position), math.sqrt(angle)


@compiled(inline=True)
def _damped_step(J: FloatArray, r: FloatArray, sw: FloatArray, bias: float, A: FloatArray,
                 g: FloatArray) -> None:
    """``g ← (Jᵀ W J + λ I)⁻¹ Jᵀ W r`` by Cholesky (the matrix is positive definite)."""
    # pragma: no cover (compiled)
    dof = J.shape[1]
    lam = bias
    for a in range(6):
        lam += 0.5 * r[a] * r[a]
    for i in range(dof):
        gi = 0.0
        for a in range(6):
            gi += sw[a] * J[a, i] * r[a]
        g[i] = gi
        for j in range(i + 1):
            s = 0.0
            for a in range(6):
                w = sw[a]
                s += w * J[a, i] * w * J[a, j]
            A[i, j] = s + (lam if i == j else 0.0)
    for j in range(dof):  # A = L Lᵀ, L in the lower triangle
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        A[j, j] = math.sqrt(s)
        for i in range(j + 1, dof):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / A[j, j]
    for i in range(dof):  # L y = g
        s = g[i]
        for k in range(i):
            s -= A[i, k] * g[k]
        g[i] = s / A[i, i]
    for i in range(dof - 1, -1, -1):  # Lᵀ x = y
        s = g[i]
        for k in range(i + 1, dof):
            s -= A[k, i] * g[k]
        g[i] = s / A[i, i]


@compiled(inline=True)
def _solve_one(zero: FloatArray, kind: np.ndarray, column: np.ndarray, frame: int,
               slot: np.ndarray, goal: FloatArray, first: FloatArray, attempts: int,
               seed: int, index: int, sample_low: FloatArray, sample_high: FloatArray,
               lower: FloatArray, upper: FloatArray, revolute: np.ndarray, sw: FloatArray,
               tolerances: FloatArray, max_iterations: int, bias: float, project: bool,
               out_q: FloatArray, out: FloatArray) -> None:
    """One goal (number ``index``): up to ``attempts`` attempts, the first from ``first``,
    the others from q uniform in [sample_low, sample_high] (seeded by ``seed``, ``index`` and
    the attempt), until one meets both tolerances within the limits; ``out_q`` the best q,
    ``out`` = [met, iterations, position, angle]. With ``project`` even attempts clamp each
    step into the limits and odd ones step freely (accepted only within them); without,
    every attempt steps freely."""
    # pragma: no cover (compiled)
    dof = first.shape[0]
    q = np.empty(dof)
    poses, J = np.empty((1, 4, 4)), np.empty((6, dof))
    links, axes, origins = np.empty((0, 4, 4)), np.empty((dof, 3)), np.empty((dof, 3))
    r, g, A = np.empty(6), np.empty(dof), np.empty((dof, dof))
    best = np.inf
    iterations = 0
    out[0], out[1], out[2], out[3] = 0.0, 0.0, np.inf, np.inf
    for i in range(dof):  # the answer until a better q is found: the first start
        out_q[i] = min(max(first[i], lower[i]), upper[i])
    for attempt in range(attempts):
        free = (not project) or attempt % 2 == 1  # every other attempt steps freely
        for i in range(dof):
            start = first[i] if attempt == 0 else sample_low[i] + (
                sample_high[i] - sample_low[i]) * _uniform(seed, index, attempt, i)
            q[i] = min(max(start, lower[i]), upper[i])
        attempt_best, since = np.inf, 0
        for it in range(max_iterations + 1):
            _configuration(zero, kind, column, q, frame, slot, poses, frame, J, links, False,
                           axes, origins)
            position, angle = _errors(poses[0], goal, r, sw)
            inside = True
            if free:
                for i in range(dof):
                    if q[i] < lower[i] or q[i] > upper[i]:
                        inside = False
            score = position / tolerances[0] + angle / tolerances[1]
            if score < best and inside:
                best = score
                out_q[:] = q
                out[2], out[3] = position, angle
            if position <= tolerances[0] and angle <= tolerances[1]:
                if inside:
                    out[0], out[1] = 1.0, iterations
                    return
                break  # a solution outside the limits: the next start
            if score < 0.99 * attempt_best:
                attempt_best, since = score, 0
            else:
                since += 1
            if it == max_iterations or since >= STALL:
                break  # no progress for STALL iterations (held at a limit, a local minimum)
            _damped_step(J, r, sw, bias, A, g)
            for i in range(dof):
                value = q[i] + g[i]
                if revolute[i]:
                    value = _into_window(value, lower[i], upper[i])
                q[i] = value if free else min(max(value, lower[i]), upper[i])
            iterations += 1
    out[1] = iterations


def _batch(zero: FloatArray, kind: np.ndarray, column: np.ndarray, frame: int,
           slot: np.ndarray, goals: FloatArray, first: FloatArray, attempts: int, seed: int,
           sample_low: FloatArray, sample_high: FloatArray, lower: FloatArray,
           upper: FloatArray, revolute: np.ndarray, sw: FloatArray, tolerances: FloatArray,
           max_iterations: int, bias: float, project: bool, out_q: FloatArray, out: FloatArray
           ) -> None:  # pragma: no cover (compiled)
    """Every goal: goals (N, 4, 4), first starts (N, dof), out_q (N, dof), out (N, 4)."""
    for n in numba.prange(goals.shape[0]):
        _solve_one(zero, kind, column, frame, slot, goals[n], first[n], attempts, seed, n,
                   sample_low, sample_high, lower, upper, revolute, sw, tolerances,
                   max_iterations, bias, project, out_q[n], out[n])


_serial = compiled()(_batch)
_parallel = compiled(parallel=True)(_batch)


def solve(zero: FloatArray, kind: np.ndarray, column: np.ndarray, frame: int,
          goals: FloatArray, first: FloatArray, attempts: int, seed: int,
          sample_low: FloatArray, sample_high: FloatArray, lower: FloatArray,
          upper: FloatArray, revolute: np.ndarray, mask: FloatArray, position_tolerance: float,
          angle_tolerance: float, max_iterations: int, bias: float, threads: int = 1,
          project: bool = True) -> tuple[FloatArray, FloatArray]:
    """(q (N, dof), [met, iterations, position error, angle error] (N, 4)) for goals
    (N, 4, 4), the first attempt from ``first`` (N, dof), the others from seeded uniform q
    in [sample_low, sample_high] (finite); the plan's arrays as :func:`._kernel.forward`
    takes them. Memory is O(N · dof), whatever the number of attempts."""
    N, dof = goals.shape[0], first.shape[1]
    slot = np.full(zero.shape[0] + 1, -1, dtype=np.int64)
    slot[frame] = 0
    out_q, out = np.empty((N, dof)), np.empty((N, 4))
    kernel = _parallel if threads > 1 and N > 1 else _serial
    kernel(zero, kind, column, frame, slot, np.ascontiguousarray(goals),
           np.ascontiguousarray(first), attempts, seed, sample_low, sample_high, lower, upper,
           revolute, np.sqrt(mask), np.array([position_tolerance, angle_tolerance]),
           max_iterations, bias, project, out_q, out)
    return out_q, out


@compiled()
def _follow(zero: FloatArray, kind: np.ndarray, column: np.ndarray, frame: int,
            slot: np.ndarray, goals: FloatArray, first: FloatArray, lower: FloatArray,
            upper: FloatArray, revolute: np.ndarray, sw: FloatArray, tolerances: FloatArray,
            max_iterations: int, bias: float, out_q: FloatArray, out: FloatArray
            ) -> int:  # pragma: no cover (compiled)
    """Goals in order, each one attempt (steps clamped into the limits) from the solution of
    the one before (the first from ``first``), until one is not met: how many were. An angle
    without limits is kept within half a turn of the one before it."""
    dof = first.shape[0]
    seed_q = first.copy()
    for n in range(goals.shape[0]):
        _solve_one(zero, kind, column, frame, slot, goals[n], seed_q, 1, 0, n, lower, upper,
                   lower, upper, revolute, sw, tolerances, max_iterations, bias, True,
                   out_q[n], out[n])
        for i in range(dof):
            if revolute[i] and math.isinf(lower[i]) and math.isinf(upper[i]):
                turn = out_q[n, i] - seed_q[i]
                out_q[n, i] -= TWO_PI * math.floor(turn / TWO_PI + 0.5)
        if out[n, 0] == 0.0:
            return n
        seed_q[:] = out_q[n]
    count: int = goals.shape[0]
    return count


def follow(zero: FloatArray, kind: np.ndarray, column: np.ndarray, frame: int,
           goals: FloatArray, first: FloatArray, lower: FloatArray, upper: FloatArray,
           revolute: np.ndarray, mask: FloatArray, position_tolerance: float,
           angle_tolerance: float, max_iterations: int, bias: float
           ) -> tuple[FloatArray, FloatArray, int]:
    """Goals (N, 4, 4) along a path, each solved from the solution before (the first from
    ``first`` (dof,)): (q (N, dof), [met, iterations, position error, angle error] (N, 4),
    how many were met before the first that was not; rows after it are not computed)."""
    N, dof = goals.shape[0], first.shape[0]
    slot = np.full(zero.shape[0] + 1, -1, dtype=np.int64)
    slot[frame] = 0
    out_q, out = np.zeros((N, dof)), np.zeros((N, 4))
    met = _follow(zero, kind, column, frame, slot, np.ascontiguousarray(goals),
                  np.ascontiguousarray(first, dtype=np.float64), lower, upper, revolute,
                  np.sqrt(mask), np.array([position_tolerance, angle_tolerance]),
                  max_iterations, bias, out_q, out)
    return out_q, out, int(met)


def warm_up(zero: FloatArray, kind: np.ndarray, column: np.ndarray, parallel: bool) -> None:
    """Compile (or load from the cache) the solver's variants on a chain's plan arrays."""
    frame, dof = zero.shape[0], int((column >= 0).sum())
    bounds = np.full(dof, np.inf)
    goals, first = np.repeat(np.eye(4)[None], 2, axis=0), np.zeros((2, dof))
    for threads in (1, 2) if parallel else (1,):
        solve(zero, kind, column, frame, goals, first, 2, 0, -np.ones(dof), np.ones(dof),
              -bounds, bounds, np.ones(dof, bool), np.ones(6), 1e-6, 1e-5, 1, 1e-9,
              threads=threads)
    follow(zero, kind, column, frame, goals, first[0], -bounds, bounds, np.ones(dof, bool),
           np.ones(6), 1e-6, 1e-5, 1, 1e-9)
