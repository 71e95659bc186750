"""Workspace and manipulability maps: where a frame can be, and how well it moves there.

:func:`workspace` samples q uniformly within the joint limits (the chain's, else ±π rad and
±1 m), places the frame, measures its Jacobian (Yoshikawa manipulability of all rows and of
the translational rows, inverse condition number; :mod:`kinematics._workspace_kernel`) and
reduces all of it into a voxel grid in compiled code, chunk by chunk: memory holds the grid,
whatever the number of samples. With a ``dask.distributed`` client the chunks run as Dask
tasks, reduced as a tree. Sample i depends only on (seed, i): the counts are the same however
the work is chunked and wherever it runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _workspace_kernel
from ._kernel import plan
from ._types import FloatArray
from .chain import Chain, JointType, finite_bounds, position_bounds
from .exceptions import ArgumentError
from .forward import Frame

__all__ = ["MAX_VOXELS", "Workspace", "workspace", "workspace_grid"]

MAX_VOXELS = 50_000_000
"""The most voxels a grid may have (64 bytes each: 3.2 GB)."""
_MAX_SIDE = math.floor(MAX_VOXELS ** (1 / 3))
"""The most voxels along a side of the (cubic) grid."""
DEFAULT_CHUNK = 200_000
"""Samples per chunk (a task on a cluster) unless ``chunk`` says otherwise."""
_UNLIMITED_ANGLE, _UNLIMITED_TRAVEL = math.pi, 1.0


@dataclass(frozen=True)
class Workspace:
    """A voxel map of one frame's positions (base frame, metres).

    Voxel ``(i, j, k)`` spans ``origin + voxel · [i, i+1) × [j, j+1) × [k, k+1)``. Arrays are
    ``(nx, ny, nz)``: ``counts`` of samples, the largest and mean Yoshikawa manipulability of
    all rows (``manipulability_*``) and of the translational rows (``translational_*``, m^k for
    k the rank), the largest and mean inverse condition number, and ``reachability``: the
    share of the 64 equal-area bins of the frame's z axis reached (a capability map's grade).
    Means are 0 where a voxel has no sample."""

    origin: FloatArray
    voxel: float
    counts: np.ndarray
    manipulability_max: FloatArray
    manipulability_mean: FloatArray
    translational_max: FloatArray
    translational_mean: FloatArray
    inverse_condition_max: FloatArray
    inverse_condition_mean: FloatArray
    reachability: FloatArray
    samples: int
    seed: int
    frame: str
    chain: Chain

    @property
    def centers(self) -> FloatArray:
        """``(V, 3)`` centres of the voxels reached, metres, in the order of
        ``np.nonzero(counts)``."""
        cells = np.argwhere(self.counts > 0)
        return self.origin + (cells + 0.5) * self.voxel


@dataclass(frozen=True)
class _Grid:
    """What a chunk needs: the chain's kernel arrays, the sampling box, the grid."""

    zero: FloatArray
    kind: np.ndarray
    column: np.ndarray
    frame: int
    low: FloatArray
    high: FloatArray
    seed: int
    origin: FloatArray
    voxel: float
    shape: np.ndarray
    condition: bool


def _empty(grid: _Grid) -> FloatArray:
    """An empty grid: a record of ``RECORD`` numbers a voxel, each starting on a cache line."""
    return _records(int(np.prod(grid.shape)))


def _records(voxels: int, allocate: Callable[[int], FloatArray] = np.zeros) -> FloatArray:
    """``(voxels, RECORD)`` numbers (zeros, or as ``allocate`` leaves them) whose rows start
    on 64-byte boundaries."""
    R = _workspace_kernel.RECORD
    memory = allocate(voxels * R + R)
    skip = (-memory.ctypes.data % 64) // memory.itemsize
    return memory[skip:skip + voxels * R].reshape(voxels, R)


def _add(grid: _Grid, start: int, count: int, into: FloatArray) -> FloatArray:
    """Samples ``start .. start + count`` reduced into the grid ``into``."""
    _workspace_kernel.accumulate(grid.zero, grid.kind, grid.column, grid.frame, grid.low,
                                 grid.high, grid.seed, start, count, grid.origin, grid.voxel,
                                 grid.shape, into, into.view(np.uint64), grid.condition)
    return into


def _partial(grid: _Grid, start: int, count: int) -> FloatArray:
    """One chunk's own grid (a Dask task's)."""
    return _add(grid, start, count, _empty(grid))


def _merged(a: FloatArray, b: FloatArray) -> FloatArray:
    """Two grids as a new one (a Dask task must not change its inputs): counts and sums
    added, maxima the larger, orientation bits or-ed."""
    W = _workspace_kernel
    merged = _records(a.shape[0], np.empty)  # every number written below
    np.add(a[:, :W.MAXIMA], b[:, :W.MAXIMA], out=merged[:, :W.MAXIMA])
    np.maximum(a[:, W.MAXIMA:W.BITS], b[:, W.MAXIMA:W.BITS], out=merged[:, W.MAXIMA:W.BITS])
    np.bitwise_or(a.view(np.uint64)[:, W.BITS], b.view(np.uint64)[:, W.BITS],
                  out=merged.view(np.uint64)[:, W.BITS])
    return merged


def _sampling_box(chain: Chain) -> tuple[FloatArray, FloatArray]:
    """The joint limits, with ±π rad and ±1 m where a joint has none."""
    lower, upper = position_bounds(chain)
    return finite_bounds(chain, lower, upper, angle=_UNLIMITED_ANGLE, travel=_UNLIMITED_TRAVEL)


def _grid(chain: Chain, frame: int, voxel: float, low: FloatArray,
          high: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """A cube about the base that holds every position the frame can take: its half side is
    the links' translations up to the frame plus the prismatic joints' largest travel."""
    translations = np.linalg.norm(chain.zero_transforms[:frame, :3, 3], axis=-1).sum()
    travel = sum(max(abs(low[c]), abs(high[c])) for c, j in enumerate(chain.moving_links)
                 if j <= frame and chain.joint_types[j - 1] is JointType.PRISMATIC)
    reach = float(translations + travel)
    side = 2 * (reach + voxel) / voxel  # inf for a voxel near the smallest double
    if not side <= _MAX_SIDE:
        raise ArgumentError(f"voxel: {voxel:g} m makes more than {MAX_VOXELS:,} voxels for "
                            f"this chain's reach of {reach:.3g} m; the voxel must be at least "
                            f"{_up(2 * reach / (_MAX_SIDE - 2)):g} m", location=("voxel",))
    cells = max(1, math.ceil(side))
    origin = np.full(3, -cells * voxel / 2)
    return origin, np.array([cells, cells, cells], dtype=np.int64)


def _up(length: float) -> float:
    """``length`` rounded up to three significant digits."""
    step = 10.0 ** (math.floor(math.log10(length)) - 2)
    return math.ceil(length / step) * step


def workspace_grid(chain: Chain, voxel: float, frame: Frame = "e") -> tuple[FloatArray,
                                                                          np.ndarray]:
    """The grid a map of ``frame`` takes, before any sample: a cube about the base that holds
    every position the frame can reach within the sampled limits.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    voxel : float
        The voxel's side, metres.
    frame : str or int
        The frame mapped (default: the last frame).

    Returns
    -------
    (ndarray, ndarray)
        The grid's corner (3,), metres, and its shape (3,) in voxels.
    """
    if not math.isfinite(voxel) or voxel <= 0:
        raise ArgumentError(f"voxel: a positive length in metres, got {voxel!r}",
                            location=("voxel",))
    index = chain.frame_index(frame)
    low, high = _sampling_box(chain)
    return _grid(chain, index, float(voxel), low, high)


def workspace(chain: Chain, samples: int, voxel: float, frame: Frame = "e", seed: int = 0,
              client: Any = None, chunk: int | None = None,
              progress: Callable[[int, int], None] | None = None,
              condition: bool = True) -> Workspace:
    """The voxel map of ``frame``'s positions over ``samples`` uniform samples of q.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    samples : int
        Configurations sampled, uniformly within the joint limits (the chain's, else ±π rad
        and ±1 m).
    voxel : float
        The voxel's side, metres.
    frame : str or int
        The frame mapped (default: the last frame).
    seed : int
        The samples' seed: sample i depends only on (seed, i).
    client : dask.distributed.Client, optional
        Run the chunks as Dask tasks on its cluster, reduced as a tree.
    chunk : int, optional
        Samples per chunk (default 200,000).
    progress : callable, optional
        Called as ``progress(done, samples)`` as chunks finish, here or on the cluster.
    condition : bool
        Compute the inverse condition number (its eigenvalues are three quarters of the
        time; without it the map costs about 2 × the batch of poses and Jacobians).

    Returns
    -------
    Workspace
        The grid, ``(nx, ny, nz)`` arrays, and what it was made of.
    """
    if not isinstance(samples, int | np.integer) or samples <= 0:
        raise ArgumentError(f"samples: a positive integer, got {samples!r}",
                            location=("samples",))
    if not math.isfinite(voxel) or voxel <= 0:
        raise ArgumentError(f"voxel: a positive length in metres, got {voxel!r}",
                            location=("voxel",))
    size = DEFAULT_CHUNK if chunk is None else int(chunk)
    if size <= 0:
        raise ArgumentError(f"chunk: a positive integer, got {chunk!r}", location=("chunk",))
    index = chain.frame_index(frame)
    if index == 0 or not any(j <= index for j in chain.moving_links):
        raise ArgumentError(f"frame: no joint moves frame {chain.frame_names[index]!r}",
                            location=("frame",))
    low, high = _sampling_box(chain)
    origin, shape = _grid(chain, index, float(voxel), low, high)
    p = plan(chain)
    grid = _Grid(p.zero, p.kind, p.column, index, low, high, int(seed), origin, float(voxel),
                 shape, bool(condition))
    starts = list(range(0, int(samples), size))
    counts_of = [min(size, int(samples) - start) for start in starts]
    if client is None:  # one grid, every chunk reduced into it
        total = _empty(grid)
        for start, count in zip(starts, counts_of, strict=True):
            _add(grid, start, count, total)
            if progress is not None:
                progress(start + count, int(samples))
    else:
        total = _on_cluster(client, grid, starts, counts_of, progress, int(samples))
    return _result(chain, index, grid, total, int(samples))


def _on_cluster(client: Any, grid: _Grid, starts: list[int], counts: list[int],
                progress: Callable[[int, int], None] | None,
                samples: int) -> FloatArray:
    """The chunks as Dask tasks, their grids merged pairwise (a tree)."""
    # the grid's description is a few kilobytes: it travels with each task (a scattered
    # copy can be released while a later call with the same description scatters it again)
    level = client.map(_partial, [grid] * len(starts), starts, counts, pure=False)
    if progress is not None:
        from distributed import as_completed

        done, size_of = 0, dict(zip((f.key for f in level), counts, strict=True))
        for future in as_completed(level):  # type: ignore[no-untyped-call]
            done += size_of[future.key]
            progress(done, samples)
    while len(level) > 1:
        paired = [client.submit(_merged, level[i], level[i + 1], pure=False)
                  for i in range(0, len(level) - 1, 2)]
        level = paired + ([level[-1]] if len(level) % 2 else [])
    result: FloatArray = level[0].result()
    return result


def _result(chain: Chain, index: int, grid: _Grid, total: FloatArray,
            samples: int) -> Workspace:
    W = _workspace_kernel
    shape = tuple(int(n) for n in grid.shape)
    counts = total[:, W.COUNT].astype(np.int64)
    sums, maxima = total[:, W.SUMS:W.MAXIMA].T, total[:, W.MAXIMA:W.BITS].T
    with np.errstate(invalid="ignore", divide="ignore"):
        means = np.where(counts > 0, sums / np.maximum(counts, 1), 0.0)
    reached = np.bitwise_count(total.view(np.uint64)[:, W.BITS])

    def grid_of(values: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(values).reshape(shape)

    return Workspace(
        origin=grid.origin, voxel=grid.voxel, counts=grid_of(counts),
        manipulability_max=grid_of(maxima[0]), manipulability_mean=grid_of(means[0]),
        translational_max=grid_of(maxima[1]), translational_mean=grid_of(means[1]),
        inverse_condition_max=grid_of(maxima[2]), inverse_condition_mean=grid_of(means[2]),
        reachability=grid_of(reached / W.ORIENTATION_BINS),
        samples=samples, seed=grid.seed, frame=chain.frame_names[index], chain=chain)
