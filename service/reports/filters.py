"""Formatting and escaping used by the report templates."""

from __future__ import annotations

import math
import re

from service.reports import prose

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
    "`": r"\textasciigrave{}",
    '"': r"\textquotedbl{}",
    "[": "{[}",  # a bracket after a line break \\ (or a command) would open its options
    "]": "{]}",
    "\n": " ",
    "\r": " ",
})

# Inline Markdown markup: emphasis, code, links and images, tables, math, HTML. Names never
# start a line in the templates, so block markup (#, -, +, 1.) needs no escaping.
_MARKDOWN = str.maketrans({c: f"\\{c}" for c in "\\`*_{}[]|~$"} | {
    "<": "&lt;", ">": "&gt;", "&": "&amp;", "\n": " ", "\r": " ",
})


# Typst markup: every ASCII character with a meaning of its own is escaped by a backslash.
# Quotes too, so that a name prints as typed (Typst would make them typographic).
_TYPST = str.maketrans({c: f"\\{c}" for c in "\\#$*_`<>@=-+/[]~{}:.\"'"} | {
    "\n": " ", "\r": " ",
})


def _latex_words(text: str) -> str:
    return text.translate(_LATEX)


def _latex_formula(formula: str) -> str:
    """Inline math, with a line break allowed after each comma of a vector."""
    return "$" + formula.replace(", ", ",\\allowbreak ") + "$"


_NUMBERS = re.compile(r"[-\d., ()\[\]]+")


def _typst_formula(formula: str) -> str:
    """Typst math; numbers and vectors of numbers as text with real minus signs instead,
    so that a long vector may break after a comma."""
    if _NUMBERS.fullmatch(formula):
        return formula.replace("-", "\u2212").translate(_TYPST)
    return f"${prose.typst_math(formula)}$"


def escape_latex(text: object) -> str:
    """Text that prints literally in LaTeX text mode (and inside ``\\text{}`` in math); the
    formulas of a sentence (:mod:`.prose`) in ``$…$``."""
    return prose.render(str(text), _latex_words, _latex_formula)


def escape_markdown(text: object) -> str:
    """Text that prints literally in Markdown, with no HTML or markup of its own; formulas
    as GitHub's inline math ``$`…`$``."""
    return prose.render(str(text), lambda words: words.translate(_MARKDOWN),
                        lambda formula: f"$`{formula}`$")


def _breakable_typst(word: str) -> str:
    """A word that may break after any character, and copies as typed: every character but
    the last in a box of its own (Typst may break between boxes; a zero-width space would
    be copied with the text)."""
    return "".join(f"#box[{c.translate(_TYPST)}]" for c in word[:-1]) \
        + word[-1:].translate(_TYPST)


def escape_typst(text: object, longest: int = 12) -> str:
    """Text that prints literally in Typst markup, formulas in ``$…$`` (Typst's math), and a
    line break allowed inside words longer than ``longest`` (long names in table cells)."""
    def words(part: str) -> str:
        return " ".join(_breakable_typst(word) if len(word) > longest else word.translate(_TYPST)
                        for word in part.split(" "))
    return prose.render(str(text), words, _typst_formula)


def number(value: float, decimals: int = 4, *, exact: bool = False) -> str:
    """Fixed decimals as in the assignment; negative zero prints as zero. ``exact``: a value
    that is exactly an integer prints as one (``0``, ``1``, ``-1``: zero-configuration
    matrices) and others as lengths. Magnitudes of 10^6 and more print in scientific
    notation (never hundreds of digits)."""
    if not math.isfinite(value):
        return str(value)
    if exact and value == int(value) and abs(value) < 1e6:
        return str(int(value))  # -0.0 too prints "0"
    if abs(value) >= 1e6:
        return f"{value:.{decimals}e}"
    if exact:
        return length(value)
    text = f"{value:.{decimals}f}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return text


def exact(value: float) -> str:
    """:func:`number` with ``exact=True``."""
    return number(value, exact=True)


def length(value: float) -> str:
    """A length in metres: 3 decimals, or 4 where the 4th is needed (0.110, 0.1055)."""
    text = number(value, 4)
    return text[:-1] if text.endswith("0") and "e" not in text else text


def wrap_angle(value: float) -> float:
    """The same angle in (-pi, pi]."""
    wrapped = math.remainder(value, 2 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def typst_label(label: object) -> str:
    """A frame's math label in Typst math: one letter or a number as it is, a longer name
    quoted (Typst reads letters side by side as one variable)."""
    text = str(label)
    return text if len(text) == 1 or text.isdigit() else f'italic("{text}")'


def typst_string(text: object) -> str:
    """The inside of a Typst string literal."""
    return str(text).replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ")


def breakable_latex(text: object, longest: int = 12) -> str:
    """:func:`escape_latex`, with a line break allowed after every character of a word longer
    than ``longest`` (names of up to 64 characters in a table cell, a heading or a
    sentence)."""
    def words(part: str) -> str:
        return " ".join(r"\allowbreak{}".join(_latex_words(c) for c in word)
                        if len(word) > longest else _latex_words(word)
                        for word in part.split(" "))
    return prose.render(str(text), words, _latex_formula)


def decimal_aligned(M: list[list[float]], fmt: str = "num") -> list[list[tuple[str, str]]]:
    """A matrix's entries as text (``fmt``: "num" or "exact"), each with the digits that it
    lacks of its column's most decimals (``".000"`` after an exact ``1`` above ``0.105``):
    set invisibly after the entry in a right-aligned column, they line up the decimal
    points."""
    texts = [[(exact if fmt == "exact" else number)(v) for v in row] for row in M]

    def decimals(text: str) -> int:
        return 0 if "e" in text or "." not in text else len(text.partition(".")[2])
    most = [max(decimals(row[k]) for row in texts) for k in range(len(texts[0]))]
    return [[(text, ("" if "." in text or "e" in text else ".") + "0" * (most[k] - decimals(text))
              if most[k] > decimals(text) else "") for k, text in enumerate(row)]
            for row in texts]
