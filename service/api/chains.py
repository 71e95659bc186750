"""The chain of a request: its size before it is built, then the chain itself, through the
one cache of chains built from inline definitions (this module owns it)."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import orjson

import kinematics as K
from service.api.chain_texts import ChainTexts
from service.api.convert import pose_matrix
from service.api.errors import RequestError, at, located
from service.api.schemas import BUILD_TREE_JOINTS, ChainSpec, PoseSpec
from service.settings import Settings


class ChainSize(NamedTuple):
    """What a request's cost needs of its chain, known before the chain is built: links and
    moving joints (upper bounds for URDF and MJCF, whose chain is one path of a tree)."""

    n_links: int
    dof: int


class Resolved(NamedTuple):
    """A request's chain, built: the chain, its display name, its default q (built-in
    robots only) and the settings it was built under."""

    chain: K.Chain
    robot: str | None
    default_q: np.ndarray | None
    settings: Settings


class CachedChain(NamedTuple):
    """A chain built from an inline definition (as a request's :class:`Resolved`), and that
    definition, validated."""

    spec: ChainSpec
    resolved: Resolved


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

    def keep(self, key: bytes | None, spec: ChainSpec, resolved: Resolved) -> None:
        """Remember ``resolved``, built from ``spec``, under ``key`` (the oldest goes
        first)."""
        if key is None or not self._usable(key):
            return
        self._entries[key] = CachedChain(spec, resolved)
        if len(self._entries) > self.size:
            self._entries.popitem(last=False)


def chain_key(raw_chain: object) -> bytes | None:
    """The canonical content of a chain as the request gave it (None if it cannot be told)."""
    try:
        return orjson.dumps(raw_chain, option=orjson.OPT_SORT_KEYS)
    except TypeError:
        return None


class ChainResolver:
    """Every request's way to its chain, in one process: the size of the chain before it is
    built (:meth:`size`), the validated definition of a chain seen before (:meth:`known`),
    and the chain (:meth:`resolve`), built once per definition while the cache keeps it."""

    def __init__(self, settings: Settings, cache: ChainCache) -> None:
        self.settings, self.cache = settings, cache
        self.texts = ChainTexts(cache.size, ChainCache.MAX_KEY_BYTES)
        self._robots: dict[str, Resolved] = {}  # the built-in robots asked for (a few)

    def known(self, key: bytes | None, body: bytes) -> ChainSpec | None:
        """The validated definition whose canonical text is ``key``, if kept (counted); a hit
        also remembers how ``body`` wrote the chain, so that the next body written so is found
        by its text (:meth:`known_text`)."""
        kept = self.cache.find(key)
        if kept is None or key is None:
            return None
        self.texts.learn(body, key)
        return kept.spec

    def known_text(self, body: bytes) -> tuple[bytes, ChainSpec, bytes] | None:
        """For a body whose top-level chain is written as one seen before (and still kept):
        the chain's canonical key, its validated definition, and the body without it
        (:mod:`service.api.chain_texts`)."""
        found = self.texts.find(body)
        if found is None:
            return None
        key, rest = found
        kept = self.cache.find(key)
        return None if kept is None else (key, kept.spec, rest)

    def at_hand(self, request: Any, key: bytes | None) -> Resolved | None:
        """The request's chain when it needs no building: a built-in robot's, or one that the
        cache keeps; None for a chain still to be built."""
        if request.chain is None:
            found = self._robots.get(request.robot) or self._robot(request.robot)
            if request.base_pose is None:
                return found
            return found._replace(chain=_placed(found.chain, request.base_pose, "body"))
        kept = self.cache.peek(key)
        return None if kept is None else kept.resolved

    def _robot(self, name: str) -> Resolved:
        """The built-in robot ``name``, kept once found (the names are few and fixed)."""
        try:
            robot = K.get_robot(name)
        except K.KinematicsError as exc:
            raise located(exc, ("body", "robot")) from exc
        found = self._robots[name] = Resolved(robot.chain, robot.name, robot.q, self.settings)
        return found

    def size(self, request: Any, found: Resolved | None) -> ChainSize:
        """The chain's size from a request with ``chain`` or ``robot``, without building the
        chain (``found``: the chain :meth:`at_hand`, if it is)."""
        if found is not None:
            return ChainSize(found.chain.n_links, found.chain.dof)
        spec = request.chain
        if spec.links is not None:
            moving = sum(1 for link in spec.links if K.JointType.parse(link.joint).is_moving)
            return ChainSize(len(spec.links), moving)
        if spec.iTj_0 is not None:
            return ChainSize(len(spec.iTj_0), sum(1 for code in spec.jointType or () if code != 2))
        if spec.dh is not None:
            rows = len(spec.dh.row_specs)
            return ChainSize(rows + (spec.tool is not None), rows)
        text = (spec.urdf or spec.mjcf or "").encode()
        joints = min(text.count(b"<joint"), self.settings.max_links)  # a path's at most
        return ChainSize(joints + 1, joints)

    def resolve(self, request: Any, key: bytes | None) -> Resolved:
        """The request's chain (inline, through the cache, or built-in), its display name and
        its default q."""
        found = self.at_hand(request, key)  # the same canonical text: the same chain
        if found is not None:
            return found
        chain = chain_from_spec(request.chain, self.settings)
        if chain.n_links > self.settings.max_links:  # a DH row or a URDF joint may add links
            raise RequestError(("body", "chain"), f"a chain may have at most "
                               f"{self.settings.max_links} links, got {chain.n_links} "
                               "(setting KINEMATICS_MAX_LINKS)", "too_many_links")
        resolved = Resolved(chain, chain.name, None, self.settings)
        self.cache.keep(key, request.chain, resolved)
        return resolved


def chain_from_spec(spec: ChainSpec, settings: Settings) -> K.Chain:
    """Build the library chain from any of the five forms, placed at its ``base_pose``;
    errors are located under ``body.chain`` at the field they come from
    (``body.chain.links.3.transform``, ``body.chain.iTj_0.3``, ``body.chain.dh.rows.2.a``,
    ``body.chain.tool``, ``body.chain.urdf``, ``body.chain.mjcf``, ``body.chain.base_pose``)."""
    chain = _chain_of_form(spec, settings)
    return chain if spec.base_pose is None else _placed(chain, spec.base_pose, "body", "chain")


def _placed(chain: K.Chain, pose: list[list[float]] | PoseSpec, *loc: str) -> K.Chain:
    """``chain`` with its base at ``pose`` in the world; errors at ``(*loc, "base_pose")``."""
    placed = pose_matrix(pose, *loc, "base_pose")
    with at(*loc, "base_pose"):
        return chain.with_base(placed)


def _chain_of_form(spec: ChainSpec, settings: Settings) -> K.Chain:
    with at("body", "chain"):
        if spec.urdf is not None or spec.mjcf is not None:
            read = K.chain_from_urdf if spec.urdf is not None else K.chain_from_mjcf
            chain = read(spec.urdf or spec.mjcf or "", base=spec.base, tip=spec.tip,
                         max_elements=64 * settings.max_links + 64,
                         max_depth=settings.max_links + 32, max_links=settings.max_links)
            return chain if spec.name is None else chain.renamed(spec.name)
        if spec.dh is not None:
            rows = [row.model_dump() for row in spec.dh.row_specs]
            tool = None if spec.tool is None else np.array(spec.tool)
            return K.chain_from_dh(rows, spec.dh.convention, name=spec.name, tool=tool)
        if spec.iTj_0 is not None:
            return _build_tree(spec)
        assert spec.links is not None
        transforms = np.array([link.transform for link in spec.links])
        links = tuple(K.Link(transform=T, joint=K.JointType.parse(link.joint), name=link.name,
                             limits=None if link.limits is None
                             else K.JointLimits(**link.limits.model_dump()))
                      for T, link in zip(transforms, spec.links, strict=True))
        return K.Chain(links=links, name=spec.name, base_name=spec.base_name)


def _build_tree(spec: ChainSpec) -> K.Chain:
    """The chain of the BuildTree form (``iTj_0``, ``jointType``), as its course form would
    give it; a link's error is located at ``iTj_0.i`` (its matrix) or ``base_name``."""
    assert spec.iTj_0 is not None and spec.jointType is not None
    try:
        return K.Chain.from_transforms(
            np.array(spec.iTj_0), [BUILD_TREE_JOINTS[code] for code in spec.jointType],
            name=spec.name, base_name=spec.base_name)
    except K.KinematicsError as exc:  # located in the course form: links.i.transform, .name
        field = exc.location[-1:]
        where = (("iTj_0", *exc.location[1:-1]) if field == ("transform",)
                 else ("base_name",) if field == ("name",) else ("iTj_0",))
        raise RequestError(("body", "chain", *where), str(exc), exc.code) from exc
