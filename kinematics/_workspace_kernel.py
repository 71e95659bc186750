"""The compiled loop of workspace maps: sample q, place the frame, measure its Jacobian, and
reduce into a voxel grid, one sample at a time, with no per-sample array kept.

Sample i's joint values depend only on (seed, i) (SplitMix64, as IK's random starts), so the
samples, and so the counts, are the same however the work is split into chunks and wherever
the chunks run.

Measures of the Jacobian J (6 × dof, base axes, angular rows first), from the eigenvalues λ of
its Gram matrix (JᵀJ when dof ≤ rows, J Jᵀ otherwise; at most 6 × 6):

- Yoshikawa's manipulability ``w = √∏λ = √det G`` (the product of the singular values: the
  volume of the manipulability ellipsoid, defined for any number of joints; by Cholesky), of
  all six rows and of the three translational rows;
- the inverse condition number ``σ_min / σ_max = √(λ_min / λ_max)`` of all six rows (0 at a
  singularity; its two eigenvalues alone, by tridiagonalisation and Laguerre's method).
"""

from __future__ import annotations

import math

import numpy as np

from ._compiled import compiled, prefetch_row
from ._ik_kernel import _uniform
from ._kernel import _configuration
from ._types import FloatArray

ORIENTATION_BANDS = 8
"""The frame's z axis is binned on the sphere in bands of equal cos(polar angle) times
sectors of equal azimuth: 8 × 8 = 64 bins of equal area, one bit each per voxel."""
ORIENTATION_BINS = ORIENTATION_BANDS * ORIENTATION_BANDS


@compiled(inline=True)
def _tridiagonalize(G: FloatArray, n: int, scratch: FloatArray) -> None:  # pragma: no cover
    """The symmetric ``G[:n, :n]`` (overwritten) reduced by Householder reflections to a
    tridiagonal matrix with the same eigenvalues: its diagonal into ``scratch[0, :n]``, its
    sub-diagonal into ``scratch[1, :n - 1]`` (``scratch``: 4 × 6)."""
    d, e, v, p = scratch[0], scratch[1], scratch[2], scratch[3]
    for k in range(n - 2):  # column k's entries below the sub-diagonal to zero
        x0 = G[k + 1, k]
        tail = 0.0
        for i in range(k + 2, n):
            tail += G[i, k] * G[i, k]
        if tail == 0.0:
            continue  # already tridiagonal in this column
        alpha = -math.copysign(math.sqrt(tail + x0 * x0), x0)
        v[k + 1] = x0 - alpha
        for i in range(k + 2, n):
            v[i] = G[i, k]
        beta = 2.0 / (tail + v[k + 1] * v[k + 1])
        K = 0.0
        for i in range(k + 1, n):  # p = β G v, then q = p − (β vᵀp / 2) v
            total = 0.0
            for j in range(k + 1, n):
                total += G[i, j] * v[j]
            p[i] = beta * total
            K += v[i] * p[i]
        K *= 0.5 * beta
        for i in range(k + 1, n):
            p[i] -= K * v[i]
        for i in range(k + 1, n):  # G ← H G H = G − v qᵀ − q vᵀ on the trailing block
            for j in range(k + 1, i + 1):
                G[i, j] -= v[i] * p[j] + p[i] * v[j]
                G[j, i] = G[i, j]
        G[k + 1, k] = G[k, k + 1] = alpha
    for i in range(n):
        d[i] = G[i, i]
    for i in range(n - 1):
        e[i] = G[i + 1, i]


@compiled(inline=True)
def _laguerre_step(f: float, df: float, ddf: float, n: int, x: float, inward: float,
                   floor: float) -> tuple[float, float, bool]:  # pragma: no cover (compiled)
    """One step of Laguerre's method from ``x`` for a polynomial of degree n, given its value
    and first two derivatives there: the next x, the inward direction (the first step's
    sign), and whether it has converged (a step that no longer moves inwards, or one below
    rounding: 4e-16 of x, or ``floor``)."""
    if f == 0.0:
        return x, inward, True
    g = df / f
    h = g * g - ddf / f
    root = math.sqrt(max((n - 1) * (n * h - g * g), 0.0))
    denominator = g + root if g >= 0.0 else g - root
    if denominator == 0.0:
        return x, inward, True
    step = n / denominator
    if inward == 0.0:
        inward = -step
    if step * inward >= 0.0:  # not inwards: converged to rounding
        return x, inward, True
    moved: float = x - step
    if abs(step) <= max(4e-16 * abs(moved), floor):  # the next step would not show
        return moved, inward, True
    return moved, inward, False


@compiled(inline=True)
def _outer_roots(d: FloatArray, e: FloatArray, n: int, low: float, high: float,
                 floor: float) -> tuple[float, float]:  # pragma: no cover (compiled)
    """The smallest and the largest eigenvalue of the tridiagonal (d, e), from points below
    and above its spectrum: Laguerre's method on its characteristic polynomial, evaluated with
    its first two derivatives by the three-term recurrence, both ends in one loop (two
    independent chains of arithmetic, which the processor overlaps). All the roots are real,
    so from outside the iterates move monotonically to the outermost root, cubically (3 to 5
    steps, 7 at most for the arm's Gram matrices)."""
    inward_low = inward_high = 0.0
    low_done = high_done = False
    for _ in range(100):
        f, df, ddf, f0, df0, ddf0 = d[0] - low, -1.0, 0.0, 1.0, 0.0, 0.0
        g, dg, ddg, g0, dg0, ddg0 = d[0] - high, -1.0, 0.0, 1.0, 0.0, 0.0
        for k in range(1, n):
            e2, shift, lift = e[k - 1] * e[k - 1], d[k] - low, d[k] - high
            f, f0, df, df0, ddf, ddf0 = (shift * f - e2 * f0, f, shift * df - f - e2 * df0, df,
                                         shift * ddf - 2.0 * df - e2 * ddf0, ddf)
            g, g0, dg, dg0, ddg, ddg0 = (lift * g - e2 * g0, g, lift * dg - g - e2 * dg0, dg,
                                         lift * ddg - 2.0 * dg - e2 * ddg0, ddg)
        if not low_done:
            low, inward_low, low_done = _laguerre_step(f, df, ddf, n, low, inward_low, floor)
        if not high_done:
            high, inward_high, high_done = _laguerre_step(g, dg, ddg, n, high, inward_high,
                                                          floor)
        if low_done and high_done:
            break
    return low, high


@compiled(inline=True)
def _extreme_eigenvalues(G: FloatArray, n: int,
                         scratch: FloatArray) -> tuple[float, float]:  # pragma: no cover
    """The smallest and the largest eigenvalue of the symmetric positive semi-definite
    ``G[:n, :n]`` (overwritten): tridiagonalised (:func:`_tridiagonalize`), then both by
    Laguerre's method (:func:`_outer_roots`), to ~1e-15 of the largest. The largest starts
    from its Gershgorin bound; the smallest from just below 0 (G's eigenvalues are ≥ 0, the
    tridiagonal's within ~1e-15 of the largest of them), or from its Gershgorin bound where
    that is higher: far closer than the bound alone, which took 8.6 steps on average."""
    _tridiagonalize(G, n, scratch)
    d, e = scratch[0], scratch[1]
    low, high = d[0], d[0]
    for i in range(n):
        radius = (abs(e[i - 1]) if i > 0 else 0.0) + (abs(e[i]) if i < n - 1 else 0.0)
        low = min(low, d[i] - radius)
        high = max(high, d[i] + radius)
    if high == low:  # a multiple of the identity
        return low, high
    return _outer_roots(d, e, n, max(low, -1e-13 * high), high, 1e-16 * high)


@compiled(inline=True)
def _volume(G: FloatArray, n: int, L: FloatArray) -> float:  # pragma: no cover (compiled)
    """``√det G[:n, :n]`` for a symmetric positive semi-definite G, by Cholesky (its factor
    into ``L``, 6 × 6): the product of the factor's diagonal (0 as soon as a pivot vanishes).
    G is left as it was."""
    product = 1.0
    for j in range(n):
        d = G[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if d <= 1e-300:
            return 0.0
        L[j, j] = math.sqrt(d)
        product *= L[j, j]
        for i in range(j + 1, n):
            v = G[i, j]
            for k in range(j):
                v -= L[i, k] * L[j, k]
            L[i, j] = v / L[j, j]
    return product


@compiled(inline=True)
def _gram(J: FloatArray, first: int, rows: int, dof: int, G: FloatArray) -> int:
    """The Gram matrix of rows ``first .. first + rows`` of J into G: JᵀJ (dof × dof) when
    dof ≤ rows, else J Jᵀ (rows × rows). Returns its size."""  # pragma: no cover
    if dof <= rows:
        for a in range(dof):
            for b in range(a, dof):
                total = 0.0
                for k in range(first, first + rows):
                    total += J[k, a] * J[k, b]
                G[a, b] = G[b, a] = total
        return dof
    for a in range(rows):
        for b in range(a, rows):
            total = 0.0
            for k in range(dof):
                total += J[first + a, k] * J[first + b, k]
            G[a, b] = G[b, a] = total
    return rows


RECORD = 8
"""Numbers a voxel holds while a map is made, side by side (64 bytes: one cache line, so a
sample writes one line of a grid far larger than the caches, not eight): its count of samples,
the sums of its three measures, their maxima, and the orientation bins reached (the last
one's bits, uint64)."""
COUNT, SUMS, MAXIMA, BITS = 0, 1, 4, 7


@compiled()
def accumulate(zero: FloatArray, kind: np.ndarray, column: np.ndarray, frame: int,
               low: FloatArray, high: FloatArray, seed: int, start: int, count: int,
               origin: FloatArray, voxel: float, shape: np.ndarray, cells: FloatArray,
               bits: np.ndarray, condition: bool) -> None:
    """Samples ``start .. start + count`` reduced into the grid: ``cells`` (voxels × RECORD,
    x slowest), and ``bits``, the same memory as uint64. A voxel's record: its count (exact
    to 2⁵³), the sums and the maxima of the three measures (manipulability of all rows, of
    the translational rows, inverse condition number), and the mask of the orientation bins
    reached. Samples whose frame falls outside the grid are not counted. Without
    ``condition`` the inverse condition number (its eigenvalues: half the time) is left at
    0. A sample's voxel is asked of memory (prefetched) as soon as its position is known and
    written once its measures are."""  # pragma: no cover (compiled)
    dof = low.shape[0]
    n = zero.shape[0]
    q = np.empty(dof)
    slot = np.full(n + 1, -1, dtype=np.int64)
    slot[frame] = 0
    poses = np.empty((1, 4, 4))
    J = np.empty((6, dof))
    axes, origins = np.empty((dof, 3)), np.empty((dof, 3))
    G = np.empty((6, 6))
    scratch = np.empty((4, 6))
    L = np.empty((6, 6))
    nx, ny, nz = shape[0], shape[1], shape[2]
    for i in range(start, start + count):
        for j in range(dof):
            q[j] = low[j] + (high[j] - low[j]) * _uniform(seed, i, 0, j)
        _configuration(zero, kind, column, q, frame, slot, poses, frame, J, poses, False,
                       axes, origins)
        T = poses[0]
        ix = math.floor((T[0, 3] - origin[0]) / voxel)
        iy = math.floor((T[1, 3] - origin[1]) / voxel)
        iz = math.floor((T[2, 3] - origin[2]) / voxel)
        if ix < 0 or iy < 0 or iz < 0 or ix >= nx or iy >= ny or iz >= nz:
            continue
        cell = (ix * ny + iy) * nz + iz
        prefetch_row(cells, cell)
        size = _gram(J, 3, 3, dof, G)
        w_trans = _volume(G, size, L)
        size = _gram(J, 0, 6, dof, G)
        w_all = _volume(G, size, L)
        inverse_condition = 0.0
        if condition and w_all > 0.0:  # else singular: σ_min = 0
            smallest, largest = _extreme_eigenvalues(G, size, scratch)
            inverse_condition = math.sqrt(max(smallest, 0.0) / largest)
        band = min(int((T[2, 2] + 1.0) * 0.5 * ORIENTATION_BANDS), ORIENTATION_BANDS - 1)
        sector = min(int((math.atan2(T[1, 2], T[0, 2]) + math.pi) / (2.0 * math.pi)
                         * ORIENTATION_BANDS), ORIENTATION_BANDS - 1)
        record = cells[cell]
        record[COUNT] += 1.0
        for m, value in ((0, w_all), (1, w_trans), (2, inverse_condition)):
            record[SUMS + m] += value
            if value > record[MAXIMA + m]:
                record[MAXIMA + m] = value
        bits[cell, BITS] |= np.uint64(1) << np.uint64(band * ORIENTATION_BANDS + sector)


@compiled()
def samples(low: FloatArray, high: FloatArray, seed: int, start: int,
            count: int) -> FloatArray:  # pragma: no cover (compiled)
    """The joint values of samples ``start .. start + count`` ``(count, dof)``: exactly those
    :func:`accumulate` draws (for tests, and for callers that want the configurations)."""
    dof = low.shape[0]
    q = np.empty((count, dof))
    for i in range(count):
        for j in range(dof):
            q[i, j] = low[j] + (high[j] - low[j]) * _uniform(seed, start + i, 0, j)
    return q
