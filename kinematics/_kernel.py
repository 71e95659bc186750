"""The compiled kernel: every pose, link transform and Jacobian goes through :func:`forward`.

It is the textbook loop over links, compiled by numba, one configuration at a time, writing
straight into the public layouts ``(N, m, 4, 4)`` and ``(N, 6, dof)``. For link j with
``iTj_0 = [A | a]`` the running pose ``bT(j-1) = [R | p]`` becomes

- ``R ← R·A``, ``p ← R·a + p`` (the constant transform),
- revolute: ``x ← c·x + s·y``, ``y ← c·y − s·x`` (x, y the columns of R; ``·Rz(q)``),
- prismatic: ``p ← p + q·z`` (``·Tz(q)``),

and the Jacobian column of a moving joint j ≤ k is ``[z_j ; z_j × (p_k − p_j)]`` (revolute)
or ``[0 ; z_j]`` (prismatic), base axes, angular rows first.

Only what is asked is computed and stored: the loop stops at the last frame needed, and poses
are written only for the frames selected. Batches are split into chunks; with
``threads > 1`` the chunks run in parallel (numba ``prange``, the GIL released).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import NamedTuple

import numba
import numpy as np

from ._compiled import compiled
from ._types import FloatArray, Jacobian, Transform
from .chain import Chain, JointType
from .exceptions import ArgumentError

__all__ = ["CHUNK", "Plan", "forward", "forward_every", "jacobian_derivative", "jacobian_one",
           "max_abs", "plan",
           "set_threads", "threads", "warm_up_steps"]

CHUNK = 256
"""Configurations per chunk: the unit of work a thread takes."""

REVOLUTE, PRISMATIC, FIXED = 0, 1, 2
_KIND = {JointType.REVOLUTE: REVOLUTE, JointType.PRISMATIC: PRISMATIC, JointType.FIXED: FIXED}




@compiled(inline=True)
def _configuration(zero: FloatArray, kind: np.ndarray, column: np.ndarray, q: FloatArray,
                   last: int, slot: np.ndarray, poses: FloatArray, jac_frame: int,
                   J: FloatArray, links: FloatArray, want_links: bool, axes: FloatArray,
                   origins: FloatArray) -> None:  # pragma: no cover (compiled)
    """One configuration ``q`` (dof,): ``poses[slot[k]]`` for frames k with ``slot[k] >= 0``,
    ``J`` (6, dof) when ``jac_frame >= 0`` (every entry written) and ``links`` (n, 4, 4) when
    ``want_links``. Frames beyond ``last`` are not visited; ``axes`` and ``origins`` (dof, 3)
    are scratch. The running pose ``[R | p]`` lives in scalars (registers)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    p0 = p1 = p2 = 0.0
    k0 = k1 = k2 = 0.0  # origin of the Jacobian's frame
    if slot[0] >= 0:
        _store(poses[slot[0]], r00, r01, r02, r10, r11, r12, r20, r21, r22, p0, p1, p2)
    for j in range(zero.shape[0] if want_links else last):
        col = column[j]
        qj, cq, sq = _joint_value(q, col, kind[j])
        if want_links:
            _link(links[j], zero[j], kind[j], qj, cq, sq)
        if j >= last:
            continue
        r00, r01, r02, r10, r11, r12, r20, r21, r22, p0, p1, p2 = _advance(
            zero, j, kind[j], qj, cq, sq, r00, r01, r02, r10, r11, r12, r20, r21, r22,
            p0, p1, p2)
        if col >= 0 and j < jac_frame:
            axes[col, 0], axes[col, 1], axes[col, 2] = r02, r12, r22
            origins[col, 0], origins[col, 1], origins[col, 2] = p0, p1, p2
        if j + 1 == jac_frame:
            k0, k1, k2 = p0, p1, p2
        if slot[j + 1] >= 0:
            _store(poses[slot[j + 1]], r00, r01, r02, r10, r11, r12, r20, r21, r22, p0, p1, p2)
    if jac_frame >= 0:
        _jacobian(J, kind, column, jac_frame, axes, origins, k0, k1, k2)


def _one(zero: FloatArray, kind: np.ndarray, column: np.ndarray, q: FloatArray, last: int,
         slot: np.ndarray, poses: FloatArray, jac_frame: int, J: FloatArray,
         links: FloatArray) -> None:  # pragma: no cover (compiled)
    """One configuration: q (dof,), poses (m, 4, 4), J (6, dof), links (n, 4, 4) or empty."""
    dof = q.shape[0]
    _configuration(zero, kind, column, q, last, slot, poses, jac_frame, J, links,
                   links.shape[0] == zero.shape[0], np.empty((dof, 3)), np.empty((dof, 3)))


def _batch(zero: FloatArray, kind: np.ndarray, column: np.ndarray, q: FloatArray, last: int,
           slot: np.ndarray, poses: FloatArray, jac_frame: int, J: FloatArray,
           links: FloatArray) -> None:  # pragma: no cover (compiled)
    """A batch, chunk by chunk: q (N, dof), poses (N, m, 4, 4), J (N, 6, dof), links
    (N, n, 4, 4); an output not asked for is a never-written dummy with a batch axis of 1."""
    N, dof = q.shape
    n = zero.shape[0]
    want_links = links.shape[1] == n
    n_chunks = (N + CHUNK - 1) // CHUNK
    for chunk in numba.prange(n_chunks):
        axes, origins = np.empty((dof, 3)), np.empty((dof, 3))
        for i in range(chunk * CHUNK, min(N, (chunk + 1) * CHUNK)):
            _configuration(zero, kind, column, q[i], last, slot,
                           poses[i if poses.shape[0] == N else 0], jac_frame,
                           J[i if J.shape[0] == N else 0],
                           links[i if want_links else 0], want_links, axes, origins)


@compiled(inline=True)
def _joint_value(q: FloatArray, col: int, kind: int) -> tuple[float, float, float]:
    """(q_j, cos q_j, sin q_j) of a link's joint (zeros for a fixed link; the trigonometry
    only for a revolute joint)."""
    if col < 0:
        return 0.0, 0.0, 0.0
    if kind == REVOLUTE:
        return q[col], np.cos(q[col]), np.sin(q[col])
    return q[col], 0.0, 0.0


@compiled(inline=True)
def _advance(zero: FloatArray, j: int, kind: int, qj: float, cq: float, sq: float,
             r00: float, r01: float, r02: float, r10: float, r11: float, r12: float,
             r20: float, r21: float, r22: float, p0: float, p1: float,
             p2: float) -> tuple[float, ...]:  # pragma: no cover (compiled)
    """The running pose ``bT(j-1) = [R | p]`` taken across link j (0-based) at joint value
    ``qj`` (``cq``, ``sq`` its cosine and sine): ``bTj = bT(j-1) · iTj_0 · Rz(q) / Tz(q)``."""
    a00, a01, a02, a03 = zero[j, 0, 0], zero[j, 0, 1], zero[j, 0, 2], zero[j, 0, 3]
    a10, a11, a12, a13 = zero[j, 1, 0], zero[j, 1, 1], zero[j, 1, 2], zero[j, 1, 3]
    a20, a21, a22, a23 = zero[j, 2, 0], zero[j, 2, 1], zero[j, 2, 2], zero[j, 2, 3]
    # p ← R·a + p, then R ← R·A
    p0, p1, p2 = (r00 * a03 + r01 * a13 + r02 * a23 + p0,
                  r10 * a03 + r11 * a13 + r12 * a23 + p1,
                  r20 * a03 + r21 * a13 + r22 * a23 + p2)
    r00, r01, r02 = (r00 * a00 + r01 * a10 + r02 * a20, r00 * a01 + r01 * a11 + r02 * a21,
                     r00 * a02 + r01 * a12 + r02 * a22)
    r10, r11, r12 = (r10 * a00 + r11 * a10 + r12 * a20, r10 * a01 + r11 * a11 + r12 * a21,
                     r10 * a02 + r11 * a12 + r12 * a22)
    r20, r21, r22 = (r20 * a00 + r21 * a10 + r22 * a20, r20 * a01 + r21 * a11 + r22 * a21,
                     r20 * a02 + r21 * a12 + r22 * a22)
    if kind == REVOLUTE:  # · Rz(q): x ← c·x + s·y, y ← c·y − s·x
        r00, r01 = cq * r00 + sq * r01, cq * r01 - sq * r00
        r10, r11 = cq * r10 + sq * r11, cq * r11 - sq * r10
        r20, r21 = cq * r20 + sq * r21, cq * r21 - sq * r20
    elif kind == PRISMATIC:  # · Tz(q): p ← p + q·z
        p0, p1, p2 = p0 + qj * r02, p1 + qj * r12, p2 + qj * r22
    return r00, r01, r02, r10, r11, r12, r20, r21, r22, p0, p1, p2


@compiled(inline=True)
def _store(out: FloatArray, r00: float, r01: float, r02: float, r10: float, r11: float,
           r12: float, r20: float, r21: float, r22: float, p0: float, p1: float,
           p2: float) -> None:  # pragma: no cover
    """Write ``[R | p; 0 0 0 1]`` into the 4x4 ``out``."""
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = r00, r01, r02, p0
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = r10, r11, r12, p1
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = r20, r21, r22, p2
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@compiled(inline=True)
def _link(out: FloatArray, A: FloatArray, kind: int, qj: float, cq: float,
          sq: float) -> None:  # pragma: no cover
    """``iTj(q) = iTj_0 · Rz(q)`` / ``· Tz(q)`` / ``iTj_0`` into the 4x4 ``out``; ``cq``,
    ``sq`` are cos q and sin q."""
    for r in range(4):
        for c in range(4):
            out[r, c] = A[r, c]
    if kind == REVOLUTE:
        for r in range(3):
            x, y = A[r, 0], A[r, 1]
            out[r, 0] = cq * x + sq * y
            out[r, 1] = cq * y - sq * x
    elif kind == PRISMATIC:
        for r in range(3):
            out[r, 3] += qj * A[r, 2]


@compiled(inline=True)
def _jacobian(J: FloatArray, kind: np.ndarray, column: np.ndarray, frame: int,
              axes: FloatArray, origins: FloatArray, k0: float, k1: float,
              k2: float) -> None:  # pragma: no cover
    """Every column of ``J`` (6, dof): the moving joints j ≤ ``frame`` (links 0..frame-1 in
    0-based terms) from their axes and origins, zero for the later ones; ``(k0, k1, k2)`` is
    the origin of ``frame``."""
    for j in range(kind.shape[0]):
        col = column[j]
        if col < 0:
            continue
        if j >= frame:
            for r in range(6):
                J[r, col] = 0.0
            continue
        z0, z1, z2 = axes[col, 0], axes[col, 1], axes[col, 2]
        if kind[j] == PRISMATIC:
            J[0, col] = J[1, col] = J[2, col] = 0.0
            J[3, col], J[4, col], J[5, col] = z0, z1, z2
            continue
        r0, r1, r2 = k0 - origins[col, 0], k1 - origins[col, 1], k2 - origins[col, 2]
        J[0, col], J[1, col], J[2, col] = z0, z1, z2
        J[3, col] = z1 * r2 - z2 * r1
        J[4, col] = z2 * r0 - z0 * r2
        J[5, col] = z0 * r1 - z1 * r0


@compiled(inline=True)
def _derivative(zero: FloatArray, kind: np.ndarray, column: np.ndarray, q: FloatArray,
                qd: FloatArray, frame: int, Jd: FloatArray, p: FloatArray, z: FloatArray,
                omega: FloatArray, p_dot: FloatArray,
                joint_kind: np.ndarray) -> None:  # pragma: no cover (compiled)
    """J̇ (6, dof) of ``frame`` along ``qd`` for one configuration, base axes, angular first.

    Walk to ``frame`` keeping each moving joint's axis z_j and origin p_j; then, joint by
    joint, ω_j = Σ z_i q̇_i (revolute i ≤ j) and ṗ_j = ω_j × p_j − Σ_{i ≤ j} (z_i q̇_i × p_i
    (revolute) − z_i q̇_i (prismatic)); column j is [ż_j ; ż_j × (p_k − p_j) + z_j × (ṗ_k −
    ṗ_j)] (revolute) or [0 ; ż_j] (prismatic), with ż_j = ω_j × z_j. ``p``, ``z``,
    ``omega``, ``p_dot`` (dof, 3) and ``joint_kind`` (dof,) are scratch.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    p0 = p1 = p2 = 0.0
    count = 0
    for j in range(frame):
        col = column[j]
        qj, cq, sq = _joint_value(q, col, kind[j])
        r00, r01, r02, r10, r11, r12, r20, r21, r22, p0, p1, p2 = _advance(
            zero, j, kind[j], qj, cq, sq, r00, r01, r02, r10, r11, r12, r20, r21, r22,
            p0, p1, p2)
        if col >= 0:
            z[col, 0], z[col, 1], z[col, 2] = r02, r12, r22
            p[col, 0], p[col, 1], p[col, 2] = p0, p1, p2
            joint_kind[col] = kind[j]
            count = col + 1
    w0 = w1 = w2 = m0 = m1 = m2 = 0.0  # ω so far; Σ (spin × p − slide) so far
    for c in range(count):
        s0, s1, s2 = z[c, 0] * qd[c], z[c, 1] * qd[c], z[c, 2] * qd[c]
        if joint_kind[c] == REVOLUTE:
            w0, w1, w2 = w0 + s0, w1 + s1, w2 + s2
            m0 += s1 * p[c, 2] - s2 * p[c, 1]
            m1 += s2 * p[c, 0] - s0 * p[c, 2]
            m2 += s0 * p[c, 1] - s1 * p[c, 0]
        else:
            m0, m1, m2 = m0 - s0, m1 - s1, m2 - s2
        omega[c, 0], omega[c, 1], omega[c, 2] = w0, w1, w2
        p_dot[c, 0] = w1 * p[c, 2] - w2 * p[c, 1] - m0
        p_dot[c, 1] = w2 * p[c, 0] - w0 * p[c, 2] - m1
        p_dot[c, 2] = w0 * p[c, 1] - w1 * p[c, 0] - m2
    k0 = w1 * p2 - w2 * p1 - m0  # ṗ_k (p0, p1, p2 is the origin of the frame now)
    k1 = w2 * p0 - w0 * p2 - m1
    k2 = w0 * p1 - w1 * p0 - m2
    for c in range(Jd.shape[1]):
        for r in range(6):
            Jd[r, c] = 0.0
    for c in range(count):
        z0, z1, z2 = z[c, 0], z[c, 1], z[c, 2]
        o0, o1, o2 = omega[c, 0], omega[c, 1], omega[c, 2]
        d0, d1, d2 = o1 * z2 - o2 * z1, o2 * z0 - o0 * z2, o0 * z1 - o1 * z0  # ż_j
        if joint_kind[c] != REVOLUTE:
            Jd[3, c], Jd[4, c], Jd[5, c] = d0, d1, d2
            continue
        e0, e1, e2 = p0 - p[c, 0], p1 - p[c, 1], p2 - p[c, 2]
        f0, f1, f2 = k0 - p_dot[c, 0], k1 - p_dot[c, 1], k2 - p_dot[c, 2]
        Jd[0, c], Jd[1, c], Jd[2, c] = d0, d1, d2
        Jd[3, c] = d1 * e2 - d2 * e1 + z1 * f2 - z2 * f1
        Jd[4, c] = d2 * e0 - d0 * e2 + z2 * f0 - z0 * f2
        Jd[5, c] = d0 * e1 - d1 * e0 + z0 * f1 - z1 * f0


def _derivatives(zero: FloatArray, kind: np.ndarray, column: np.ndarray, q: FloatArray,
                 qd: FloatArray, frame: int, Jd: FloatArray) -> None:  # pragma: no cover
    """:func:`_derivative` for every row of q and qd (N, dof) into Jd (N, 6, dof)."""
    dof = q.shape[1]
    p, z = np.empty((dof, 3)), np.empty((dof, 3))
    omega, p_dot = np.empty((dof, 3)), np.empty((dof, 3))
    joint_kind = np.empty(dof, dtype=np.int64)
    for i in range(q.shape[0]):
        _derivative(zero, kind, column, q[i], qd[i], frame, Jd[i], p, z, omega, p_dot,
                    joint_kind)


_derivatives_compiled = compiled()(_derivatives)


def jacobian_derivative(chain: Chain, q: FloatArray, qd: FloatArray, frame: int) -> Jacobian:
    """J̇ ``(..., 6, dof)`` of ``frame`` along ``qd`` (base axes, angular rows first), for a
    checked, C-contiguous float64 q and qd of the same shape ``(dof,)`` or ``(N, dof)``."""
    p = plan(chain)
    batch = q.ndim == 2
    q2 = q if batch else q[None, :]
    qd2 = np.ascontiguousarray(qd if batch else qd[None, :])
    Jd = np.empty((q2.shape[0], 6, chain.dof))
    _derivatives_compiled(p.zero, p.kind, p.column, np.ascontiguousarray(q2), qd2, frame, Jd)
    return Jd if batch else Jd[0]


def _fused_one(zero: FloatArray, code: np.ndarray, q: FloatArray, poses: FloatArray,
               last: int, jac_frame: int, J: FloatArray) -> float:  # pragma: no cover (compiled)
    """One configuration, frames up to ``last``: every frame's pose when ``poses`` is
    (n + 1, 4, 4) (none stored when it is empty), and the Jacobian of ``jac_frame`` (J (6, dof),
    if ``jac_frame >= 0``), in one call with few arguments (each costs numba's dispatch):
    ``code`` (4, n + 1) holds the kinds, columns, every frame's slot and no frame's. Returns
    ``max |q|`` (NaN if q holds one), which the caller checks after."""
    top = 0.0
    for v in q:
        a = abs(v)
        if not a <= top:
            top = a
            if a != a:  # NaN: nothing to compute, the caller raises
                return float(a)
    dof = q.shape[0]
    slot = code[2] if poses.shape[0] else code[3]
    _configuration(zero, code[0], code[1], q, last, slot, poses, jac_frame, J, poses, False,
                   np.empty((dof, 3)), np.empty((dof, 3)))
    return top


_single = compiled()(_one)
_fused_single = compiled()(_fused_one)
_serial = compiled()(_batch)
_parallel = compiled(parallel=True)(_batch)

_threads = 1


def threads() -> int:
    """The threads a batch larger than one chunk uses."""
    return _threads


def set_threads(count: int) -> None:
    """Use ``count`` threads for batches larger than one chunk (1: serial, the default)."""
    global _threads
    if count < 1:
        raise ValueError(f"threads must be at least 1, got {count}")
    _threads = count


class Plan(NamedTuple):
    """What the kernel reads of a chain, computed once per chain."""

    zero: FloatArray  # (n, 4, 4) iTj_0, C-contiguous
    kind: np.ndarray  # (n,) int64: REVOLUTE, PRISMATIC or FIXED
    column: np.ndarray  # (n,) int64: column of q of link j's joint, -1 for a fixed link
    selections: dict[tuple[int, ...], tuple[np.ndarray, int, int]]  # frames -> _selection
    every: tuple[np.ndarray, int, int]  # the selection of every frame, 0..n
    code: np.ndarray  # (4, n + 1) int64: kind, column (padded with -1), every slot, no slot


_SELECTIONS_KEPT = 32
"""Frame selections remembered per chain (each is one small array)."""


def _build_plan(chain: Chain) -> Plan:
    kind = np.array([_KIND[t] for t in chain.joint_types], dtype=np.int64)
    column = np.full(chain.n_links, -1, dtype=np.int64)
    column[np.array(chain.moving_links, dtype=np.int64) - 1] = np.arange(chain.dof)
    n = chain.n_links
    every = (np.arange(n + 1, dtype=np.int64), n + 1, n)
    code = np.full((4, n + 1), -1, dtype=np.int64)  # row 3: no frame's pose is stored
    code[0, :n], code[1, :n], code[2] = kind, column, every[0]
    return Plan(np.ascontiguousarray(chain.zero_transforms), kind, column, {}, every, code)


def forward_every(chain: Chain, q: FloatArray, jacobian_of: int) -> tuple[Transform, Jacobian,
                                                                         float]:
    """One configuration q ``(dof,)`` (float64, C-contiguous, not yet checked): every frame's
    pose ``(n + 1, 4, 4)``, the Jacobian of ``jacobian_of`` ``(6, dof)`` (or an empty one if
    it is -1) and ``max |q|`` for the caller's check (NaN if q holds one)."""
    p = plan(chain)
    poses = np.empty((chain.n_links + 1, 4, 4))
    J = np.empty((6, chain.dof)) if jacobian_of >= 0 else _NO_JACOBIAN_ONE
    top: float = _fused_single(p.zero, p.code, q, poses, chain.n_links, jacobian_of, J)
    return poses, J, top


def jacobian_one(chain: Chain, q: FloatArray, frame: int) -> tuple[Jacobian, float]:
    """One configuration q ``(dof,)`` (float64, C-contiguous, not yet checked): the Jacobian
    of frame index ``frame`` ``(6, dof)``, in one call that walks the chain only up to it and
    stores no pose, and ``max |q|`` for the caller's check (NaN if q holds one)."""
    p = plan(chain)
    J = np.empty((6, chain.dof))
    top: float = _fused_single(p.zero, p.code, q, _NO_LINKS, frame, frame, J)
    return J, top


def plan(chain: Chain) -> Plan:
    """The chain's kernel plan (cached on the chain)."""
    return chain.memo("kernel_plan", _build_plan)


def _selection(p: Plan, n: int, frames: tuple[int, ...]) -> tuple[np.ndarray, int, int]:
    """``slot[k]``: where frame k's pose goes (-1: not stored), how many are stored, and the
    last of them."""
    found = p.selections.get(frames)
    if found is None:
        slot = np.full(n + 1, -1, dtype=np.int64)
        slot[list(frames)] = np.arange(len(frames))
        found = (slot, len(frames), max(frames, default=0))
        if len(p.selections) < _SELECTIONS_KEPT:
            p.selections[frames] = found
    return found


_OUTPUT_TYPES = (np.dtype(np.float64), np.dtype(np.float32))


def _output(given: np.ndarray | None, shape: tuple[int, ...]) -> np.ndarray:
    """``given`` checked as an output of ``shape``, else a fresh float64 array."""
    if given is None:
        return np.empty(shape)
    if not isinstance(given, np.ndarray) or given.shape != shape \
            or given.dtype not in _OUTPUT_TYPES or not given.flags.c_contiguous \
            or not given.flags.writeable:
        got = (f"shape {given.shape}, {given.dtype}" if isinstance(given, np.ndarray)
               else type(given).__name__)
        raise ArgumentError(f"out: expected a writable C-contiguous float64 or float32 array "
                            f"of shape {shape}, got {got}", location=("out",))
    return given


_NO_POSES = np.empty((1, 0, 4, 4))  # the dummies of outputs not asked for (never written)
_NO_JACOBIAN = np.empty((1, 6, 0))
_NO_LINKS = np.empty((0, 4, 4))
_NO_JACOBIAN_ONE = np.empty((6, 0))


def forward(
    chain: Chain,
    q: FloatArray,
    *,
    frames: tuple[int, ...] | None = (),
    jacobian_of: int | None = None,
    links: bool = False,
    out: tuple[np.ndarray | None, np.ndarray | None] = (None, None),
) -> tuple[Transform | None, Jacobian | None, Transform | None]:
    """Poses ``bTk`` of ``frames`` ``(..., len(frames), 4, 4)``, the Jacobian of frame
    ``jacobian_of`` ``(..., 6, dof)`` (base axes, angular first) and the link transforms
    ``iTj(q)`` ``(..., n, 4, 4)`` (if ``links``), for a checked, C-contiguous float64 q of
    shape ``(dof,)`` or ``(N, dof)``.

    Frame indices are 0..n, already checked and distinct; ``frames=None`` is every frame.
    Nothing beyond the last frame asked is computed; what is not asked for is returned as
    None. ``out`` gives the arrays to write the poses and the Jacobian into (float64 or
    float32, C-contiguous, writable, of exactly those shapes) instead of fresh ones.
    """
    p = plan(chain)
    n = chain.n_links
    slot, count, last = p.every if frames is None else _selection(p, n, frames)
    jac = -1 if jacobian_of is None else jacobian_of
    if jac > last:
        last = jac
    given_poses, given_J = out
    if q.ndim == 1:
        poses = _output(given_poses, (count, 4, 4))
        J = _output(given_J, (6, chain.dof))
        L = np.empty((n, 4, 4)) if links else _NO_LINKS
        _single(p.zero, p.kind, p.column, q, last, slot, poses, jac, J, L)
    else:
        N = q.shape[0]
        poses = _output(given_poses, (N, count, 4, 4)) if count else _NO_POSES
        J = _output(given_J, (N, 6, chain.dof)) if jac >= 0 else _NO_JACOBIAN
        L = np.empty((N, n, 4, 4)) if links else _NO_POSES
        kernel = _serial
        if _threads > 1 and N > CHUNK:
            kernel = _parallel
            numba.set_num_threads(min(_threads, numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]
        kernel(p.zero, p.kind, p.column, q, last, slot, poses, jac, J, L)
    return (poses if count else None), (J if jac >= 0 else None), (L if links else None)


@compiled()
def max_abs(values: FloatArray) -> float:  # pragma: no cover (compiled)
    """Largest ``|v|`` of a C-contiguous array, NaN if any entry is NaN (0 when empty)."""
    flat = values.ravel()
    top = 0.0
    for v in flat:
        a = abs(v)
        if not a <= top:  # true for a NaN too: it then stays
            top = a
            if a != a:
                return a
    return top


def warm_up_steps(chain: Chain, q_one: FloatArray, parallel: bool = False
                  ) -> list[tuple[str, Callable[[], None]]]:
    """What compiles (or loads from the cache) every kernel variant a request can reach, in
    steps named for a progress log: on ``chain`` at ``q_one`` ``(dof,)`` (any chain with a
    revolute and a prismatic joint)."""
    q = np.ascontiguousarray(np.asarray(q_one, dtype=np.float64)[None, :])
    every = tuple(range(chain.n_links + 1))

    def variants(qs: FloatArray) -> None:
        forward(chain, qs, frames=every, jacobian_of=chain.n_links, links=True)
        forward(chain, qs, frames=(1,))
        forward_every(chain, q[0], chain.n_links)
        forward_every(chain, np.array(q[0]), -1)  # q writable and read-only
        max_abs(qs)
        jacobian_derivative(chain, qs, qs, chain.n_links)

    def inverse() -> None:
        from ._ik_kernel import warm_up as warm_up_ik  # it builds on this module

        p = plan(chain)
        warm_up_ik(p.zero, p.kind, p.column, parallel=False)  # the service solves serially

    def threaded() -> None:  # a batch over more than one chunk, on two threads
        global _threads
        kept, _threads = _threads, max(_threads, 2)
        try:
            forward(chain, np.repeat(q, CHUNK + 1, axis=0), frames=every,
                    jacobian_of=chain.n_links)
        finally:
            _threads = kept

    steps = [("poses and Jacobians of one configuration", lambda: variants(q[0])),
             ("poses and Jacobians of batches", lambda: variants(q)),
             ("inverse kinematics", inverse)]
    if parallel:
        steps.append(("batches on several threads", threaded))
    return [(what, _quietly(step)) for what, step in steps]


def _quietly(step: Callable[[], None]) -> Callable[[], None]:
    """``step`` with numba's warnings silenced."""
    def run() -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", numba.NumbaWarning)
            step()
    return run
