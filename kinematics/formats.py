"""Chain formats: the course-form dictionary (the JSON the service and the report read).

Course form: ``{"name": str | None, "base_name": "b", "links": [{"transform": 4x4 nested list,
"joint": "revolute" | "prismatic" | "fixed" | 0 | 1, "name": str (optional)}, ...]}``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from .chain import Chain, JointLimits, Link
from .exceptions import ChainError, JointLimitsError, shown

__all__ = ["chain_from_dict", "chain_to_dict"]


def chain_to_dict(chain: Chain) -> dict[str, Any]:
    """The chain in course form, JSON-ready (plain lists and strings).

    Parameters
    ----------
    chain : Chain
        The serial chain.

    Returns
    -------
    dict
        The course form, JSON-ready.
    """
    links = []
    for link in chain.links:
        entry: dict[str, Any] = {"transform": link.transform.tolist(), "joint": link.joint.value}
        if link.name is not None:
            entry["name"] = link.name
        if link.limits is not None:
            entry["limits"] = link.limits.given()
        links.append(entry)
    return {"name": chain.name, "base_name": chain.base_name, "links": links}


_LIMIT_KEYS = frozenset(field.name for field in fields(JointLimits))


def _limits(data: object, j: int) -> JointLimits | None:
    """Joint limits from ``{"lower", "upper", "velocity", "effort"}`` (any may be absent)."""
    if data is None:
        return None
    if not isinstance(data, Mapping) or not set(data) <= _LIMIT_KEYS:
        raise JointLimitsError(f"link {j}: limits must be an object with keys among "
                               f"{', '.join(sorted(_LIMIT_KEYS))}, got {shown(data)}", link=j)
    return JointLimits(**data)


def chain_from_dict(data: Mapping[str, Any]) -> Chain:
    """Build a chain from its course form; raises a :class:`ChainError` subclass.

    Parameters
    ----------
    data : mapping
        The course form: ``links`` of ``transform`` (4x4, metres) and ``joint``, optional names
        and limits.

    Returns
    -------
    Chain
        The validated chain.
    """
    if not isinstance(data, Mapping):
        raise ChainError(f"a chain must be an object with 'links', got {type(data).__name__}")
    links_data = data.get("links")
    if not isinstance(links_data, list):
        raise ChainError("a chain needs 'links': a list of {transform, joint, name}")
    links = []
    for j, item in enumerate(links_data, start=1):
        if not isinstance(item, Mapping) or "transform" not in item:
            raise ChainError(f"link {j}: expected an object with a 'transform'")
        links.append(Link(transform=item["transform"], joint=item.get("joint", "revolute"),
                          name=item.get("name"), limits=_limits(item.get("limits"), j)))
    return Chain(links=tuple(links), name=data.get("name"), base_name=data.get("base_name", "b"))
