"""Direct kinematics for large batches, in a structure-of-arrays layout.

The configurations are processed in chunks (see :func:`chunk_size`). Within a chunk, the pose
of frame k is a block ``F[k]`` of shape ``(4, 4, B)``: entry ``F[k, i, c]`` is ``bTk[i, c]`` as one
contiguous array over the B configurations. So every numpy call is a long element-wise
operation (or one small-by-wide BLAS product) instead of a matmul over 4x4 blocks:

- the constant ``iTj_0`` (A) multiplies every row: ``F[k, i] = Aᵀ · F[k-1, i]``;
- a revolute joint mixes the x and y columns by ``cos q``, ``sin q``;
- a prismatic joint moves the origin column by ``q`` times the z column.

Each chunk is then copied, with one 2-D transpose, into the public layouts
``(N, n + 1, 4, 4)`` and ``(N, 6, dof)``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._types import FloatArray, Jacobian, Transform
from .chain import Chain

CHUNK_BYTES = 2 * 1024 * 1024
"""Size of a chunk's frame buffer: small enough to stay in a core's cache."""
MIN_CHUNK, MAX_CHUNK = 128, 4096
"""Configurations per chunk, at least (to amortise numpy's per-call cost) and at most."""


def chunk_size(n_links: int) -> int:
    """Configurations per chunk for a chain of ``n_links``: 2048 for seven links, fewer for
    long chains, so that the frame buffer keeps to :data:`CHUNK_BYTES`."""
    return int(np.clip(CHUNK_BYTES // ((n_links + 1) * 16 * 8), MIN_CHUNK, MAX_CHUNK))


def forward(
    chain: Chain, q: FloatArray, *, jacobian_frame: int | None, want_poses: bool = True
) -> tuple[Transform | None, Jacobian | None]:
    """Base poses of every frame and the Jacobian of one frame, for q of shape ``(N, dof)``.

    The Jacobian is projected on the base frame with angular rows first. Either output is
    None when not asked for.
    """
    N, n = q.shape[0], chain.n_links
    poses = np.empty((N, n + 1, 4, 4)) if want_poses else None
    J = np.empty((N, 6, chain.dof)) if jacobian_frame is not None else None
    last = n if want_poses or jacobian_frame is None else jacobian_frame
    chunk = chunk_size(n)
    F = _frames(last, min(chunk, N))
    J_chunk = np.zeros((6, chain.dof, F.shape[-1]))
    for start in range(0, N, chunk):
        stop = min(start + chunk, N)
        if stop - start != F.shape[-1]:
            F = _frames(last, stop - start)
            J_chunk = np.zeros((6, chain.dof, F.shape[-1]))
        _compose(chain, np.ascontiguousarray(q[start:stop].T), F)
        if poses is not None:
            _transpose_into(poses[start:stop], F)
        if J is not None and jacobian_frame is not None:
            _transpose_into(J[start:stop], _jacobian(chain, F, jacobian_frame, J_chunk))
    return poses, J


def _frames(last: int, B: int) -> FloatArray:
    """A chunk buffer for frames 0..last: frame 0 is the identity, every last row [0 0 0 1]."""
    F = np.empty((last + 1, 4, 4, B))
    F[0] = np.eye(4)[:, :, None]
    F[1:, 3] = np.array([0.0, 0.0, 0.0, 1.0])[:, None]
    return F


def _transpose_into(out: FloatArray, soa: FloatArray) -> None:
    """Copy ``soa`` (..., B) into the contiguous ``out`` (B, ...): batch axis first."""
    np.copyto(out.reshape(out.shape[0], -1), soa.reshape(-1, soa.shape[-1]).T)


def _compose(chain: Chain, qT: FloatArray, F: FloatArray) -> None:
    """Fill ``F[1:]`` (frames 1..len(F)-1) for the chunk ``qT`` of shape ``(dof, B)``."""
    B = qT.shape[1]
    plan = _plan(chain)
    cos, sin = np.cos(qT[plan.revolute_columns]), np.sin(qT[plan.revolute_columns])
    tmp, tmp2 = np.empty((3, B)), np.empty((3, B))
    for k in range(1, F.shape[0]):
        np.matmul(plan.zero_transposed[k - 1], F[k - 1, :3], out=F[k, :3])
        row = plan.trig_row[k - 1]
        if row >= 0:  # revolute
            x, y = F[k, :3, 0], F[k, :3, 1]
            c, s = cos[row], sin[row]
            np.multiply(x, s, out=tmp)  # tmp = s·x
            x *= c
            x += np.multiply(y, s, out=tmp2)  # x' = c·x + s·y
            y *= c
            y -= tmp  # y' = c·y - s·x
        elif plan.column[k - 1] >= 0:  # prismatic
            F[k, :3, 3] += np.multiply(F[k, :3, 2], qT[plan.column[k - 1]], out=tmp)


def _jacobian(chain: Chain, F: FloatArray, frame: int, J: FloatArray) -> FloatArray:
    """Jacobian of ``frame`` for one chunk into ``J`` (6, dof, B): base axes, angular first.

    ``J`` starts zeroed; the entries this writes are the same for every chunk, so a buffer
    can be reused from chunk to chunk without zeroing it again.
    """
    B = F.shape[-1]
    p_k = F[frame, :3, 3]
    r, tmp = np.empty((3, B)), np.empty(B)
    prismatic = set(chain.prismatic_columns)
    for col, link in enumerate(chain.moving_links):
        if link > frame:
            break
        z = F[link, :3, 2]
        if col in prismatic:
            J[3:, col] = z
            continue
        J[:3, col] = z
        np.subtract(p_k, F[link, :3, 3], out=r)
        for i, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):  # (z × r)_i = z_a r_b - z_b r_a
            out = J[3 + i, col]
            np.multiply(z[a], r[b], out=out)
            out -= np.multiply(z[b], r[a], out=tmp)
    return J


class _Plan(NamedTuple):
    zero_transposed: FloatArray  # (n, 4, 4): iTj_0ᵀ, acting on each row of the frame
    revolute_columns: list[int]  # q columns of the revolute joints
    trig_row: list[int]  # per link: its row in the cos/sin arrays, or -1
    column: list[int]  # per link: its column in q, or -1 for a fixed link


def _build_plan(chain: Chain) -> _Plan:
    column = [-1] * chain.n_links
    for col, link in enumerate(chain.moving_links):
        column[link - 1] = col
    revolute_columns = [col for col in range(chain.dof) if col not in chain.prismatic_columns]
    trig_row = [-1] * chain.n_links
    for row, col in enumerate(revolute_columns):
        trig_row[chain.moving_links[col] - 1] = row
    zero_transposed = np.ascontiguousarray(chain.zero_transforms.transpose(0, 2, 1))
    return _Plan(zero_transposed, revolute_columns, trig_row, column)


def _plan(chain: Chain) -> _Plan:
    return chain.memo("soa_plan", _build_plan)
