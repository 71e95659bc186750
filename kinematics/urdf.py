"""Serial chains from URDF robot descriptions, and chains written back as URDF.

Reading picks the chain from a base link (default: the root) to a tip link (default: the only
leaf). Joints: revolute, continuous, prismatic and fixed, with ``<origin xyz rpy>`` and any
``<axis>``; limits are kept on the links. A joint whose axis is not +z becomes two links: the
joint's own frame ``<joint>_axis`` (z along the axis, so that it turns about its own z) and a
fixed rotation to the child link's frame. Floating, planar and mimic joints are refused.

The XML is parsed by :mod:`.xml_safe`: DTDs refused outright, the size bounded.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from ._types import Transform
from .chain import Chain, JointLimits, JointType, Link, joint_links
from .exceptions import ChainError, UnsupportedJointError, URDFError, listed, shown
from .transforms import rotation_from_ypr, transform_from, ypr_from_rotation
from .xml_safe import MAX_DEPTH, parse_xml, xml_floats
from .xml_safe import line_of as _line_of

__all__ = [
    "MAX_URDF_BYTES",
    "MAX_URDF_ELEMENTS",
    "URDFError",
    "UnsupportedJointError",
    "chain_from_urdf",
    "chain_to_urdf",
]

MAX_URDF_BYTES = 8 * 1024 * 1024
"""Largest URDF document read, in bytes (UTF-8)."""
MAX_URDF_ELEMENTS = 200_000
"""Most XML elements a URDF document may have."""

_JOINT_TYPES = {
    "revolute": JointType.REVOLUTE,
    "continuous": JointType.REVOLUTE,
    "prismatic": JointType.PRISMATIC,
    "fixed": JointType.FIXED,
}


def _parse_xml(text: str | bytes, max_bytes: int, max_elements: int,
               max_depth: int) -> ET.Element:
    return parse_xml(text, root="robot", what="URDF", error=URDFError, max_bytes=max_bytes,
                     max_elements=max_elements, max_depth=max_depth)


def _floats(element: ET.Element | None, attribute: str, default: str, where: str) -> np.ndarray:
    text = default if element is None else element.get(attribute, default)
    line = None if element is None else _line_of(element)
    try:
        values = np.array(xml_floats(text))
    except ValueError:
        raise URDFError(f"{where}: {attribute}={shown(text)} is not a list of decimal numbers",
                        line=line) from None
    if values.shape != (3,) or not np.isfinite(values).all() or np.abs(values).max() > 1e150:
        raise URDFError(f"{where}: {attribute}={shown(text)} must be three finite numbers",
                        line=line)
    return values


def _optional_float(element: ET.Element | None, attribute: str, where: str) -> float | None:
    if element is None or element.get(attribute) is None:
        return None
    text = element.get(attribute, "")
    try:
        values = xml_floats(text)
    except ValueError:
        values = []
    value = values[0] if len(values) == 1 else math.nan
    if not np.isfinite(value):
        raise URDFError(f"{where}: {attribute}={shown(text)} must be a finite number",
                        line=_line_of(element))
    return value


class _Joint:
    def __init__(self, element: ET.Element) -> None:
        self.name = element.get("name") or "?"
        self.line = line = _line_of(element)
        where = f"joint {shown(self.name)}"
        self.kind = element.get("type") or ""
        if self.kind in ("floating", "planar"):
            raise UnsupportedJointError(
                f"{where}: {self.kind} joints have more than one degree of freedom and are not "
                "supported; use revolute, continuous, prismatic or fixed joints", line=line)
        if self.kind not in _JOINT_TYPES:
            raise URDFError(f"{where}: unknown joint type {shown(self.kind)}; expected one of "
                            f"{', '.join(_JOINT_TYPES)}", line=line)
        if element.find("mimic") is not None:
            raise UnsupportedJointError(
                f"{where}: mimic joints are not supported (a mimic joint is not an independent "
                "coordinate of q); replace it by a joint of its own", line=line)
        parent, child = element.find("parent"), element.find("child")
        if parent is None or child is None or not parent.get("link") or not child.get("link"):
            raise URDFError(f"{where}: needs <parent link=...> and <child link=...>", line=line)
        self.parent, self.child = parent.get("link", ""), child.get("link", "")
        origin = element.find("origin")
        xyz = _floats(origin, "xyz", "0 0 0", where)
        rpy = _floats(origin, "rpy", "0 0 0", where)
        self.origin = transform_from(rotation_from_ypr(rpy[2], rpy[1], rpy[0]), xyz)
        axis = _floats(element.find("axis"), "xyz", "1 0 0", where)
        norm = float(np.linalg.norm(axis))
        if _JOINT_TYPES[self.kind].is_moving and norm < 1e-12:
            raise URDFError(f"{where}: the axis must not be zero", line=line)
        self.axis = axis / norm if norm > 0 else np.array([0.0, 0.0, 1.0])
        limit = element.find("limit")
        self.limits = None
        if self.kind in ("revolute", "prismatic", "continuous") and limit is not None:
            self.limits = JointLimits(
                lower=None if self.kind == "continuous" else _optional_float(limit, "lower", where),
                upper=None if self.kind == "continuous" else _optional_float(limit, "upper", where),
                velocity=_optional_float(limit, "velocity", where),
                effort=_optional_float(limit, "effort", where),
            )
            lower, upper = self.limits.lower, self.limits.upper
            if lower is not None and upper is not None and lower > upper:
                raise URDFError(f"{where}: lower limit {lower} is above upper limit {upper}",
                                line=_line_of(limit))

    def links(self) -> list[Link]:
        joint = _JOINT_TYPES[self.kind]
        if not joint.is_moving:
            return [Link(self.origin, joint, name=self.child)]
        return joint_links(self.origin, joint, self.axis, joint_frame=f"{self.name}_axis",
                           child=self.child, limits=self.limits)


def chain_from_urdf(
    text: str | bytes,
    *,
    base: str | None = None,
    tip: str | None = None,
    max_bytes: int = MAX_URDF_BYTES,
    max_elements: int = MAX_URDF_ELEMENTS,
    max_links: int | None = None,
    max_depth: int = MAX_DEPTH,
) -> Chain:
    """The serial chain of a URDF from link ``base`` (default: the root) to ``tip`` (default:
    the only leaf below the base). Raises :class:`URDFError` with a message that says what is
    wrong, and on which line (and lists the choices where a link is unknown or the tip
    ambiguous). The document may have at most ``max_bytes`` bytes and ``max_elements``
    elements, and the chain ``max_links`` links (counted before any is built).

    Parameters
    ----------
    text : str or bytes
        The URDF document (XML).
    base : str, optional
        The first body or link of the chain (default: the root).
    tip : str, optional
        The last body or link (default: the only leaf below ``base``).
    max_bytes : int
        Largest document accepted, bytes.
    max_elements : int
        Most elements accepted.
    max_links : int, optional
        Most links the chain may have.
    max_depth : int
        Deepest nesting of elements accepted (the root is at depth 1).

    Returns
    -------
    Chain
        The chain from link ``base`` to link ``tip``.
    """
    robot = _parse_xml(text, max_bytes, max_elements, max_depth)
    link_elements = robot.findall("link")
    links = [link.get("name", "") for link in link_elements]
    if not links:
        raise URDFError("the URDF has no <link>", line=_line_of(robot))
    first_line: dict[str, int | None] = {}
    for element, name in zip(link_elements, links, strict=True):
        if name in first_line:
            raise URDFError(f"link name {shown(name)} is defined twice (first on line "
                            f"{first_line[name]})", line=_line_of(element))
        first_line[name] = _line_of(element)
    link_set = set(links)
    joints = [_Joint(element) for element in robot.findall("joint")]
    parent_joint: dict[str, _Joint] = {}
    children: dict[str, list[str]] = {name: [] for name in links}
    for joint in joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in link_set:
                raise URDFError(f"joint {shown(joint.name)}: {role} link {shown(link)} is not "
                                "defined", line=joint.line)
        if joint.child in parent_joint:
            raise URDFError(f"link {shown(joint.child)} is the child of joints "
                            f"{shown(parent_joint[joint.child].name)} and {shown(joint.name)}",
                            line=joint.line)
        parent_joint[joint.child] = joint
        children[joint.parent].append(joint.child)
    roots = [name for name in links if name not in parent_joint]
    reached, stack = set(), list(roots)
    while stack:  # every link has at most one parent, so this walks a forest
        name = stack.pop()
        reached.add(name)
        stack.extend(children[name])
    if len(reached) < len(links):
        looped = [name for name in links if name not in reached]
        raise URDFError(f"the joints form a cycle through links {listed(looped)}")
    if base is None:
        if len(roots) != 1:
            raise URDFError(f"several root links ({listed(roots)}); choose the base")
        base = roots[0]
    elif base not in link_set:
        raise URDFError(f"unknown base link {shown(base)}; links are: {listed(links)}")
    if tip is None:
        leaves, stack = [], [base]
        while stack:
            name = stack.pop()
            stack.extend(children[name])
            if not children[name]:
                leaves.append(name)
        if len(leaves) != 1:
            raise URDFError(f"link {shown(base)} has several leaves below it "
                            f"({listed(leaves)}); choose the tip")
        tip = leaves[0]
    elif tip not in link_set:
        raise URDFError(f"unknown tip link {shown(tip)}; links are: {listed(links)}")
    path: list[_Joint] = []
    name = tip
    while name != base:
        step = parent_joint.get(name)
        if step is None:
            raise URDFError(f"link {shown(tip)} is not below link {shown(base)}")
        path.append(step)
        name = step.parent
    if not path:
        raise URDFError(f"the chain from {shown(base)} to {shown(tip)} has no joint")
    if max_links is not None and len(path) > max_links:
        raise URDFError(f"the chain from {shown(base)} to {shown(tip)} has {len(path)} joints; "
                        f"the limit is {max_links} links")
    chain_links = [link for joint in reversed(path) for link in joint.links()]
    try:
        return Chain(links=tuple(chain_links), name=robot.get("name"), base_name=base)
    except ChainError as exc:  # a problem of the document, wherever the chain found it
        exc.location = ("urdf",)
        raise


def _numbers(values: np.ndarray) -> str:
    return " ".join(repr(float(v)) for v in values)


def chain_to_urdf(chain: Chain, *, robot_name: str | None = None) -> str:
    """The chain as URDF: one link per frame, one joint per link (axis z). Revolute joints
    without limits are written as ``continuous``.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    robot_name : str, optional
        The robot's name (default: the chain's).

    Returns
    -------
    str
        The URDF document.
    """
    robot = ET.Element("robot", name=robot_name or chain.name or "chain")
    for name in chain.frame_names:
        ET.SubElement(robot, "link", name=name)
    names = chain.frame_names
    for j, link in enumerate(chain.links, start=1):
        kind = {JointType.REVOLUTE: "revolute" if link.limits else "continuous",
                JointType.PRISMATIC: "prismatic", JointType.FIXED: "fixed"}[link.joint]
        joint = ET.SubElement(robot, "joint", name=f"joint_{names[j]}", type=kind)
        ET.SubElement(joint, "parent", link=names[j - 1])
        ET.SubElement(joint, "child", link=names[j])
        T: Transform = link.transform
        yaw, pitch, roll = ypr_from_rotation(T[:3, :3])
        ET.SubElement(joint, "origin", xyz=_numbers(T[:3, 3]),
                      rpy=_numbers(np.array([roll, pitch, yaw])))
        if link.joint.is_moving:
            ET.SubElement(joint, "axis", xyz="0 0 1")
        if kind in ("revolute", "prismatic"):
            limits = link.limits or JointLimits()
            attributes = {"effort": repr(limits.effort or 0.0),
                          "velocity": repr(limits.velocity or 0.0)}
            if limits.lower is not None:
                attributes["lower"] = repr(limits.lower)
            if limits.upper is not None:
                attributes["upper"] = repr(limits.upper)
            ET.SubElement(joint, "limit", attributes)
    ET.indent(robot)
    return ET.tostring(robot, encoding="unicode") + "\n"
