"""The serial chain model (the course's ``BuildTree``): immutable, validated once.

A chain has a base frame (index 0, named ``b`` by default) and frames ``1..n``, one per link.
Link ``j`` holds ``iTj_0``, the pose of frame ``j`` in frame ``j-1`` when every q is 0
(metres), and the type of joint ``j``, which moves frame ``j`` about or along its own z axis.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Iterable, Sequence
from dataclasses import astuple, dataclass, field, replace
from enum import StrEnum
from functools import cached_property

import numpy as np

from ._memo import memo as _memo
from ._types import ArrayLike, FloatArray, Transform
from .exceptions import (
    ArgumentError,
    EmptyChainError,
    FrameNameError,
    JointLimitsError,
    JointTypeError,
    UnknownFrameError,
    shown,
)
from .transforms import rotation_from_ypr, rotation_onto_z, transform_from
from .validation import check_transform, check_transforms

__all__ = ["END_EFFECTOR_ALIAS", "Chain", "JointLimits", "JointType", "Link"]

END_EFFECTOR_ALIAS = "e"
"""Extra name of the last frame, unless some frame is explicitly named ``e``."""


class JointType(StrEnum):
    """Joint type. The course codes are 0 (rotational) and 1 (prismatic)."""

    REVOLUTE = "revolute"
    PRISMATIC = "prismatic"
    FIXED = "fixed"

    @property
    def is_moving(self) -> bool:
        """True for joints that have a q value."""
        return self is not JointType.FIXED

    @property
    def course_code(self) -> int | None:
        """0 for revolute, 1 for prismatic, None for fixed (the course has no code for it)."""
        return {JointType.REVOLUTE: 0, JointType.PRISMATIC: 1}.get(self)

    @classmethod
    def parse(cls, value: object) -> JointType:
        """Read a joint type from a member, a name or a course code (0 or 1)."""
        if isinstance(value, JointType):
            return value
        if isinstance(value, str):
            key = value.strip().lower()
            found = _JOINT_NAMES.get(key)
            if found is not None:
                return found
        elif isinstance(value, int | np.integer) and not isinstance(value, bool) \
                and int(value) in (0, 1):
            return (cls.REVOLUTE, cls.PRISMATIC)[int(value)]
        raise JointTypeError(
            f"unknown joint type {shown(value)}; expected 'revolute' (0), 'prismatic' (1) or "
            "'fixed'"
        )


_JOINT_NAMES = {
    "revolute": JointType.REVOLUTE,
    "rotational": JointType.REVOLUTE,
    "prismatic": JointType.PRISMATIC,
    "fixed": JointType.FIXED,
}


@dataclass(frozen=True)
class JointLimits:
    """Limits of a joint as a robot description gives them (radians or metres, rad/s or m/s,
    N·m or N); None where not given. Inverse kinematics and the simulation keep q (and the
    simulation q̇) within them; the forward kinematics evaluates any q."""

    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    effort: float | None = None

    def given(self) -> dict[str, float]:
        """The limits that are given, by name (``{"lower": …, "upper": …}``)."""
        given = {"lower": self.lower, "upper": self.upper, "velocity": self.velocity,
                 "effort": self.effort}
        return {key: value for key, value in given.items() if value is not None}


@dataclass(frozen=True, eq=False)
class Link:
    """One link: ``transform`` is ``iTj_0`` (4x4, metres), ``joint`` the type of joint j."""

    transform: Transform
    joint: JointType = JointType.REVOLUTE
    name: str | None = None
    limits: JointLimits | None = None


def joint_links(placement: Transform, joint: JointType, axis: ArrayLike, *,
                anchor: ArrayLike = (0.0, 0.0, 0.0), joint_frame: str, child: str,
                limits: JointLimits | None = None) -> list[Link]:
    """A moving joint of a robot description as chain links. ``placement`` is the child's
    frame at q = 0 in the parent's; the joint turns about (slides along) the unit ``axis``
    through ``anchor``, both in the child's frame. One link when the axis is +z through the
    origin; else the joint's own frame ``joint_frame`` (z along the axis, at the anchor), then
    a fixed link back to the child's frame ``child``."""
    A = rotation_onto_z(axis)
    p = np.asarray(anchor, dtype=np.float64)
    if np.allclose(A, np.eye(3), atol=1e-12, rtol=0) and not np.any(p):
        return [Link(placement, joint, name=child, limits=limits)]
    return [Link(placement @ transform_from(A, p), joint, name=joint_frame, limits=limits),
            Link(transform_from(A.T, -A.T @ p), JointType.FIXED, name=child)]


def _check_name(name: object, where: str, link: int | None = None) -> str:
    if not isinstance(name, str) or not name.strip():
        raise FrameNameError(f"{where}: frame name must be a non-empty string, got "
                             f"{shown(name)}", link=link)
    return name


def _check_limits(limits: object, j: int) -> JointLimits:
    if not isinstance(limits, JointLimits):
        raise JointLimitsError(f"link {j}: limits must be JointLimits, got "
                               f"{type(limits).__name__}", link=j)
    values = astuple(limits)
    if not all(v is None or (isinstance(v, int | float) and not isinstance(v, bool)
                             and math.isfinite(v)) for v in values):
        raise JointLimitsError(f"link {j}: joint limits must be finite numbers, got "
                               f"{shown(limits)}", link=j)
    if limits.lower is not None and limits.upper is not None and limits.lower > limits.upper:
        raise JointLimitsError(f"link {j}: lower limit {limits.lower} is above upper limit "
                               f"{limits.upper}", link=j)
    return limits


@dataclass(frozen=True, eq=False)
class Chain:
    """An immutable serial chain, validated at construction.

    Parameters
    ----------
    links : sequence of Link
        Link ``j`` (1-based) relates frame ``j`` to frame ``j-1``.
    name : str, optional
        The robot's name.
    base_name : str
        Name of frame 0, ``"b"`` by default. Link frames default to ``"1"`` … ``"n"``;
        the last frame also answers to ``"e"`` unless a frame is named ``"e"``.
    """

    links: tuple[Link, ...]
    name: str | None = None
    base_name: str = "b"
    _zero: Transform = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        links = tuple(self.links)
        for j, link in enumerate(links, start=1):
            if not isinstance(link, Link):
                raise TypeError(f"link {j}: expected a Link, got {type(link).__name__}")
        self._settle([link.transform for link in links], [link.joint for link in links],
                     [link.name for link in links], [link.limits for link in links])

    def _settle(self, transforms: list[ArrayLike], joints: Sequence[object],
                names: Sequence[str | None], limits: Sequence[JointLimits | None]) -> None:
        """Check the links' parts (all transforms at once) and set the links from them."""
        if not transforms:
            raise EmptyChainError("a chain needs at least one link")
        stack = check_transforms(transforms)
        normalized = []
        for j, (transform, joint, name, bounds) in enumerate(
                zip(stack, joints, names, limits, strict=True), start=1):
            if type(joint) is not JointType:
                try:
                    joint = JointType.parse(joint)
                except JointTypeError as exc:
                    raise JointTypeError(f"link {j}: {exc}", link=j) from None
            if name is not None:
                _check_name(name, f"link {j}", link=j)
            if bounds is not None:
                if joint is JointType.FIXED:
                    raise JointLimitsError(f"link {j}: a fixed joint has no limits", link=j)
                _check_limits(bounds, j)
            link = object.__new__(Link)  # parts checked: no per-field __setattr__
            link.__dict__.update(transform=transform, joint=joint, name=name, limits=bounds)
            normalized.append(link)
        object.__setattr__(self, "links", tuple(normalized))
        object.__setattr__(self, "_zero", stack)
        if self.name is not None and not isinstance(self.name, str):
            raise FrameNameError(f"chain name must be a string, got {shown(self.name)}")
        _check_name(self.base_name, "base frame")
        if all(name is None for name in names) and not (
                self.base_name.isdigit() and str(int(self.base_name)) == self.base_name):
            return  # frames "1".."n" and a base name that is none of them: all distinct
        frames = self.frame_names
        if len(set(frames)) != len(frames):  # find the first repeated name, to say so
            seen: dict[str, int] = {}
            for index, frame in enumerate(frames):
                if frame in seen:
                    raise FrameNameError(
                        f"frame name {shown(frame)} is used by frame {seen[frame]} and frame "
                        f"{index}; names must be unique", link=index or None)
                seen[frame] = index

    @classmethod
    def from_transforms(
        cls,
        transforms: Iterable[ArrayLike],
        joint_types: Iterable[object],
        *,
        names: Sequence[str | None] | None = None,
        name: str | None = None,
        base_name: str = "b",
    ) -> Chain:
        """Build a chain the course's way: a list of ``iTj_0`` and a list of joint types.

        ``joint_types`` takes names or course codes, e.g. ``[0, 0, 0, 0, 0, 1, 0]``.
        """
        transforms = list(transforms)
        types = list(joint_types)
        if len(types) != len(transforms):
            raise JointTypeError(
                f"got {len(transforms)} transforms but {len(types)} joint types; they must match"
            )
        frame_names: Sequence[str | None] = names if names is not None else [None] * len(types)
        if len(frame_names) != len(types):
            raise FrameNameError(f"got {len(frame_names)} names for {len(types)} links")
        chain = object.__new__(cls)  # the parts are checked once, by _settle
        object.__setattr__(chain, "name", name)
        object.__setattr__(chain, "base_name", base_name)
        chain._settle(transforms, types, frame_names, [None] * len(types))
        return chain

    def renamed(self, name: str | None) -> Chain:
        """The same chain under another robot name."""
        return replace(self, name=name)

    def with_limits(self, lower: Sequence[float], upper: Sequence[float],
                    velocity: Sequence[float | None] | None = None) -> Chain:
        """The same chain with these joint limits (q order: rad or m, and rad/s or m/s)."""
        links = list(self.links)
        for col, j in enumerate(self.moving_links):
            speed = None if velocity is None else velocity[col]
            links[j - 1] = replace(links[j - 1], limits=JointLimits(
                lower=float(lower[col]), upper=float(upper[col]),
                velocity=None if speed is None else float(speed)))
        return replace(self, links=tuple(links))

    def with_tool(self, eTt: ArrayLike | None = None, *, ypr: ArrayLike | None = None,
                  origin: ArrayLike | None = None, name: str = "t") -> Chain:
        """The same chain with a tool frame rigidly attached to its last frame: see
        :func:`with_tool`."""
        return with_tool(self, eTt, ypr=ypr, origin=origin, name=name)

    def with_base(self, T_world_base: np.ndarray) -> Chain:
        """The same chain placed in the world: its base frame at ``T_world_base`` (4x4, the
        base's pose in the world frame). Frame 0 becomes the world frame, so every
        base-frame result (poses, Jacobians on the base axes, goals) is in world axes."""
        placed = check_transform(T_world_base)
        first = self.links[0]
        links = (replace(first, transform=placed @ first.transform), *self.links[1:])
        return replace(self, links=links)

    # --- sizes and names -------------------------------------------------------------

    @cached_property
    def n_links(self) -> int:
        """Number of links n; frames are 0 (base) to n."""
        return len(self.links)

    @cached_property
    def joint_types(self) -> tuple[JointType, ...]:
        """Joint type of each link, link 1 first."""
        return tuple(link.joint for link in self.links)

    @cached_property
    def moving_links(self) -> tuple[int, ...]:
        """1-based indices of the links whose joint moves (one per entry of q)."""
        return tuple(j for j, jt in enumerate(self.joint_types, start=1) if jt.is_moving)

    def limits_by_joint(self) -> dict[str, dict[str, float]]:
        """The given limits of every moving joint that has any, by joint (frame) name."""
        return {self.frame_names[j]: limits.given() for j in self.moving_links
                if (limits := self.links[j - 1].limits) is not None}

    @cached_property
    def moving_joint_types(self) -> tuple[JointType, ...]:
        """Type of each moving joint, in q order."""
        return tuple(self.joint_types[j - 1] for j in self.moving_links)

    @cached_property
    def revolute_mask(self) -> np.ndarray:
        """``(dof,)`` bool, read-only: which entries of q belong to revolute joints
        (radians); the others are prismatic (metres)."""
        mask = np.array([joint is JointType.REVOLUTE for joint in self.moving_joint_types],
                        dtype=bool)
        mask.setflags(write=False)
        return mask

    @cached_property
    def prismatic_columns(self) -> tuple[int, ...]:
        """Entries of q that belong to prismatic joints (metres); the others are radians."""
        return tuple(col for col, joint in enumerate(self.moving_joint_types)
                     if joint is JointType.PRISMATIC)

    @cached_property
    def dof(self) -> int:
        """Number of moving joints: the length of q."""
        return len(self.moving_links)

    @cached_property
    def frame_names(self) -> tuple[str, ...]:
        """Names of frames 0..n."""
        names = [self.base_name]
        names += [link.name if link.name is not None else str(j)
                  for j, link in enumerate(self.links, start=1)]
        return tuple(names)

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Name of each moving joint: the name of the frame it moves, in q order."""
        return tuple(self.frame_names[j] for j in self.moving_links)

    @cached_property
    def _frame_lookup(self) -> dict[str, int]:
        lookup = {name: i for i, name in enumerate(self.frame_names)}
        lookup.setdefault(END_EFFECTOR_ALIAS, self.n_links)
        return lookup

    @property
    def frame_aliases(self) -> tuple[str, ...]:
        """Every name a frame answers to (frame names plus the ``e`` alias where it applies)."""
        return tuple(self._frame_lookup)

    def frame_index(self, frame: str | int) -> int:
        """Index 0..n of a frame given by name or index; raises UnknownFrameError."""
        if isinstance(frame, str):
            index = self._frame_lookup.get(frame)
            if index is not None:
                return index
        elif not isinstance(frame, bool):
            try:
                index = operator.index(frame)
            except TypeError:
                index = -1
            if 0 <= index <= self.n_links:
                return index
        raise UnknownFrameError(frame, self.frame_aliases)

    @property
    def zero_transforms(self) -> Transform:
        """``iTj_0`` of every link, shape (n, 4, 4), read-only."""
        return self._zero

    memo = _memo
    """``chain.memo(key, build)``: data that algorithms precompute once per chain (the chain
    is immutable), kept in a cache beside the chain, keyed by its identity
    (:mod:`kinematics._memo`), not in it. The function itself, not a method that calls it:
    the kernel's plan is looked up on every call."""


def with_tool(chain: Chain, eTt: ArrayLike | None = None, *, ypr: ArrayLike | None = None,
              origin: ArrayLike | None = None, name: str = "t") -> Chain:
    """``chain`` with a tool frame rigidly attached to its last frame, given as ``eTt`` (4x4)
    or as a yaw-pitch-roll rotation ``Rz(ψ) Ry(θ) Rx(φ)`` (radians) and an origin (metres,
    in the end-effector's axes). The tool becomes the last frame: every function's default.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    eTt : array_like, shape (4, 4), optional
        The tool's pose in the last frame, metres.
    ypr : array_like, shape (3,), optional
        Yaw, pitch, roll of the tool, radians.
    origin : array_like, shape (3,), optional
        The tool's origin, metres, on the last frame's axes.
    name : str
        The tool frame's name.

    Returns
    -------
    Chain
        The chain with the tool as its last frame.
    """
    if eTt is None:
        angles = np.zeros(3) if ypr is None else np.asarray(ypr, dtype=np.float64)
        if angles.shape != (3,):
            raise ArgumentError(f"ypr: expected 3 angles, got shape {angles.shape}",
                                     location=("ypr",))
        eTt = transform_from(rotation_from_ypr(*angles),
                             np.zeros(3) if origin is None else origin)
    tool = Link(np.asarray(eTt, dtype=np.float64), JointType.FIXED, name=name)
    return replace(chain, links=(*chain.links, tool))


def joint_limits(chain: Chain) -> tuple[FloatArray, FloatArray]:
    """(lower, upper) of every joint, in q order, from the chain's limits (±inf where none).

    Parameters
    ----------
    chain : Chain
        The serial chain.

    Returns
    -------
    (ndarray, ndarray)
        lower and upper, shape (dof,) each, rad or m (±inf where none).
    """
    lower, upper = np.full(chain.dof, -np.inf), np.full(chain.dof, np.inf)
    for col, j in enumerate(chain.moving_links):
        limits = chain.links[j - 1].limits
        if limits is not None:
            lower[col] = -np.inf if limits.lower is None else limits.lower
            upper[col] = np.inf if limits.upper is None else limits.upper
    return lower, upper


def joint_velocity_limits(chain: Chain) -> FloatArray | None:
    """Every joint's velocity limit in q order (rad/s or m/s; inf where none), or None when
    the chain has none at all.

    Parameters
    ----------
    chain : Chain
        The serial chain.

    Returns
    -------
    ndarray, shape (dof,), or None
        rad/s or m/s (inf where none); None when the chain has none.
    """
    limits = [chain.links[j - 1].limits for j in chain.moving_links]
    speeds = [None if lim is None else lim.velocity for lim in limits]
    if all(v is None for v in speeds):
        return None
    return np.array([np.inf if v is None else v for v in speeds])


def finite_bounds(chain: Chain, lower: FloatArray, upper: FloatArray, *, angle: float,
                  travel: float) -> tuple[FloatArray, FloatArray]:
    """``lower`` and ``upper`` ``(dof,)`` with ``±angle`` (rad, revolute) and ``±travel`` (m,
    prismatic) where a joint has no limit: a box to sample q in. C-contiguous."""
    default = np.where(chain.revolute_mask, angle, travel)
    return (np.ascontiguousarray(np.where(np.isfinite(lower), lower, -default)),
            np.ascontiguousarray(np.where(np.isfinite(upper), upper, default)))


def position_bounds(chain: Chain, limits: ArrayLike | None = None
                    ) -> tuple[FloatArray, FloatArray]:
    """(lower, upper) ``(dof,)`` each: ``limits`` ``[lower, upper]`` checked for the chain, else
    the chain's own (:func:`joint_limits`)."""
    if limits is None:
        return joint_limits(chain)
    bounds = np.asarray(limits, dtype=np.float64)
    if bounds.shape != (2, chain.dof) or np.any(bounds[0] > bounds[1]):
        raise ArgumentError(f"limits: expected [lower, upper] with {chain.dof} values "
                                 "each, lower ≤ upper", location=("limits",))
    return bounds[0], bounds[1]
