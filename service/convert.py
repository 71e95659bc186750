"""Requests to library calls, library results to JSON: the only module that knows both sides."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

import kinematics as K

from .errors import RequestError, at
from .schemas import ChainRequest, ChainSpec, JacobianOptions
from .settings import Settings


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
        info: dict[str, Any] = {
            "robot": self.robot,
            "batch": self.batch,
            "configurations": int(self.q.shape[0]) if self.batch else 1,
            "frames": list(self.chain.frame_names),
            "joints": list(self.chain.joint_names),
        }
        limits = {self.chain.frame_names[j]: {k: v for k, v in asdict(link.limits).items()
                                              if v is not None}
                  for j, link in enumerate(self.chain.links, start=1) if link.limits}
        if limits:
            info["limits"] = limits
        return info


def chain_from_spec(spec: ChainSpec) -> K.Chain:
    """Build the library chain from any of the three forms; errors are located under
    ``body.chain`` (``body.chain.urdf`` / ``body.chain.dh`` for those forms)."""
    if spec.urdf is not None:
        with at("body", "chain", "urdf"):
            return K.chain_from_urdf(spec.urdf, base=spec.base, tip=spec.tip)
    if spec.dh is not None:
        with at("body", "chain", "dh"):
            rows = [row.model_dump() for row in spec.dh.rows]
            tool = None if spec.tool is None else np.array(spec.tool)
            return K.chain_from_dh(rows, spec.dh.convention, name=spec.name, tool=tool)
    assert spec.links is not None
    with at("body", "chain"):
        links = tuple(K.Link(transform=np.array(link.transform),
                             joint=K.JointType.parse(link.joint), name=link.name,
                             limits=None if link.limits is None
                             else K.JointLimits(**link.limits.model_dump()))
                      for link in spec.links)
        return K.Chain(links=links, name=spec.name, base_name=spec.base_name)


def _too_many_links(count: int, settings: Settings) -> RequestError:
    return RequestError(("body", "chain"), f"a chain may have at most {settings.max_links} "
                        f"links, got {count} (setting KINEMATICS_MAX_LINKS)", "too_many_links")


def problem_from(request: ChainRequest, settings: Settings) -> Problem:
    """Resolve the chain (inline or built-in), apply the limits and check q."""
    if request.chain is not None:
        spec = request.chain
        declared = (len(spec.links) if spec.links is not None else
                    len(spec.dh.rows) if spec.dh is not None else 0)
        if declared > settings.max_links:
            raise _too_many_links(declared, settings)
        chain = chain_from_spec(spec)
        if chain.n_links > settings.max_links:  # a DH row or a URDF joint may add links
            raise _too_many_links(chain.n_links, settings)
        name, default_q = chain.name, None
    else:
        assert request.robot is not None
        with at("body", "robot"):
            robot = K.get_robot(request.robot)
        chain, name, default_q = robot.chain, robot.name, robot.q
    q: Any = request.q if request.q is not None else default_q
    is_batch = isinstance(q, list) and bool(q) and isinstance(q[0], list)
    if is_batch and len(q) > settings.max_configurations:
        raise RequestError(("body", "q"),
                           f"at most {settings.max_configurations} configurations per request,"
                           f" got {len(q)} (setting KINEMATICS_MAX_CONFIGURATIONS)",
                           "too_many_configurations")
    with at("body", "q"):
        q_arr = K.check_chain_configuration(chain, q)
    return Problem(chain=chain, q=q_arr, robot=name)


def frame_name(chain: K.Chain, frame: str | int | None, *loc: str | int) -> str:
    """Canonical name of a frame reference (None: the last frame); errors located at ``loc``."""
    with at(*loc):
        index = chain.n_links if frame is None else chain.frame_index(frame)
    return chain.frame_names[index]


def jacobian_result(
    kin: K.Kinematics, options: JacobianOptions, *, include_pose: bool = False
) -> dict[str, Any]:
    """The Jacobian block of a response (frame already checked)."""
    frame = frame_name(kin.chain, options.frame)
    result: dict[str, Any] = {
        "frame": frame,
        "reference": options.reference.value,
        "rows": list(K.row_labels(options.rows)),
        "columns": list(kin.chain.joint_names),
        "matrix": kin.jacobian(frame, reference=options.reference, rows=options.rows),
    }
    if include_pose:
        result["pose"] = np.ascontiguousarray(kin.pose(frame))
    return result

