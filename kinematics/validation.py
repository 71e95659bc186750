"""Checks done once, at the public boundary. Each returns a float64 copy or raises."""

from __future__ import annotations

import numpy as np

from ._compiled import compiled
from ._types import ArrayLike, FloatArray, Transform
from .exceptions import (
    BottomRowError,
    ImproperRotationError,
    JointCountError,
    KinematicsError,
    NonFiniteConfigurationError,
    NonFiniteTransformError,
    TransformShapeError,
    TranslationRangeError,
)

__all__ = ["MAX_LENGTH", "ROTATION_TOLERANCE", "check_configuration", "check_transform",
           "check_transforms"]

ROTATION_TOLERANCE = 1e-6
"""How far ``R Rᵀ`` may be from ``I`` (max abs entry) and ``det R`` from +1."""

PRINTED_ROTATION_TOLERANCE = 1e-3
"""How far a pose copied from a printout may be from a rotation: the Frobenius norm of the
difference between its rotation block and the nearest rotation (dimensionless, as the
entries are). Entries printed at 4 decimals (MATLAB's ``format short``) are each within
5e-5 of the true rotation's, so the nearest rotation is within √9 · 5e-5 = 1.5e-4 of them;
1e-3 admits any rotation so printed, and refuses a block that is no rotation."""

MAX_LENGTH = 1e150
"""Bound on a chain's summed translations and on prismatic displacements, metres: below it no
pose or Jacobian entry can overflow float64 (|p| ≤ Σ|r_j| + Σ|q_j|), so results stay finite."""

MAX_RATE = 1e50
"""Bound on joint rates q̇, rad/s and m/s: with translations and displacements within
MAX_LENGTH, no twist ``J q̇`` (≤ n·2R·|q̇|) nor drift ``J̇ q̇`` (≤ 6n²R|q̇|², R the reach
≤ (n + 1)·MAX_LENGTH) can overflow float64, even for 4,096 joints (≤ 4e261)."""

_BOTTOM_ROW = np.array([0.0, 0.0, 0.0, 1.0])


def check_transform(T: ArrayLike, *, link: int | None = None) -> Transform:
    """Return ``T`` as a float64 4x4 copy after checking that it is a rigid transform.

    A rigid transform has finite entries, last row ``[0 0 0 1]`` and a proper rotation
    block (``R Rᵀ = I`` and ``det R = +1`` to :data:`ROTATION_TOLERANCE`). ``link`` only
    names the link in error messages.

    Parameters
    ----------
    T : array_like, shape (4, 4)
        The transform (metres).
    link : int, optional
        The link it belongs to, named in errors.

    Returns
    -------
    ndarray, shape (4, 4)
        A float64 copy, its last row exactly [0 0 0 1].
    """
    where = f"link {link}" if link is not None else "transform"
    try:
        M = np.array(T, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TransformShapeError(f"{where}: not a numeric 4x4 matrix ({exc})", link=link) from exc
    if M.shape != (4, 4):
        raise TransformShapeError(f"{where}: expected shape (4, 4), got {M.shape}", link=link)
    if not np.isfinite(M).all():
        raise NonFiniteTransformError(f"{where}: holds NaN or infinity", link=link)
    if np.abs(M[3] - _BOTTOM_ROW).max() > ROTATION_TOLERANCE:
        raise BottomRowError(
            f"{where}: last row must be [0, 0, 0, 1], got {M[3].tolist()}", link=link
        )
    R = M[:3, :3]
    error = np.abs(R @ R.T - np.eye(3)).max()
    if error > ROTATION_TOLERANCE:
        raise ImproperRotationError(
            f"{where}: rotation block is not orthonormal (max |R Rᵀ - I| = {error:.3g},"
            f" tolerance {ROTATION_TOLERANCE:g})",
            link=link,
        )
    det = np.linalg.det(R)
    if abs(det - 1.0) > ROTATION_TOLERANCE:
        raise ImproperRotationError(
            f"{where}: rotation block has determinant {det:.6g}, expected +1"
            " (a reflection is not a rigid motion)",
            link=link,
        )
    length = float(np.abs(M[:3, 3]).sum())  # ≥ the Euclidean length, and cannot overflow
    if length > MAX_LENGTH:
        raise TranslationRangeError(
            f"{where}: translation of {length:.3g} m is beyond {MAX_LENGTH:g} m, where results "
            "would overflow float64", link=link)
    M[3] = _BOTTOM_ROW
    return M


def nearest_rotation(R: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The rotation nearest each 3x3 matrix ``R`` (in the Frobenius norm) and how far it is:
    the polar factor of R, ``U diag(1, 1, det(U Vᵀ)) Vᵀ`` from its SVD ``U Σ Vᵀ`` (det +1
    even where R's determinant is negative), and ``‖R − nearest‖_F``.

    Parameters
    ----------
    R : array_like, shape (3, 3) or (N, 3, 3)
        Matrices near a rotation (dimensionless).

    Returns
    -------
    tuple of ndarray, shape (3, 3) or (N, 3, 3), and ndarray, shape () or (N,)
        The nearest rotations, and the Frobenius norm of each change (dimensionless).
    """
    M = np.asarray(R, dtype=np.float64)
    U, _, Vt = np.linalg.svd(M)
    U[..., :, 2] *= np.sign(np.linalg.det(U @ Vt))[..., None]  # a reflection's: det +1
    nearest = U @ Vt
    return nearest, np.linalg.norm(M - nearest, axis=(-2, -1))


def check_printed_transform(T: ArrayLike) -> tuple[Transform, float]:
    """A pose copied from a printout, as a rigid transform: :func:`check_transform`'s checks,
    but a rotation block within :data:`PRINTED_ROTATION_TOLERANCE` of a rotation (the
    rounding of printed decimals) is replaced by that nearest rotation
    (:func:`nearest_rotation`). Beyond the tolerance, or with a determinant that is not
    positive, raises :class:`ImproperRotationError`.

    Parameters
    ----------
    T : array_like, shape (4, 4)
        The pose as printed (metres).

    Returns
    -------
    tuple of ndarray, shape (4, 4), and float
        The rigid transform, and how far its rotation block moved (Frobenius norm,
        dimensionless; 0.0 when it was a rotation to :data:`ROTATION_TOLERANCE` and was
        taken as it is).
    """
    try:
        return check_transform(T), 0.0
    except ImproperRotationError:
        M = np.array(T, dtype=np.float64)  # shape, finiteness and last row passed
    R, change = nearest_rotation(M[:3, :3])
    moved, reflection = float(change), np.linalg.det(M[:3, :3]) <= 0
    if moved > PRINTED_ROTATION_TOLERANCE or reflection:
        raise ImproperRotationError(
            f"transform: rotation block is {moved:.3g} from the nearest rotation (Frobenius "
            f"norm of the difference), beyond the {PRINTED_ROTATION_TOLERANCE:g} that printed "
            "decimals explain (4 decimals: at most 1.5e-4)"
            + ("; its determinant is not positive: not a rotation" if reflection else ""))
    M[:3, :3] = R
    return check_transform(M), moved


def check_printed_transforms(transforms: ArrayLike) -> tuple[Transform, FloatArray]:
    """:func:`check_printed_transform` of a batch at once, vectorised (100,000 goals in a
    fraction of a second): raises its error for the first transform at fault, located at
    that transform's index.

    Parameters
    ----------
    transforms : array_like, shape (N, 4, 4)
        The poses as printed (metres).

    Returns
    -------
    tuple of ndarray, shape (N, 4, 4), and ndarray, shape (N,)
        The rigid transforms, and how far each rotation block moved (Frobenius norm,
        dimensionless; 0.0 for those taken as they are).
    """
    given = np.array(transforms, dtype=np.float64)
    if given.ndim != 3 or given.shape[1:] != (4, 4):
        raise TransformShapeError(f"transforms: expected shape (N, 4, 4), got {given.shape}")
    stack, moved = given.copy(), np.zeros(len(given))
    R = stack[:, :3, :3]
    with np.errstate(invalid="ignore", over="ignore"):  # NaN and overflow: refused below
        det = np.linalg.det(R)
        rotation = (np.abs(R @ R.transpose(0, 2, 1) - np.eye(3)).max(axis=(1, 2))
                    <= ROTATION_TOLERANCE) & (np.abs(det - 1.0) <= ROTATION_TOLERANCE)
    fixable = ~rotation & np.isfinite(R).all(axis=(1, 2))
    if fixable.any():
        R[fixable], moved[fixable] = nearest_rotation(R[fixable])
    with np.errstate(invalid="ignore"):
        suspect = (~np.isfinite(given).all(axis=(1, 2))
                   | ~(np.abs(given[:, 3] - _BOTTOM_ROW).max(axis=1) <= ROTATION_TOLERANCE)
                   | (moved > PRINTED_ROTATION_TOLERANCE) | (fixable & ~(det > 0))
                   | ~(np.abs(given[:, :3, 3]).sum(axis=1) <= MAX_LENGTH))
    for i in np.flatnonzero(suspect):  # each judged alone: the first raises, named by index
        try:
            stack[i], moved[i] = check_printed_transform(given[i])
        except KinematicsError as exc:
            raise exc.at(int(i)) from None
    stack[:, 3] = _BOTTOM_ROW
    return stack, moved


def check_transforms(transforms: list[ArrayLike]) -> Transform:
    """The zero-configuration transforms of a chain checked at once: float64 ``(n, 4, 4)``,
    read-only. Raises what :func:`check_transform` raises, for the first bad link (1-based),
    and :class:`TranslationRangeError` when the translations add up beyond MAX_LENGTH.

    Parameters
    ----------
    transforms : list of array_like, each (4, 4)
        ``iTj_0`` of links 1..n (metres).

    Returns
    -------
    ndarray, shape (n, 4, 4)
        The transforms, float64 and read-only.
    """
    try:
        stack = np.array(transforms, dtype=np.float64)
    except (TypeError, ValueError):
        stack = None
    if stack is None or stack.shape != (len(transforms), 4, 4):
        for j, T in enumerate(transforms, start=1):  # raises for the link at fault
            check_transform(T, link=j)
        raise TransformShapeError("transforms: expected a list of 4x4 matrices")
    bad, reach = _check_stack(stack, ROTATION_TOLERANCE, MAX_LENGTH)
    if bad >= 0:
        check_transform(stack[bad], link=bad + 1)
    if reach > MAX_LENGTH:
        raise TranslationRangeError(f"the links' translations add up to {reach:.3g} m, beyond "
                                    f"{MAX_LENGTH:g} m, where results would overflow float64")
    stack.setflags(write=False)
    return stack


@compiled()
def _check_stack(stack: Transform, tolerance: float,
                 max_length: float) -> tuple[int, float]:  # pragma: no cover (compiled)
    """The index of the first transform that :func:`check_transform` would refuse (-1 if
    none) and the sum of the translations' absolute values; the last rows, within the
    tolerance of [0 0 0 1], are set to it exactly."""
    reach = 0.0
    for j in range(stack.shape[0]):
        T = stack[j]
        length = 0.0
        for r in range(4):
            for c in range(4):
                if not np.isfinite(T[r, c]):
                    return j, reach
        if abs(T[3, 0]) > tolerance or abs(T[3, 1]) > tolerance or abs(T[3, 2]) > tolerance \
                or abs(T[3, 3] - 1.0) > tolerance:
            return j, reach
        for r in range(3):
            length += abs(T[r, 3])
            for c in range(3):
                dot = T[r, 0] * T[c, 0] + T[r, 1] * T[c, 1] + T[r, 2] * T[c, 2]
                if abs(dot - (1.0 if r == c else 0.0)) > tolerance:
                    return j, reach
        det = (T[0, 0] * (T[1, 1] * T[2, 2] - T[1, 2] * T[2, 1])
               - T[0, 1] * (T[1, 0] * T[2, 2] - T[1, 2] * T[2, 0])
               + T[0, 2] * (T[1, 0] * T[2, 1] - T[1, 1] * T[2, 0]))
        if abs(det - 1.0) > tolerance or length > max_length:
            return j, reach
        reach += length
        T[3, 0] = T[3, 1] = T[3, 2] = 0.0
        T[3, 3] = 1.0
    return -1, reach


def check_configuration(q: ArrayLike, dof: int) -> FloatArray:
    """Return q as float64, shape ``(dof,)`` or ``(N, dof)``; radians and metres (for a
    known chain, :func:`kinematics.check_chain_configuration` also bounds displacements).

    Raises :class:`JointCountError` for any other shape and
    :class:`NonFiniteConfigurationError` for NaN or infinity.

    Parameters
    ----------
    q : array_like, shape (dof,) or (N, dof)
        Joint values: radians (revolute), metres (prismatic); a batch has its configuration axis
        first.
    dof : int
        The number of joint values a configuration has.

    Returns
    -------
    ndarray, shape (dof,) or (N, dof)
        q as float64.
    """
    try:
        arr = np.asarray(q, dtype=np.float64)
    except OverflowError as exc:  # an integer beyond float64: it would be infinite
        raise NonFiniteConfigurationError(f"q: a value beyond float64's range ({exc})") from exc
    except (TypeError, ValueError) as exc:
        raise JointCountError(
            f"q: expected {dof} joint values, or a list of such configurations ({exc})",
            expected=dof,
            got=(),
        ) from exc
    if arr.ndim not in (1, 2) or arr.shape[-1] != dof or (arr.ndim == 2 and arr.shape[0] == 0):
        raise JointCountError(
            f"q: expected shape ({dof},) or (N, {dof}) for a chain with {dof} moving joints,"
            f" got shape {arr.shape}",
            expected=dof,
            got=arr.shape,
        )
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0].tolist()
        raise NonFiniteConfigurationError(f"q: NaN or infinity at index {bad}")
    return arr
