"""Serial chains from MJCF (MuJoCo's XML), and chains written back as MJCF.

Reading picks the path of bodies from ``base`` (default: the world body, frame ``world``) to
``tip`` (default: the only leaf). Frames are named after bodies. A body's pose in its parent
is ``pos`` and one of ``quat`` (w x y z), ``euler`` (in ``<compiler eulerseq>``, default
``xyz``; lower case rotates with the frame, upper case about the fixed axes), ``axisangle``,
``xyaxes`` or ``zaxis``; angles in ``<compiler angle>`` units (MJCF's default is degree).
A body holds at most one ``hinge`` or ``slide`` joint, with its ``pos`` and ``axis`` (default
``0 0 1``) in the body's frame, and ``range`` as its limits when ``limited`` (or, by default,
``<compiler autolimits>``) says so; ``<default>`` classes (with ``class`` and ``childclass``)
set joint attributes as MuJoCo does. A body without a joint is a fixed link. A joint whose axis
is not +z or whose ``pos`` is not the body's origin gets a frame of its own, ``<joint>`` (z
along the axis, at ``pos``), followed by a fixed link to the body's frame.

Refused, each with a named error: ``ball`` and ``free`` joints, several joints in one body,
a joint ``ref`` other than 0, ``<include>``, ``<frame>``, ``<replicate>`` and ``<attach>``,
DTDs and entities, and documents over the size bound.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from ._types import Rotation
from .chain import Chain, JointLimits, JointType, Link, joint_links
from .exceptions import ChainError, MJCFError, UnsupportedJointError, listed, shown
from .transforms import (
    rotation_from_quaternion,
    rotation_from_rotation_vector,
    rotation_onto_z,
    rotation_x,
    rotation_y,
    rotation_z,
    transform_from,
)
from .xml_safe import MAX_DEPTH, line_of, parse_xml, xml_floats

__all__ = ["MAX_MJCF_BYTES", "MAX_MJCF_ELEMENTS", "MJCFError", "chain_from_mjcf",
           "chain_to_mjcf"]

MAX_MJCF_BYTES = 8 * 1024 * 1024
"""Largest MJCF document read, in bytes (UTF-8)."""
MAX_MJCF_ELEMENTS = 200_000
"""Most XML elements an MJCF document may have."""
WORLD = "world"
"""The name of the world body's frame (the default base)."""
_JOINTS = {"hinge": JointType.REVOLUTE, "slide": JointType.PRISMATIC}
_AXES = {"x": rotation_x, "y": rotation_y, "z": rotation_z}


def _unsupported(message: str, *, line: int | None) -> UnsupportedJointError:
    return UnsupportedJointError(message, line=line, location=("mjcf",))


class _Compiler:
    """``<compiler>``: angle units, Euler sequence, autolimits."""

    def __init__(self, root: ET.Element) -> None:
        element = root.find("compiler")
        get = (lambda name, default: default) if element is None else element.get
        self.degrees = get("angle", "degree") == "degree"
        if get("angle", "degree") not in ("degree", "radian"):
            raise MJCFError(f"<compiler angle={shown(get('angle', ''))}>: expected degree or "
                            "radian", line=line_of(element) if element is not None else None)
        self.eulerseq = get("eulerseq", "xyz")
        if len(self.eulerseq) != 3 or any(c not in "xyzXYZ" for c in self.eulerseq):
            raise MJCFError(f"<compiler eulerseq={shown(self.eulerseq)}>: expected three of "
                            "x, y, z (lower case: rotating axes; upper case: fixed axes)")
        self.autolimits = get("autolimits", "true") == "true"

    def angle(self, value: float) -> float:
        return math.radians(value) if self.degrees else value


def _numbers(element: ET.Element, attribute: str, count: int, where: str) -> np.ndarray | None:
    text = element.get(attribute)
    if text is None:
        return None
    try:
        values = np.array(xml_floats(text))
    except ValueError:  # not a decimal number, as '1_0' or '١' (which float() reads)
        values = np.array([math.nan])
    if values.shape != (count,) or not np.isfinite(values).all() or \
            np.abs(values).max(initial=0.0) > 1e150:
        numbers = "one finite number" if count == 1 else f"{count} finite numbers"
        raise MJCFError(f"{where}: {attribute}={shown(text)} must be {numbers}, in ASCII "
                        "decimals", line=line_of(element))
    return values


def _unit(vector: np.ndarray, element: ET.Element, attribute: str, where: str) -> np.ndarray:
    norm = float(np.linalg.norm(vector))
    if norm < 1e-12:
        raise MJCFError(f"{where}: {attribute} must not be zero", line=line_of(element))
    unit: np.ndarray = vector / norm
    return unit


def _orientation(body: ET.Element, compiler: _Compiler, where: str) -> Rotation:
    """The body's rotation in its parent from whichever of the five forms it gives."""
    given = [a for a in ("quat", "euler", "axisangle", "xyaxes", "zaxis") if a in body.attrib]
    if len(given) > 1:
        raise MJCFError(f"{where}: give one orientation, not {' and '.join(given)}",
                        line=line_of(body))
    if not given:
        return np.eye(3)
    form = given[0]
    if form == "quat":
        quat = _numbers(body, "quat", 4, where)
        assert quat is not None
        return rotation_from_quaternion(_unit(quat, body, "quat", where))
    if form == "axisangle":
        values = _numbers(body, "axisangle", 4, where)
        assert values is not None
        axis = _unit(values[:3], body, "axisangle", where)
        return rotation_about(axis, compiler.angle(float(values[3])))
    if form == "euler":
        angles = _numbers(body, "euler", 3, where)
        assert angles is not None
        R = np.eye(3)
        for letter, value in zip(compiler.eulerseq, angles, strict=True):
            step = _AXES[letter.lower()](compiler.angle(float(value)))
            R = R @ step if letter.islower() else step @ R  # rotating vs fixed axes
        return R
    if form == "xyaxes":
        values = _numbers(body, "xyaxes", 6, where)
        assert values is not None
        x = _unit(values[:3], body, "xyaxes", where)
        y = values[3:] - (values[3:] @ x) * x  # made orthogonal to x, as MuJoCo does
        y = _unit(y, body, "xyaxes", where)
        return np.column_stack([x, y, np.cross(x, y)])
    zaxis = _numbers(body, "zaxis", 3, where)
    assert zaxis is not None
    return rotation_onto_z(_unit(zaxis, body, "zaxis", where))


def rotation_about(axis: np.ndarray, angle: float) -> Rotation:
    """Rotation by ``angle`` radians about the unit vector ``axis`` (Rodrigues)."""
    return rotation_from_rotation_vector(np.asarray(axis, dtype=np.float64) * angle)


class _Defaults:
    """``<default>`` classes: each class's joint attributes, its parent's included."""

    def __init__(self, root: ET.Element) -> None:
        self.joint: dict[str, dict[str, str]] = {"main": {}}
        empty: dict[str, str] = {}
        stack = [(top, empty, top.get("class", "main")) for top in root.findall("default")]
        stack.reverse()
        while stack:  # depth first, in document order, without recursion (any nesting)
            element, inherited, name = stack.pop()
            joint = element.find("joint")
            attributes = {**inherited, **({} if joint is None else {
                k: v for k, v in joint.attrib.items() if k != "_line"})}
            self.joint[name] = attributes
            nested = []
            for child in element.findall("default"):
                child_name = child.get("class")
                if not child_name:
                    raise MJCFError("a nested <default> needs a class name",
                                    line=line_of(child))
                nested.append((child, attributes, child_name))
            stack.extend(reversed(nested))

    def of(self, name: str, element: ET.Element) -> dict[str, str]:
        if name not in self.joint:
            raise MJCFError(f"unknown default class {shown(name)}; classes are: "
                            f"{listed(list(self.joint))}", line=line_of(element))
        return self.joint[name]


class _Body:
    """One body of the path: its pose in its parent and its joint, if any."""

    def __init__(self, element: ET.Element, compiler: _Compiler, defaults: _Defaults,
                 childclass: str) -> None:
        self.name = element.get("name") or ""
        self.line = line_of(element)
        where = f"body {shown(self.name)}"
        position = _numbers(element, "pos", 3, where)
        self.pose = transform_from(_orientation(element, compiler, where),
                                   np.zeros(3) if position is None else position)
        joints = [*element.findall("joint"), *element.findall("freejoint")]
        if len(joints) > 1:
            raise _unsupported(
                f"{where}: {len(joints)} joints in one body; a serial chain has one degree of "
                "freedom per body (split it into bodies of one joint each)", line=self.line)
        self.joint: _Joint | None = None
        if joints:
            self.joint = _Joint(joints[0], compiler, defaults, childclass, self.name)


class _Joint:
    def __init__(self, element: ET.Element, compiler: _Compiler, defaults: _Defaults,
                 childclass: str, body: str) -> None:
        self.line = line_of(element)
        if element.tag == "freejoint":
            raise _unsupported(f"body {shown(body)}: a free joint has six degrees of "
                                        "freedom; a serial chain's joints have one",
                                        line=self.line)
        attributes = {**defaults.of(element.get("class", childclass), element),
                      **{k: v for k, v in element.attrib.items() if k != "_line"}}
        resolved = ET.Element("joint", attributes)
        resolved.set("_line", str(self.line))
        self.name = attributes.get("name") or f"{body}_joint"
        where = f"joint {shown(self.name)}"
        kind = attributes.get("type", "hinge")
        if kind in ("ball", "free"):
            raise _unsupported(f"{where}: {kind} joints have more than one degree of "
                                        "freedom; use hinge or slide joints", line=self.line)
        if kind not in _JOINTS:
            raise MJCFError(f"{where}: unknown joint type {shown(kind)}; expected hinge or "
                            "slide", line=self.line)
        self.type = _JOINTS[kind]
        ref = _numbers(resolved, "ref", 1, where) if attributes.get("ref") else None
        if ref is not None and ref[0] != 0.0:
            raise MJCFError(f"{where}: ref={shown(attributes['ref'])}: a joint whose reference "
                            "position is not 0 is not read (q = 0 must be the pose the document "
                            "draws); move the offset into the body's pose", line=self.line)
        position = _numbers(resolved, "pos", 3, where)
        self.position = np.zeros(3) if position is None else position
        axis = _numbers(resolved, "axis", 3, where)
        self.axis = _unit(np.array([0.0, 0.0, 1.0]) if axis is None else axis, resolved, "axis",
                          where)
        self.limits = self._limits(resolved, compiler, where)

    def _limits(self, element: ET.Element, compiler: _Compiler, where: str
                ) -> JointLimits | None:
        values = _numbers(element, "range", 2, where)
        limited = element.get("limited", "auto")
        if limited not in ("true", "false", "auto"):
            raise MJCFError(f"{where}: limited={shown(limited)}: expected true, false or auto",
                            line=self.line)
        on = limited == "true" or (limited == "auto" and compiler.autolimits
                                   and values is not None)
        if not on:
            return None
        if values is None:
            raise MJCFError(f"{where}: limited, but no range", line=self.line)
        lower, upper = (float(v) for v in values)
        if self.type is JointType.REVOLUTE:
            lower, upper = compiler.angle(lower), compiler.angle(upper)
        if lower > upper:
            raise MJCFError(f"{where}: range {lower} to {upper}: the lower bound is above the "
                            "upper", line=self.line)
        return JointLimits(lower=lower, upper=upper)


def _links(body: _Body) -> list[Link]:
    """The body's links: one, or the joint's own frame and a fixed link to the body's."""
    joint = body.joint
    if joint is None:
        return [Link(body.pose, JointType.FIXED, name=body.name)]
    return joint_links(body.pose, joint.type, joint.axis, anchor=joint.position,
                       joint_frame=joint.name, child=body.name, limits=joint.limits)


def chain_from_mjcf(
    text: str | bytes,
    *,
    base: str | None = None,
    tip: str | None = None,
    max_bytes: int = MAX_MJCF_BYTES,
    max_elements: int = MAX_MJCF_ELEMENTS,
    max_links: int | None = None,
    max_depth: int = MAX_DEPTH,
) -> Chain:
    """The serial chain of an MJCF model from body ``base`` (default: the world body) to body
    ``tip`` (default: the only leaf below the base). Raises :class:`MJCFError` (or
    :class:`UnsupportedJointError`) naming what is wrong and its line, and listing the choices
    where a body is unknown or the tip ambiguous.

    Parameters
    ----------
    text : str or bytes
        The MJCF model (XML).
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
        The chain from body ``base`` to body ``tip``.
    """
    root = parse_xml(text, root="mujoco", what="MJCF", error=MJCFError, max_bytes=max_bytes,
                     max_elements=max_elements, max_depth=max_depth)
    for include in root.iter("include"):
        raise MJCFError("<include> is not read: paste the model as one document",
                        line=line_of(include))
    for tag in ("frame", "replicate", "attach"):
        for element in root.iter(tag):
            raise MJCFError(f"<{tag}> is not read: write its bodies out as nested <body> "
                            "elements", line=line_of(element))
    world = root.find("worldbody")
    if world is None:
        raise MJCFError("the model has no <worldbody>", line=line_of(root))
    compiler, defaults = _Compiler(root), _Defaults(root)
    parent: dict[int, ET.Element] = {}
    childclass: dict[int, str] = {id(world): "main"}
    named: dict[str, ET.Element] = {WORLD: world}
    stack = [world]
    while stack:
        element = stack.pop()
        for child in element.findall("body"):
            name = child.get("name")
            if not name:
                raise MJCFError("every body of the chain needs a name (frames are named after "
                                "bodies)", line=line_of(child))
            if name in named:
                raise MJCFError(f"body name {shown(name)} is used twice", line=line_of(child))
            named[name] = child
            parent[id(child)] = element
            childclass[id(child)] = child.get("childclass", childclass[id(element)])
            stack.append(child)
    bodies = list(named)
    base = WORLD if base is None else base
    if base not in named:
        raise MJCFError(f"unknown base body {shown(base)}; bodies are: {listed(bodies)}")
    if tip is None:
        leaves = [name for name, element in named.items() if not element.findall("body")
                  and _below(element, named[base], parent)]
        if len(leaves) != 1:
            raise MJCFError(f"body {shown(base)} has several leaves below it "
                            f"({listed(leaves)}); choose the tip")
        tip = leaves[0]
    elif tip not in named:
        raise MJCFError(f"unknown tip body {shown(tip)}; bodies are: {listed(bodies)}")
    path: list[ET.Element] = []
    element = named[tip]
    while element is not named[base]:
        if id(element) not in parent:
            raise MJCFError(f"body {shown(tip)} is not below body {shown(base)}")
        path.append(element)
        element = parent[id(element)]
    if not path:
        raise MJCFError(f"the chain from {shown(base)} to {shown(tip)} has no body")
    if max_links is not None and len(path) > max_links:
        raise MJCFError(f"the chain from {shown(base)} to {shown(tip)} has {len(path)} bodies; "
                        f"the limit is {max_links} links")
    links = [link for element in reversed(path)
             for link in _links(_Body(element, compiler, defaults, childclass[id(element)]))]
    try:
        return Chain(links=tuple(links), name=root.get("model"), base_name=base)
    except ChainError as exc:  # a problem of the document, wherever the chain found it
        exc.location = ("mjcf",)
        raise


def _below(element: ET.Element, ancestor: ET.Element, parent: dict[int, ET.Element]) -> bool:
    while element is not ancestor:
        if id(element) not in parent:
            return False
        element = parent[id(element)]
    return True


def _text(values: np.ndarray) -> str:
    return " ".join(repr(float(v)) for v in values)


def _quaternion(R: Rotation) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix (Shepperd's method: stable for every rotation)."""
    trace = float(np.trace(R))
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + R[i, i] - R[j, j] - R[k, k], 0.0))
        q = [0.0] * 4
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    quaternion = np.array(q)
    unit: np.ndarray = quaternion / np.linalg.norm(quaternion)
    return unit


def chain_to_mjcf(chain: Chain, *, model: str | None = None) -> str:
    """The chain as MJCF that MuJoCo loads: one body per frame, nested, each with its pose in
    its parent (``pos``, ``quat``) and its joint (``hinge`` or ``slide`` along z, ``range`` in
    radians where the chain has limits). Angles are radians (``<compiler angle="radian">``).

    Parameters
    ----------
    chain : Chain
        The serial chain.
    model : str, optional
        The model's name (default: the chain's).

    Returns
    -------
    str
        The MJCF document.
    """
    root = ET.Element("mujoco", model=model or chain.name or "chain")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    parent = ET.SubElement(root, "worldbody")
    names = chain.frame_names
    for j, link in enumerate(chain.links, start=1):
        T = link.transform
        body = ET.SubElement(parent, "body", name=names[j], pos=_text(T[:3, 3]),
                             quat=_text(_quaternion(T[:3, :3])))
        if link.joint.is_moving:
            attributes = {"name": f"joint_{names[j]}",
                          "type": "hinge" if link.joint is JointType.REVOLUTE else "slide",
                          "axis": "0 0 1"}
            limits = link.limits
            if limits is not None and limits.lower is not None and limits.upper is not None:
                attributes["range"] = f"{limits.lower!r} {limits.upper!r}"
            ET.SubElement(body, "joint", attributes)
        # MuJoCo moves only bodies with mass: a token one, on the frame's origin
        ET.SubElement(body, "inertial", pos="0 0 0", mass="0.001", diaginertia="1e-6 1e-6 1e-6")
        parent = body
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"
