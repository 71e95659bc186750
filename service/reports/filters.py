"""Formatting and escaping used by the report templates."""

from __future__ import annotations

import math

_LATEX = str.maketrans({
    "\\": r"\textbackslash{}",
    "{": r"\{",
    "}": r"\}",
    "$": r"\$",
    "&": r"\&",
    "#": r"\#",
    "%": r"\%",
    "_": r"\_",
    "^": r"\textasciicircum{}",
    "~": r"\textasciitilde{}",
    "<": r"\textless{}",
    ">": r"\textgreater{}",
    "|": r"\textbar{}",
    "\n": " ",
    "\r": " ",
})

# Inline Markdown markup: emphasis, code, links and images, tables, math, HTML. Names never
# start a line in the templates, so block markup (#, -, +, 1.) needs no escaping.
_MARKDOWN = str.maketrans({c: f"\\{c}" for c in "\\`*_{}[]|~$"} | {
    "<": "&lt;", ">": "&gt;", "&": "&amp;", "\n": " ", "\r": " ",
})


def escape_latex(text: object) -> str:
    """Text that prints literally in LaTeX text mode (and inside ``\\text{}`` in math)."""
    return str(text).translate(_LATEX)


def escape_markdown(text: object) -> str:
    """Text that prints literally in Markdown, with no HTML or markup of its own."""
    return str(text).translate(_MARKDOWN)


def number(value: float, decimals: int = 4) -> str:
    """Fixed decimals as in the assignment; negative zero prints as zero."""
    text = f"{value:.{decimals}f}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return text


def length(value: float) -> str:
    """A length in metres: 3 decimals, or 4 where the 4th is needed (0.110, 0.1055)."""
    text = number(value, 4)
    return text[:-1] if text.endswith("0") else text


def angle(value: float) -> str:
    """Radians with 4 decimals and the degrees beside them."""
    return f"{number(value)} rad ({number(math.degrees(value), 2)}°)"
