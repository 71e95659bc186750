"""Chains from Denavit-Hartenberg tables, both conventions, converted to the chain model.

Standard (distal) DH, row i: ``(i-1)T(i) = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)``; joint i
turns about (or slides along) ``z_(i-1)``.
Modified (proximal, Craig) DH, row i: ``(i-1)T(i) = Rx(α_(i-1)) · Tx(a_(i-1)) · Rz(θ_i) ·
Tz(d_i)``; joint i acts along ``z_i``. A row holds ``a``, ``alpha``, ``d``, ``theta`` and the
joint type; the joint variable adds to ``theta`` (revolute) or ``d`` (prismatic), which are
then offsets.

The DH frames keep the textbook's numbers: the base is frame ``"0"``, DH frame i is ``"i"``.
In the standard convention joint i moves a frame placed at DH frame i-1, rotated by the joint;
it appears as an extra frame ``"j<i>"`` so that every joint turns about its own z axis.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from ._types import Transform
from .chain import Chain, JointType, Link
from .exceptions import ChainError, DHFormatError, JointTypeError, shown
from .validation import MAX_LENGTH

__all__ = ["DHConvention", "DHFormatError", "DHRow", "chain_from_dh", "dh_transform",
           "parse_dh_text"]


class DHConvention(StrEnum):
    """Which DH convention a table uses."""

    STANDARD = "standard"
    MODIFIED = "modified"


@dataclass(frozen=True)
class DHRow:
    """One row of a DH table: metres and radians. ``theta`` / ``d`` are offsets of a revolute /
    prismatic joint's variable."""

    a: float
    alpha: float
    d: float
    theta: float
    joint: JointType = JointType.REVOLUTE

    @classmethod
    def from_mapping(cls, row: Mapping[str, Any], index: int) -> DHRow:
        """Read ``{"a", "alpha", "d", "theta", "joint"}``; ``joint`` defaults to revolute."""
        where = ("dh", "rows", index - 1)
        if not isinstance(row, Mapping):
            raise DHFormatError(f"DH row {index}: expected an object with a, alpha, d, theta",
                                location=where)
        missing = [key for key in ("a", "alpha", "d", "theta") if key not in row]
        if missing:
            raise DHFormatError(f"DH row {index}: missing {', '.join(missing)}",
                                location=(*where, missing[0]))
        values = {}
        for key in ("a", "alpha", "d", "theta"):
            value = row[key]
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or not np.isfinite(value) or abs(value) > MAX_LENGTH:
                raise DHFormatError(f"DH row {index}: {key} must be a finite number of at most "
                                    f"{MAX_LENGTH:g}, got {shown(value)}", location=(*where, key))
            values[key] = float(value)
        message = None
        try:
            joint = JointType.parse(row.get("joint", JointType.REVOLUTE))
            if joint is JointType.FIXED:
                message = f"DH row {index}: a DH row's joint is revolute or prismatic"
        except JointTypeError as exc:
            message = f"DH row {index}: {exc}"
        if message is not None:
            error = JointTypeError(message)
            error.location = (*where, "joint")
            raise error
        return cls(joint=joint, **values)


def _rz(theta: float) -> Transform:
    T = np.eye(4)
    c, s = np.cos(theta), np.sin(theta)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def _rx(alpha: float) -> Transform:
    T = np.eye(4)
    c, s = np.cos(alpha), np.sin(alpha)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def _translation(x: float = 0.0, z: float = 0.0) -> Transform:
    T = np.eye(4)
    T[0, 3], T[2, 3] = x, z
    return T


def dh_transform(row: DHRow, convention: DHConvention | str, q: float = 0.0) -> Transform:
    """``(i-1)T(i)`` of one row at joint value q, straight from the textbook formula.

    Parameters
    ----------
    row : DHRow
        One row of the table.
    convention : {'standard', 'modified'}
        The convention of the table.
    q : float
        The joint value: radians (revolute) or metres (prismatic).

    Returns
    -------
    ndarray, shape (4, 4)
        ``(i-1)T(i)``, metres.
    """
    theta = row.theta + (q if row.joint is JointType.REVOLUTE else 0.0)
    d = row.d + (q if row.joint is JointType.PRISMATIC else 0.0)
    if DHConvention(convention) is DHConvention.STANDARD:
        return _rz(theta) @ _translation(z=d) @ _translation(x=row.a) @ _rx(row.alpha)
    return _rx(row.alpha) @ _translation(x=row.a) @ _rz(theta) @ _translation(z=d)


_TEXT_JOINTS: dict[str, str | int] = {"r": "revolute", "p": "prismatic", "0": 0, "1": 1}
"""A DH text row's joint, by its first character (the web page's grammar)."""
_DECIMAL = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


def parse_dh_text(text: str) -> list[dict[str, Any]]:
    """DH rows written as text, the web page's grammar: one row a line, ``a alpha d theta
    joint`` (metres, radians: decimal numbers) separated by spaces or commas, ``#`` to the end
    of a line a comment, blank lines skipped; the joint by its first character, ``r``
    (revolute), ``p`` (prismatic), or the course's code ``0`` / ``1``. Raises
    :class:`DHFormatError` naming the line at fault.

    Parameters
    ----------
    text : str
        The table, e.g. ``"0 1.5708 0.3 0 r\\n0.4 0 0 0 r"``.

    Returns
    -------
    list of dict
        The rows as :func:`chain_from_dh` reads them: ``a``, ``alpha``, ``d``, ``theta``,
        ``joint``.
    """
    rows = []
    for number, line in enumerate(text.split("\n"), start=1):
        words = [word for word in re.split(r"[\s,]+", line.split("#")[0].strip()) if word]
        if not words:
            continue
        numbers = [float(word) for word in words[:4] if _DECIMAL.fullmatch(word)]
        if len(words) != 5 or len(numbers) != 4 or not np.isfinite(numbers).all():
            raise DHFormatError(f"line {number}: DH row {shown(line.strip())}: expected "
                                "\"a alpha d theta joint\" (four finite numbers and r, p, 0 "
                                "or 1)")
        joint = _TEXT_JOINTS.get(words[4][0].lower())
        if joint is None:
            raise DHFormatError(f"line {number}: unknown joint type {shown(words[4])}; "
                                "expected r(evolute), p(rismatic), 0 or 1")
        rows.append({**dict(zip(("a", "alpha", "d", "theta"), numbers, strict=True)),
                     "joint": joint})
    return rows


def chain_from_dh(
    rows: Iterable[DHRow | Mapping[str, Any]],
    convention: DHConvention | str = DHConvention.STANDARD,
    *,
    name: str | None = None,
    tool: Transform | None = None,
) -> Chain:
    """The chain of a DH table (``tool``: an optional fixed transform after the last frame,
    frame ``"t"``). Raises :class:`DHFormatError` for a malformed table.

    Parameters
    ----------
    rows : iterable of DHRow or mapping
        The table: ``a``, ``alpha``, ``d``, ``theta`` (metres, radians) and ``joint``.
    convention : {'standard', 'modified'}
        Standard (Denavit-Hartenberg) or modified (Craig) parameters.
    name : str, optional
        The robot's name.
    tool : ndarray, shape (4, 4), optional
        A fixed transform after the last frame (frame ``t``).

    Returns
    -------
    Chain
        The chain in course form.
    """
    try:
        convention = DHConvention(convention)
    except ValueError:
        raise DHFormatError(f"unknown DH convention {shown(convention)}; use 'standard' or "
                            "'modified'", location=("dh", "convention")) from None
    table: Sequence[DHRow] = [row if isinstance(row, DHRow) else DHRow.from_mapping(row, i)
                              for i, row in enumerate(rows, start=1)]
    if not table:
        raise DHFormatError("a DH table needs at least one row", location=("dh", "rows"))
    links: list[Link] = []
    for i, row in enumerate(table, start=1):
        if convention is DHConvention.MODIFIED:
            # Rx(α) Tx(a) Rz(θ0) Tz(d0), then the joint about / along z_i
            links.append(Link(dh_transform(row, convention), row.joint, name=str(i)))
        else:
            # joint frame j<i>: at DH frame i-1, turned by θ0 (or moved by d0) and then by q
            if row.joint is JointType.REVOLUTE:
                at_joint, rest = _rz(row.theta), _translation(z=row.d)
            else:
                at_joint, rest = _rz(row.theta) @ _translation(z=row.d), np.eye(4)
            links.append(Link(at_joint, row.joint, name=f"j{i}"))
            links.append(Link(rest @ _translation(x=row.a) @ _rx(row.alpha), JointType.FIXED,
                              name=str(i)))
    if tool is not None:
        links.append(Link(tool, JointType.FIXED, name="t"))
    try:
        return Chain(links=tuple(links), name=name, base_name="0")
    except ChainError as exc:  # place it at the row (or the tool) the link came from
        link = getattr(exc, "link", None)
        if link is None:
            raise
        per_row = 1 if convention is DHConvention.MODIFIED else 2
        if tool is not None and link == len(links):
            exc.location = ("tool", *exc.location[3:])
        else:
            exc.location = ("dh", "rows", (link - 1) // per_row)
        raise
