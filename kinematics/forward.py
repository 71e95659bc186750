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

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import _soa, _stacked
from ._types import ArrayLike, FloatArray, Jacobian, Transform
from .chain import Chain
from .conventions import Reference, RowOrder, express_jacobian
from .exceptions import ConfigurationError
from .transforms import invert_transform
from .validation import MAX_LENGTH, check_configuration

__all__ = [
    "SOA_THRESHOLD",
    "Kinematics",
    "base_transforms",
    "check_chain_configuration",
    "forward_kinematics",
    "jacobian",
    "link_transforms",
    "transform",
    "transform_wrt_base",
]

SOA_THRESHOLD = 64
"""Batches of at least this many configurations take the structure-of-arrays path (the
measured crossover with the stacked path for a 7-link arm: both take about 130 us at 64)."""

Frame = str | int


@dataclass(frozen=True, eq=False)
class Kinematics:
    """Poses of every frame of ``chain`` at ``q``, and the Jacobians asked of them.

    Build it with :func:`forward_kinematics`. ``base_transforms[..., k, :, :]`` is ``bTk``;
    index 0 is the base (identity).
    """

    chain: Chain
    q: FloatArray
    base_transforms: Transform
    _jacobians: dict[int, Jacobian]
    _links: Transform | None = None

    @property
    def is_batch(self) -> bool:
        """True when q was a batch ``(N, dof)``."""
        return self.q.ndim == 2

    @cached_property
    def link_transforms(self) -> Transform:
        """``iTj(q)`` of every link j = 1..n, shape ``(..., n, 4, 4)``."""
        if self._links is not None:
            return self._links
        return _stacked.link_transforms(self.chain, self.q)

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
            J = _stacked.jacobian_from_poses(self.chain, self.base_transforms, k)
            J.setflags(write=False)  # cached and handed out as is: read-only
            self._jacobians[k] = J
        if reference == Reference.BASE and rows == RowOrder.ANGULAR_FIRST:
            return J
        return express_jacobian(J, self.base_transforms[..., k, :, :], reference, rows)


def forward_kinematics(
    chain: Chain, q: ArrayLike, *, jacobian_of: Frame | None = None
) -> Kinematics:
    """Poses of every frame at q in one pass, plus the Jacobian of ``jacobian_of`` if given.

    Asking for the Jacobian here, rather than later from the result, lets large batches
    compute it in the same pass as the poses.
    """
    q_arr = check_chain_configuration(chain, q)
    frame = None if jacobian_of is None else chain.frame_index(jacobian_of)
    jacobians: dict[int, Jacobian] = {}
    links = None
    if q_arr.ndim == 2 and q_arr.shape[0] >= SOA_THRESHOLD:
        poses, J = _soa.forward(chain, q_arr, jacobian_frame=frame)
        assert poses is not None
        if J is not None and frame is not None:
            J.setflags(write=False)
            jacobians[frame] = J
    else:
        poses, links = _stacked.base_transforms(chain, q_arr)
    return Kinematics(chain=chain, q=q_arr, base_transforms=poses, _jacobians=jacobians,
                      _links=links)


def check_chain_configuration(chain: Chain, q: ArrayLike) -> FloatArray:
    """q checked for ``chain``: shape ``(dof,)`` or ``(N, dof)``, finite, and prismatic
    displacements within :data:`~kinematics.validation.MAX_LENGTH` (beyond it the results
    would overflow float64). Returns float64."""
    q_arr = check_configuration(q, chain.dof)
    if q_arr.size and np.abs(q_arr).max() <= MAX_LENGTH:  # the common case, in two calls
        return q_arr
    columns = list(chain.prismatic_columns)
    if columns and np.abs(q_arr[..., columns]).max() > MAX_LENGTH:
        raise ConfigurationError(f"q: a prismatic displacement is beyond {MAX_LENGTH:g} m, "
                                 "where results would overflow float64")
    return q_arr


def link_transforms(chain: Chain, q: ArrayLike) -> Transform:
    """``iTj(q)`` of every link (updateDirectGeometry), shape ``(..., n, 4, 4)``."""
    return _stacked.link_transforms(chain, check_chain_configuration(chain, q))


def base_transforms(chain: Chain, q: ArrayLike) -> Transform:
    """``bTk(q)`` of frames k = 0..n, shape ``(..., n + 1, 4, 4)``; index 0 is the identity."""
    return forward_kinematics(chain, q).base_transforms


def transform_wrt_base(chain: Chain, q: ArrayLike, frame: Frame) -> Transform:
    """``bTk(q)`` of one frame (getTransformWrtBase), shape ``(..., 4, 4)``."""
    return forward_kinematics(chain, q).pose(frame)


def transform(chain: Chain, q: ArrayLike, frame: Frame, *, wrt: Frame = 0) -> Transform:
    """``aTc(q)``: pose of ``frame`` (c) in frame ``wrt`` (a, default the base). ``5T3`` is
    ``transform(chain, q, "3", wrt="5")``."""
    return forward_kinematics(chain, q).transform(frame, wrt)


def jacobian(
    chain: Chain,
    q: ArrayLike,
    frame: Frame | None = None,
    *,
    reference: Reference | str = Reference.BASE,
    rows: RowOrder | str = RowOrder.ANGULAR_FIRST,
) -> Jacobian:
    """Geometric Jacobian of ``frame`` (updateJacobian), shape ``(..., 6, dof)``.

    See :meth:`Kinematics.jacobian`. The default is the last frame, projected on the base,
    angular rows first ``[wx wy wz vx vy vz]``.
    """
    target = chain.n_links if frame is None else chain.frame_index(frame)
    return forward_kinematics(chain, q, jacobian_of=target).jacobian(
        target, reference=reference, rows=rows
    )

