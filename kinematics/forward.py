"""Direct geometry and direct kinematics of a chain: the library's public algorithms.

Every function takes q as one configuration, shape ``(dof,)``, or a batch, shape ``(N, dof)``,
in radians (revolute) and metres (prismatic), and returns arrays with the batch axis first.

The course's ``geometricModel`` / ``kinematicModel`` map onto these calls:

=====================================  ==================================================
course method                          library call
=====================================  ==================================================
``BuildTree()``                        :class:`~kinematics.Chain` / ``Chain.from_transforms``
``updateDirectGeometry(q)``            :func:`link_transforms`
``getTransformWrtBase(k)``             :func:`transform_wrt_base`
(frame to frame, ``aTc``)              :func:`transform`
``updateJacobian()``                   :func:`jacobian`
=====================================  ==================================================
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TypeGuard

import numpy as np

from . import _kernel
from ._types import ArrayLike, FloatArray, Jacobian, Transform
from .chain import Chain
from .conventions import Reference, RowOrder, express_jacobian
from .exceptions import ArgumentError, ConfigurationError
from .transforms import invert_transform
from .validation import MAX_LENGTH, MAX_RATE, check_configuration

__all__ = [
    "Kinematics",
    "base_transforms",
    "check_chain_configuration",
    "check_joint_rates",
    "forward_kinematics",
    "frame_poses",
    "jacobian",
    "link_transforms",
    "transform",
    "transform_wrt_base",
]

Frame = str | int


def _read_only(array: np.ndarray | None) -> np.ndarray:
    """``array`` made read-only; None (an output not asked for) as an empty array."""
    if array is None:
        return _NOTHING
    array.setflags(write=False)
    return array


class Kinematics:
    """Poses of every frame of ``chain`` at ``q``, and the Jacobians asked of them.

    Build it with :func:`forward_kinematics`. ``base_transforms[..., k, :, :]`` is ``bTk``;
    index 0 is the base (identity). Every array it hands out is read-only or a fresh copy.
    """

    __slots__ = ("_jacobians", "_links", "base_transforms", "chain", "q")

    def __init__(self, chain: Chain, q: FloatArray, base_transforms: Transform,
                 jacobians: dict[int, Jacobian]) -> None:
        self.chain, self.q, self.base_transforms = chain, q, base_transforms
        self._jacobians = jacobians
        self._links: Transform | None = None

    @property
    def link_transforms(self) -> Transform:
        """``iTj(q)`` of every link j = 1..n, shape ``(..., n, 4, 4)``."""
        if self._links is None:
            self._links = _compute(self.chain, self.q, links=True)[2]
        return self._links

    def pose(self, frame: Frame) -> Transform:
        """``bTk``: pose of ``frame`` in the base frame, shape ``(..., 4, 4)``."""
        return self.base_transforms[..., self.chain.frame_index(frame), :, :]

    def transform(self, frame: Frame, wrt: Frame = 0) -> Transform:
        """``aTc``: pose of ``frame`` (c) expressed in frame ``wrt`` (a): ``inv(bTa) · bTc``."""
        return invert_transform(self.pose(wrt)) @ self.pose(frame)

    def jacobian(
        self,
        frame: Frame | None = None,
        *,
        reference: Reference | str = Reference.BASE,
        rows: RowOrder | str = RowOrder.ANGULAR_FIRST,
    ) -> Jacobian:
        """Geometric Jacobian ``(..., 6, dof)`` for the velocity of the origin of ``frame``.

        ``frame`` defaults to the last frame (the end-effector, or the tool where there is a
        tool link). Columns follow q; joints after ``frame`` give zero columns. Angular rows
        are rad/s per unit q̇, linear rows m/s per unit q̇. The default layout is returned
        read-only (it is cached); copy it to modify it.
        """
        k = self.chain.n_links if frame is None else self.chain.frame_index(frame)
        J = self._jacobians.get(k)
        if J is None:
            J = self._jacobians[k] = _compute(self.chain, self.q, jacobian_of=k)[1]
        if (reference is Reference.BASE and rows is RowOrder.ANGULAR_FIRST) or \
                (reference == Reference.BASE and rows == RowOrder.ANGULAR_FIRST):
            return J
        return express_jacobian(J, self.base_transforms[..., k, :, :], reference, rows)


def _compute(
    chain: Chain, q: FloatArray, *, frames: tuple[int, ...] = (), jacobian_of: int | None = None,
    links: bool = False,
) -> tuple[Transform, Jacobian, Transform]:
    """The kernel on a checked q of shape ``(dof,)`` or ``(N, dof)``: read-only poses,
    Jacobian and link transforms with the batch axis only where q has one (an output not
    asked for is returned as an empty array)."""
    poses, J, L = _kernel.forward(chain, q, frames=frames, jacobian_of=jacobian_of, links=links)
    return _read_only(poses), _read_only(J), _read_only(L)


_NOTHING = np.empty((0, 0, 0))
_NOTHING.setflags(write=False)



def forward_kinematics(
    chain: Chain, q: ArrayLike, *, jacobian_of: Frame | None = None,
    out: tuple[np.ndarray | None, np.ndarray | None] | None = None,
) -> Kinematics:
    """Poses of every frame at q in one pass, plus the Jacobian of ``jacobian_of`` if given.

    Parameters
    ----------
    chain : Chain
    q : array_like, shape (dof,) or (N, dof)
        Radians (revolute) and metres (prismatic).
    jacobian_of : frame name or index, optional
        Asking for the Jacobian here, rather than later from the result, computes it in the
        same pass as the poses.
    out : (poses, J), optional
        Arrays to write into instead of fresh ones: poses ``(..., n + 1, 4, 4)`` and J
        ``(..., 6, dof)`` (or None for either), float64 or float32 (computed in float64,
        stored in their type), C-contiguous. Reusing them across calls skips the allocation
        and first touch of fresh memory, the floor of large batches. The result then holds
        them as they are (writable: the caller owns them).

    Returns
    -------
    Kinematics
        ``base_transforms`` ``(..., n + 1, 4, 4)``; ``jacobian()`` ``(..., 6, dof)``.
    """
    frame = None if jacobian_of is None else chain.frame_index(jacobian_of)
    if out is not None:
        q_arr = check_chain_configuration(chain, q)
        all_poses, J_out, _ = _kernel.forward(chain, q_arr, frames=None, jacobian_of=frame,
                                              out=out)
        assert all_poses is not None
        jacobians = {} if J_out is None or frame is None else {frame: J_out}
        return Kinematics(chain, q_arr, all_poses, jacobians)
    if _one_configuration(q, chain):  # q checked by the kernel itself, in the same call
        q_arr = q
        if q.flags.writeable:
            q_arr = q.copy()
            q_arr.setflags(write=False)
        poses, J_one, top = _kernel.forward_every(chain, q_arr, -1 if frame is None else frame)
        J: Jacobian | None = J_one
        if not top <= MAX_LENGTH:  # NaN, or a large value: the full check says which
            q_arr = check_chain_configuration(chain, q_arr)
    else:
        q_arr = check_chain_configuration(chain, q)
        all_poses, J, _ = _kernel.forward(chain, q_arr, frames=None, jacobian_of=frame)
        assert all_poses is not None
        poses = all_poses
    poses.setflags(write=False)
    if J is None or frame is None:
        return Kinematics(chain, q_arr, poses, {})
    J.setflags(write=False)
    return Kinematics(chain, q_arr, poses, {frame: J})


def pose_and_jacobian(chain: Chain, q: FloatArray, frame: int) -> tuple[Transform, Jacobian]:
    """``bTk(q)`` ``(..., 4, 4)`` and the geometric Jacobian ``(..., 6, dof)`` (base axes,
    angular rows first) of frame index ``frame``, for a checked q, in one pass that walks the
    chain only up to it and keeps no other frame's pose: fresh, writable arrays."""
    poses, J, _ = _kernel.forward(chain, q, frames=(frame,), jacobian_of=frame)
    assert poses is not None and J is not None
    return poses[..., 0, :, :], J


def _one_configuration(q: object, chain: Chain) -> TypeGuard[FloatArray]:
    """Whether q is one configuration as the kernel reads it, for a kernel call that checks
    its values itself: float64 ``(dof,)``, C-contiguous (``dof > 0``)."""
    return (type(q) is np.ndarray and q.dtype is _FLOAT64 and q.shape == (chain.dof,)
            and q.flags.c_contiguous and chain.dof > 0)


def check_chain_configuration(chain: Chain, q: ArrayLike) -> FloatArray:
    """q checked for ``chain``: shape ``(dof,)`` or ``(N, dof)``, finite, and prismatic
    displacements within :data:`~kinematics.validation.MAX_LENGTH` (beyond it the results
    would overflow float64). Returns float64, C-contiguous, read-only.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.

    Returns
    -------
    ndarray, shape (dof,) or (N, dof)
        q as float64, C-contiguous, read-only.
    """
    fresh = False  # an array made here, of the caller's list: no copy needed
    bounded = False  # the list's values sum, in magnitude, to at most MAX_LENGTH (so each
    if isinstance(q, list):  # does; NaN and ±inf fail it): one configuration, as parsed
        try:
            values, q, fresh = q, np.array(q, dtype=np.float64), True
            bounded = q.ndim == 1 and sum(map(abs, values)) <= MAX_LENGTH
        except (TypeError, ValueError, OverflowError):
            pass  # check_configuration says why (or the array's own check below)
        else:  # a new array of a list: float64, C-contiguous and writable as made
            if bounded and q.shape == (chain.dof,) and chain.dof:
                q.setflags(write=False)
                return q
    if type(q) is np.ndarray and q.dtype is _FLOAT64 and 0 < q.ndim < 3 \
            and q.shape[-1] == chain.dof and q.size:
        flags = q.flags  # the common case: one pass over q (NaN and ±inf fail it too)
        if flags.c_contiguous and (bounded or _kernel.max_abs(q) <= MAX_LENGTH):
            if flags.writeable:
                q = q if fresh else q.copy()
                q.setflags(write=False)
            return q
    q_arr = np.ascontiguousarray(check_configuration(q, chain.dof))
    if q_arr.size and not _kernel.max_abs(q_arr) <= MAX_LENGTH:
        columns = list(chain.prismatic_columns)
        if columns and np.abs(q_arr[..., columns]).max() > MAX_LENGTH:
            raise ConfigurationError(f"q: a prismatic displacement is beyond {MAX_LENGTH:g} m, "
                                     "where results would overflow float64")
    if q_arr is q:
        q_arr = q_arr.copy()
    return _read_only(q_arr)


def check_joint_rates(chain: Chain, qdot: ArrayLike) -> FloatArray:
    """q̇ checked for ``chain``: shaped like a configuration (``(dof,)`` or ``(N, dof)``),
    finite, every rate within :data:`~kinematics.validation.MAX_RATE` (beyond it J̇ q̇ could
    overflow float64). Errors are :class:`ConfigurationError` at ``qdot`` (and the entry).

    Parameters
    ----------
    chain : Chain
        The serial chain.
    qdot : array_like, shape like q
        Joint velocities: rad/s (revolute), m/s (prismatic).

    Returns
    -------
    ndarray, shape (dof,) or (N, dof)
        q̇ as float64, C-contiguous, read-only.
    """
    try:
        rates = np.ascontiguousarray(check_configuration(qdot, chain.dof))
    except ConfigurationError as exc:
        raise ConfigurationError(f"qdot: {str(exc).removeprefix('q: ')}",
                                 location=("qdot",)) from None
    if rates.size and not _kernel.max_abs(rates) <= MAX_RATE:
        where = tuple(int(i) for i in np.argwhere(np.abs(rates) > MAX_RATE)[0])
        raise ConfigurationError(f"qdot: {float(rates[where]):g} at {list(where)} is beyond "
                                 f"{MAX_RATE:g} rad/s or m/s, where J-dot q-dot could overflow "
                                 "float64", location=("qdot", *where))
    if rates is qdot or not rates.flags.owndata:
        rates = rates.copy()
    return _read_only(rates)


_FLOAT64 = np.dtype(np.float64)


def link_transforms(chain: Chain, q: ArrayLike) -> Transform:
    """``iTj(q)`` of every link (updateDirectGeometry), shape ``(..., n, 4, 4)``.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.

    Returns
    -------
    ndarray, shape (..., n, 4, 4)
        ``iTj(q)`` of links 1..n, metres.
    """
    return _compute(chain, check_chain_configuration(chain, q), links=True)[2]


def base_transforms(chain: Chain, q: ArrayLike) -> Transform:
    """``bTk(q)`` of frames k = 0..n, shape ``(..., n + 1, 4, 4)``; index 0 is the identity.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.

    Returns
    -------
    ndarray, shape (..., n + 1, 4, 4)
        ``bTk`` of frames 0..n, metres.
    """
    return forward_kinematics(chain, q).base_transforms


def frame_poses(chain: Chain, q: ArrayLike, frames: Sequence[Frame]) -> Transform:
    """``bTk(q)`` of the given frames only, shape ``(..., len(frames), 4, 4)``: the chain is
    walked only up to the last of them.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.
    frames : sequence of str or int
        The frames, by name or index 0..n.

    Returns
    -------
    ndarray, shape (..., len(frames), 4, 4)
        ``bTk`` of each frame asked, metres.
    """
    q_arr = check_chain_configuration(chain, q)
    indices = [chain.frame_index(f) for f in frames]
    unique = tuple(dict.fromkeys(indices))
    poses = _compute(chain, q_arr, frames=unique)[0]
    if len(unique) != len(indices):  # repeated frames: computed once, copied
        poses = _read_only(poses[..., [unique.index(i) for i in indices], :, :])
    return poses


def transform_wrt_base(chain: Chain, q: ArrayLike, frame: Frame) -> Transform:
    """``bTk(q)`` of one frame (getTransformWrtBase), shape ``(..., 4, 4)``.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.
    frame : str or int
        A frame name or index 0..n.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``bTk``, metres.
    """
    return frame_poses(chain, q, [frame])[..., 0, :, :]


def transform(chain: Chain, q: ArrayLike, frame: Frame, *, wrt: Frame = 0) -> Transform:
    """``aTc(q)``: pose of ``frame`` (c) in frame ``wrt`` (a, default the base). ``5T3`` is
    ``transform(chain, q, "3", wrt="5")``. Only frames up to the later of the two are
    computed.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.
    frame : str or int
        A frame name or index 0..n.
    wrt : str or int
        The frame it is expressed in (default: the base).

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``aTc``, metres.
    """
    poses = frame_poses(chain, q, [wrt, frame])
    return invert_transform(poses[..., 0, :, :]) @ poses[..., 1, :, :]


def jacobian(
    chain: Chain,
    q: ArrayLike,
    frame: Frame | None = None,
    *,
    reference: Reference | str = Reference.BASE,
    rows: RowOrder | str = RowOrder.ANGULAR_FIRST,
    out: np.ndarray | None = None,
) -> Jacobian:
    """Geometric Jacobian of ``frame`` (updateJacobian), shape ``(..., 6, dof)``.

    See :meth:`Kinematics.jacobian`. The default is the last frame, projected on the base,
    angular rows first ``[wx wy wz vx vy vz]``. Only frames up to ``frame`` are computed, and
    no pose is stored. ``out``: an array ``(..., 6, dof)`` (float64 or float32, C-contiguous)
    to write into and return, in the default layout only.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.
    frame : str or int, optional
        A frame name or index 0..n (default: the last frame, the end-effector or the tool).
    reference : {'base', 'frame'}
        The axes the rows are expressed on: the base's (default) or the frame's own.
    rows : {'angular_first', 'linear_first'}
        Row order: ``wx wy wz vx vy vz`` (default) or linear first.
    out : ndarray, shape (..., 6, dof), optional
        Where to write it: float64 or float32, C-contiguous (default layout only).

    Returns
    -------
    ndarray, shape (..., 6, dof)
        Angular rows in rad/s and linear rows in m/s per unit q̇.
    """
    k = chain.n_links if frame is None else chain.frame_index(frame)
    default = reference == Reference.BASE and rows == RowOrder.ANGULAR_FIRST
    if default and out is None and _one_configuration(q, chain):
        J_one, top = _kernel.jacobian_one(chain, q, k)  # q checked in the same call
        if not top <= MAX_LENGTH:  # NaN, or a large value: the full check says which
            check_chain_configuration(chain, q)
        return _read_only(J_one)
    q_arr = check_chain_configuration(chain, q)
    if default:
        if out is not None:
            J = _kernel.forward(chain, q_arr, jacobian_of=k, out=(None, out))[1]
            assert J is not None
            return J
        return _read_only(_kernel.forward(chain, q_arr, jacobian_of=k)[1])
    if out is not None:
        raise ArgumentError("out: given for the default layout only (base axes, angular "
                            "rows first)", location=("out",))
    poses, J, _ = _compute(chain, q_arr, frames=(k,), jacobian_of=k)
    return express_jacobian(J, poses[..., 0, :, :], reference, rows)
