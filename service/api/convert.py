"""Requests to library calls, library results to JSON: the only module that knows both sides."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import orjson

import kinematics as K
from service.api.errors import RequestError, at
from service.api.schemas import ChainQuery, ChainRequest, ChainSpec, PoseSpec
from service.settings import Settings


def _labels(chain: K.Chain) -> dict[str, Any]:
    """The chain's labels in every response (built once per chain: shared, never changed)."""
    labels: dict[str, Any] = {
        "frames": list(chain.frame_names), "joints": list(chain.joint_names),
        "joint_types": [joint.value for joint in chain.moving_joint_types]}
    limits = chain.limits_by_joint()
    if limits:
        labels["limits"] = limits
    return labels


@dataclass(frozen=True)
class Problem:
    """What a request asks about: the chain, q (checked) and a display name."""

    chain: K.Chain
    q: np.ndarray
    robot: str | None

    @property
    def batch(self) -> bool:
        return self.q.ndim == 2

    def info(self) -> dict[str, Any]:
        """The labels every response carries (and the joint limits, where there are any)."""
        return {"robot": self.robot, "batch": self.batch,
                "configurations": int(self.q.shape[0]) if self.batch else 1,
                **self.chain.memo("service labels", _labels)}


def pose_matrix(pose: list[list[float]] | PoseSpec, *loc: str | int) -> np.ndarray:
    """A pose given as a 4x4 transform or as {position, quaternion | ypr}, as a checked 4x4;
    errors at ``loc``."""
    if isinstance(pose, list):
        with at(*loc):
            return K.check_transform(pose)
    R = np.eye(3)
    if pose.quaternion is not None and pose.ypr is not None:
        raise RequestError(loc, "give quaternion or ypr, not both", "goal_orientation")
    if pose.quaternion is not None:
        try:
            R = K.rotation_from_quaternion(pose.quaternion)
        except K.KinematicsError as exc:
            raise RequestError((*loc, "quaternion"), str(exc), "quaternion_norm") from None
    elif pose.ypr is not None:
        R = K.rotation_from_ypr(*pose.ypr)
    with at(*loc, "position"):  # a position so far that results would overflow
        return K.check_transform(K.transform_from(R, pose.position))


def chain_from_spec(spec: ChainSpec, settings: Settings) -> K.Chain:
    """Build the library chain from any of the four forms, placed at its ``base_pose``;
    errors are located under ``body.chain`` at the field they come from
    (``body.chain.links.3.transform``, ``body.chain.dh.rows.2.a``, ``body.chain.tool``,
    ``body.chain.urdf``, ``body.chain.mjcf``, ``body.chain.base_pose``)."""
    chain = _chain_of_form(spec, settings)
    if spec.base_pose is None:
        return chain
    placed = pose_matrix(spec.base_pose, "body", "chain", "base_pose")
    with at("body", "chain", "base_pose"):
        return chain.with_base(placed)


def _chain_of_form(spec: ChainSpec, settings: Settings) -> K.Chain:
    with at("body", "chain"):
        if spec.urdf is not None or spec.mjcf is not None:
            read = K.chain_from_urdf if spec.urdf is not None else K.chain_from_mjcf
            chain = read(spec.urdf or spec.mjcf or "", base=spec.base, tip=spec.tip,
                         max_elements=64 * settings.max_links + 64,
                         max_links=settings.max_links)
            return chain if spec.name is None else chain.renamed(spec.name)
        if spec.dh is not None:
            rows = [row.model_dump() for row in spec.dh.rows]
            tool = None if spec.tool is None else np.array(spec.tool)
            return K.chain_from_dh(rows, spec.dh.convention, name=spec.name, tool=tool)
        assert spec.links is not None
        transforms = np.array([link.transform for link in spec.links])
        links = tuple(K.Link(transform=T, joint=K.JointType.parse(link.joint), name=link.name,
                             limits=None if link.limits is None
                             else K.JointLimits(**link.limits.model_dump()))
                      for T, link in zip(transforms, spec.links, strict=True))
        return K.Chain(links=links, name=spec.name, base_name=spec.base_name)


class CachedChain(NamedTuple):
    """A chain built from an inline definition, and that definition, validated."""

    spec: ChainSpec
    chain: K.Chain


class ChainCache:
    """Chains recently built from inline definitions, keyed by their canonical JSON (sorted
    keys), least recently used first out. A hit skips both the definition's validation (the
    same text validates the same way) and the chain's construction. Keys over
    :attr:`MAX_KEY_BYTES` are not kept, so the cache holds at most ``size`` × (64 KiB + one
    chain and its definition) of memory: about 20 MiB at the default size of 128 for
    256-link chains, far less for ordinary ones."""

    MAX_KEY_BYTES = 64 * 1024

    def __init__(self, size: int, record: Callable[[str], None] | None = None) -> None:
        self.size = size
        self._entries: OrderedDict[bytes, CachedChain] = OrderedDict()
        self._record = record or (lambda result: None)

    def __len__(self) -> int:
        return len(self._entries)

    def _usable(self, key: bytes | None) -> bool:
        return key is not None and self.size > 0 and len(key) <= self.MAX_KEY_BYTES

    def find(self, key: bytes | None) -> CachedChain | None:
        """The entry for ``key`` (counted as a hit or a miss), or None."""
        if key is None or not self._usable(key):
            return None
        entry = self._entries.get(key)
        self._record("miss" if entry is None else "hit")
        if entry is not None:
            self._entries.move_to_end(key)
        return entry

    def peek(self, key: bytes | None) -> CachedChain | None:
        """The entry for ``key``, if kept (not counted)."""
        return None if key is None else self._entries.get(key)

    def keep(self, key: bytes | None, spec: ChainSpec, chain: K.Chain) -> None:
        """Remember ``chain``, built from ``spec``, under ``key`` (the oldest goes first)."""
        if key is None or not self._usable(key):
            return
        self._entries[key] = CachedChain(spec, chain)
        if len(self._entries) > self.size:
            self._entries.popitem(last=False)


def chain_key(raw_chain: object) -> bytes | None:
    """The canonical content of a chain as the request gave it (None if it cannot be told)."""
    try:
        return orjson.dumps(raw_chain, option=orjson.OPT_SORT_KEYS)
    except TypeError:
        return None


def _too_many_links(count: int, settings: Settings) -> RequestError:
    return RequestError(("body", "chain"), f"a chain may have at most {settings.max_links} "
                        f"links, got {count} (setting KINEMATICS_MAX_LINKS)", "too_many_links")


def resolve_chain(request: ChainRequest | ChainQuery, settings: Settings,
                  cache: ChainCache | None = None, key: bytes | None = None
                  ) -> tuple[K.Chain, str | None, np.ndarray | None]:
    """The request's chain (inline, through ``cache``, or built-in), its display name and
    its default q (built-in robots only)."""
    if request.chain is None:
        with at("body", "robot"):
            robot = K.get_robot(request.robot)
        return robot.chain, robot.name, robot.q
    spec = request.chain
    kept = None if cache is None else cache.peek(key)
    if kept is not None and kept.spec is spec:  # the request was validated with it
        return kept.chain, kept.chain.name, None
    chain = chain_from_spec(spec, settings)
    if chain.n_links > settings.max_links:  # a DH row or a URDF joint may add links
        raise _too_many_links(chain.n_links, settings)
    if cache is not None:
        cache.keep(key, spec, chain)
    return chain, chain.name, None


def problem_from(request: ChainRequest, settings: Settings, cache: ChainCache | None = None,
                 key: bytes | None = None) -> Problem:
    """Resolve the chain (inline or built-in) and check q against it."""
    chain, name, default_q = resolve_chain(request, settings, cache, key)
    q: Any = request.q if request.q is not None else default_q
    with at("body", "q"):
        q_arr = K.check_chain_configuration(chain, q)
        if request.degrees and request.q is not None:  # a robot's default q is in radians
            q_arr = K.radians(chain, q_arr)
    return Problem(chain=chain, q=q_arr, robot=name)


def joint_rates(problem: Problem, qdot: Any, degrees: bool) -> np.ndarray:
    """qdot checked against the chain and shaped like q (rad/s and m/s)."""
    try:
        rates = K.check_chain_configuration(problem.chain, qdot)
        if degrees:
            rates = K.radians(problem.chain, rates)
    except K.KinematicsError as exc:  # its message speaks of q: this is qdot
        message = str(exc).removeprefix("q: ")
        raise RequestError(("body", "qdot"), f"qdot: {message}", exc.code) from exc
    if rates.shape != problem.q.shape:
        raise RequestError(("body", "qdot"), f"qdot has shape {list(rates.shape)}, q has "
                           f"{list(problem.q.shape)}: give one rate per joint for each "
                           "configuration", "qdot_shape")
    return rates


def frame_name(chain: K.Chain, frame: str | int | None, *loc: str | int) -> str:
    """Canonical name of a frame reference (None: the last frame); errors located at ``loc``."""
    with at(*loc):
        index = chain.n_links if frame is None else chain.frame_index(frame)
    return chain.frame_names[index]



