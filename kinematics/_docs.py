"""Docstring entries that many public functions share, in numpydoc form: a function's
docstring names them as ``{chain}``, ``{q}``, …, and :func:`fill` writes them in when the
package is imported (one text for each, not one copy per function)."""

from __future__ import annotations

import textwrap
from collections.abc import Callable, Iterable
from typing import Any

ENTRIES: dict[str, tuple[str, str]] = {
    "chain": ('Chain',
        'The serial chain.'),
    "q": ('array_like, shape (dof,) or (N, dof)',
        'Joint values: radians (revolute), metres (prismatic); a batch has its '
        'configuration axis first.'),
    "q1": ('array_like, shape (dof,)',
        'One configuration: radians (revolute), metres (prismatic).'),
    "frame": ('str or int, optional',
        'A frame name or index 0..n (default: the last frame, the end-effector or the '
        'tool).'),
    "frame_req": ('str or int',
        'A frame name or index 0..n.'),
    "point": ('array_like, shape (3,), optional',
        'A point fixed to ``frame``, metres on its axes (default: its origin).'),
    "ref": ("{'base', 'frame'}",
        "The axes the rows are expressed on: the base's (default) or the frame's own."),
    "rows": ("{'angular_first', 'linear_first'}",
        'Row order: ``wx wy wz vx vy vz`` (default) or linear first.'),
    "deg": ('bool',
        'Read revolute q (and q̇) in degrees (and degrees per second).'),
    "qdot": ('array_like, shape like q',
        'Joint velocities: rad/s (revolute), m/s (prismatic).'),
    "j_out": ('ndarray, shape (..., 6, dof)',
        'Angular rows in rad/s and linear rows in m/s per unit q̇.'),
    "r_out": ('ndarray, shape (3, 3)',
        'Rotation matrix.'),
    "base": ('str, optional',
        'The first body or link of the chain (default: the root).'),
    "tip": ('str, optional',
        'The last body or link (default: the only leaf below ``base``).'),
    "maxb": ('int',
        'Largest document accepted, bytes.'),
    "maxe": ('int',
        'Most elements accepted.'),
    "maxl": ('int, optional',
        'Most links the chain may have.'),
    "rotations": ('array_like, shape (..., 3, 3)',
        'Rotation matrices.'),
}
"""Each entry: (type and shape, description). Parameter entries are named after the
parameter (``q1``, ``frame_req``: one configuration; a frame that must be given); the ``*_out``
ones are return values."""

_PARAMETER = {"rotations": "R", "q1": "q", "frame_req": "frame", "maxb": "max_bytes",
              "maxe": "max_elements", "maxl": "max_links", "ref": "reference",
              "deg": "degrees"}
SECTIONS = {"angle_to_rotation": "Parameters\n    ----------\n    angle : float\n        Radians."
            "\n\n    Returns\n    -------\n    ndarray, shape (3, 3)\n        Rotation matrix."}
"""Whole sections that several functions share (the elementary rotations)."""


def _text(key: str) -> str:
    kind, description = ENTRIES[key]
    head = kind if key.endswith("_out") else f"{_PARAMETER.get(key, key)} : {kind}"
    body = textwrap.wrap(description, 88)
    return "\n    ".join([head, *("    " + line for line in body)])


def fill(functions: Iterable[Callable[..., Any]]) -> None:
    """Write the shared entries into the docstrings of ``functions``: a line of placeholders
    ``{chain} {q} {frame}`` becomes those entries, one after the other."""
    for function in functions:
        doc = function.__doc__
        if doc and "{" in doc:
            doc = doc.replace("} {", "}\n    {")
            for key, text in SECTIONS.items():
                doc = doc.replace("{" + key + "}", text)
            for key in ENTRIES:
                doc = doc.replace("{" + key + "}", _text(key))
            function.__doc__ = doc
