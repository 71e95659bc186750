"""What a Jacobian says about the arm: singular values, rank (with its tolerance), condition
number, Yoshikawa manipulability, the task-space directions lost, and the joints whose columns
coincide or whose axes are parallel (:func:`analyze`). One configuration ``(dof,)`` or a batch
``(N, dof)``; metres and radians.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._types import ArrayLike, FloatArray
from .chain import Chain, JointType
from .conventions import Reference, RowOrder, row_labels
from .exceptions import ArgumentError
from .forward import (
    Frame,
    forward_kinematics,
)
from .jacobians import _checked, _offset, _point_jacobian

__all__ = [
    "RANK_RTOL",
    "Analysis",
    "analyze",
    "rank_tolerance",
    "reach",
]


@dataclass(frozen=True)
class Analysis:
    """What a Jacobian says about the arm at q (one configuration).

    ``rows`` are the rows analysed (a subset of ``wx wy wz vx vy vz``); ``singular_values``
    are in decreasing order; ``rank`` counts those above ``tolerance``; ``lost_directions``
    are unit task-space directions (on the same rows) that no joint velocity can produce;
    ``manipulability`` is Yoshikawa's ``√det(J Jᵀ)`` of all rows, of the linear rows
    (``trans``) and of the angular rows (``rot``), 0 where the rows outnumber the joints;
    ``coincident`` lists groups of joints whose columns are equal (to the tolerance) and
    ``parallel`` groups of revolute joints whose axes are parallel.
    """

    rows: tuple[str, ...]
    singular_values: FloatArray
    tolerance: float
    rank: int
    condition_number: float
    manipulability: dict[str, float]
    lost_directions: FloatArray
    coincident: tuple[tuple[str, ...], ...]
    parallel: tuple[tuple[str, ...], ...]

    joint_count: int

    @property
    def singular(self) -> bool:
        """True when the rank is below the smaller of the number of rows and of joints."""
        return self.rank < min(len(self.rows), self.joint_count)


RANK_RTOL = 1e-9
"""The rank counts singular values above ``RANK_RTOL · max(σ_max, reach)``."""


def reach(chain: Chain, q: ArrayLike) -> float:
    """An upper bound of the chain's extent at one configuration q (metres): the summed
    absolute translations of its links plus the prismatic joints' travel.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,)
        One configuration: radians (revolute), metres (prismatic).

    Returns
    -------
    float
        Metres.
    """
    q_arr = np.asarray(q, dtype=np.float64)
    return float(np.abs(chain.zero_transforms[:, :3, 3]).sum()) + float(
        np.abs(q_arr[list(chain.prismatic_columns)]).sum())


def rank_tolerance(J: FloatArray, reach: float) -> float:
    """The rank tolerance of a Jacobian: ``1e-9 · max(σ_max, reach)`` — relative to the
    largest singular value and to the chain's reach (its summed translations, metres), so
    that it means the same for a small and a large arm.

    Parameters
    ----------
    J : ndarray, shape (6, dof)
        A geometric Jacobian (angular rows in rad/s, linear in m/s, per unit joint speed).
    reach : float
        The chain's summed translations, metres.

    Returns
    -------
    float
        Singular values below it count as zero.
    """
    top = float(np.linalg.norm(J, 2)) if J.size else 0.0
    return RANK_RTOL * max(top, reach, 1e-300)


def analyze(
    chain: Chain, q: ArrayLike, frame: Frame | None = None, *, point: ArrayLike | None = None,
    rows: Sequence[str] | None = None, degrees: bool = False,
) -> Analysis | list[Analysis]:
    """Singular values, rank, condition number, manipulability, lost directions and
    coincident / parallel joints of the Jacobian of ``frame`` (or ``point``) at q: one
    :class:`Analysis`, or a list of them for a batch ``(N, dof)``.

    ``rows`` picks the task-space rows analysed (default all six, e.g. ``["vx", "vy"]`` for
    a planar arm's position).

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
    rows : sequence of str, optional
        The task-space rows analysed, among ``wx wy wz vx vy vz`` (default: all six).
    degrees : bool
        Read revolute q (and q̇) in degrees (and degrees per second).

    Returns
    -------
    Analysis or list of Analysis
        One per configuration (a list for a batch).
    """
    q_arr, _ = _checked(chain, q, None, degrees)
    if q_arr.ndim == 2:
        return [_analyze(chain, q_i, frame, point, rows) for q_i in q_arr]
    return _analyze(chain, q_arr, frame, point, rows)


def _analyze(chain: Chain, q_arr: FloatArray, frame: Frame | None, point: ArrayLike | None,
             rows: Sequence[str] | None) -> Analysis:
    J_all, _ = _point_jacobian(chain, q_arr, frame, _offset(point), Reference.BASE,
                               RowOrder.ANGULAR_FIRST)
    labels = row_labels(RowOrder.ANGULAR_FIRST)
    chosen = tuple(labels) if rows is None else tuple(rows)
    unknown = [r for r in chosen if r not in labels]
    if unknown or not chosen or len(set(chosen)) != len(chosen):
        raise ArgumentError(f"rows: expected distinct names among {', '.join(labels)}, "
                                 f"got {list(chosen)}")
    J = J_all[[labels.index(r) for r in chosen]]
    tolerance = rank_tolerance(J, reach(chain, q_arr))
    U, sigma, _ = np.linalg.svd(J, full_matrices=True) if J.size else (
        np.eye(len(chosen)), np.zeros(0), None)
    sigma = np.abs(sigma)  # LAPACK may return -0.0 for a zero singular value
    rank = int((sigma > tolerance).sum())
    condition = float(sigma[0] / sigma[-1]) if sigma.size and sigma[-1] > tolerance \
        else float("inf")
    manipulability = {"all": _yoshikawa(J), "trans": _yoshikawa(J_all[3:]),
                      "rot": _yoshikawa(J_all[:3])}
    names = chain.joint_names
    return Analysis(
        rows=chosen, singular_values=sigma, tolerance=tolerance, rank=rank,
        condition_number=condition, manipulability=manipulability,
        lost_directions=U[:, rank:].T.copy(), coincident=_groups(J_all, names, tolerance),
        parallel=_parallel_axes(chain, q_arr, names), joint_count=chain.dof)


def _yoshikawa(J: FloatArray) -> float:
    """``√det(J Jᵀ)``: the product of the singular values; 0 with more rows than columns."""
    if J.shape[0] > J.shape[1]:
        return 0.0
    return float(np.prod(np.linalg.svd(J, compute_uv=False)))


def _groups(J: FloatArray, names: tuple[str, ...], tolerance: float) -> tuple[tuple[str, ...],
                                                                             ...]:
    """Groups of two or more joints whose Jacobian columns are equal to ``tolerance``."""
    same = np.abs(J[:, :, None] - J[:, None, :]).max(axis=0) <= tolerance
    return _clusters(names, same)


def _parallel_axes(chain: Chain, q: FloatArray, names: tuple[str, ...]) -> tuple[
        tuple[str, ...], ...]:
    """Groups of revolute joints whose axes are parallel (or antiparallel) at q."""
    poses = forward_kinematics(chain, q).base_transforms
    axes = poses[list(chain.moving_links)][:, :3, 2]
    revolute = np.array([joint is JointType.REVOLUTE for joint in chain.moving_joint_types])
    crossing = np.linalg.norm(np.cross(axes[:, None, :], axes[None, :, :]), axis=-1)
    return _clusters(names, (crossing <= 1e-9) & revolute[:, None] & revolute[None, :])


def _clusters(names: tuple[str, ...], same: np.ndarray) -> tuple[tuple[str, ...], ...]:
    """Connected groups (size ≥ 2) of the symmetric relation ``same`` (a boolean matrix),
    in joint order."""
    parent = list(range(len(names)))

    def root(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for a, b in zip(*np.nonzero(np.triu(same, 1)), strict=True):
        parent[root(int(b))] = root(int(a))
    groups: dict[int, list[str]] = {}
    for a in range(len(names)):
        groups.setdefault(root(a), []).append(names[a])
    return tuple(tuple(group) for group in groups.values() if len(group) > 1)
