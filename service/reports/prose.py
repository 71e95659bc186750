"""Sentences with inline math, written once and set in LaTeX, Markdown, Typst or plain text.

A comment is a plain ``str`` in which :func:`math` marks the spans that are formulas (symbols
such as ``q_{3}``, signed numbers, vectors). The formula is written in a small subset of
LaTeX math, the one the report's own formulas use: letters, digits, ``_{…}``, ``^{…}``,
``( ) , = -`` and the commands of :data:`_TYPST_COMMANDS`. LaTeX and Markdown (GitHub math)
take it as it is; :func:`typst_math` translates it for Typst. Text outside the spans is the
user's or the report's words and is escaped for each format.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator

OPEN, CLOSE = "\x02", "\x03"
_SPAN = re.compile(f"{OPEN}(.*?){CLOSE}", re.DOTALL)

_TYPST_COMMANDS = {
    "omega": "omega", "rho": "rho", "theta": "theta", "psi": "psi", "varphi": "phi",
    "nu": "nu", "sigma": "sigma", "det": "det", "sqrt": "sqrt", "top": "top",
    "times": "times", "cdot": "dot.op", "circ": "degree", "ldots": "dots.h", "dot": "dot",
}
_COMMAND = re.compile(r"\\([A-Za-z]+)|\\,|\^\\circ")


def math(latex: str) -> str:
    """A formula inside a sentence (LaTeX math of the subset above)."""
    return f"{OPEN}{latex}{CLOSE}"


def parts(text: str) -> Iterator[tuple[bool, str]]:
    """(is_math, piece) for each piece of a sentence, in order."""
    position = 0
    for span in _SPAN.finditer(text):
        if span.start() > position:
            yield False, text[position:span.start()]
        yield True, span.group(1)
        position = span.end()
    if position < len(text):
        yield False, text[position:]


def typst_math(latex: str) -> str:
    """The formula in Typst's math syntax: ``\\sqrt{\\det(J J^\\top)}`` ->
    ``sqrt(det(J J^top))``, ``q_{3}`` -> ``q_(3)``, ``45.00^\\circ`` -> ``45.00°``."""
    def command(match: re.Match[str]) -> str:
        if match.group(0) == r"\,":
            return " thin "
        if match.group(0) == r"^\circ":
            return "°"
        name = match.group(1)
        if name not in _TYPST_COMMANDS:
            raise ValueError(f"\\{name} is not in the report's math subset")
        before = latex[match.start() - 1:match.start()]
        return (" " if before.isalnum() else "") + _TYPST_COMMANDS[name]
    return _COMMAND.sub(command, latex).replace("{", "(").replace("}", ")").strip()


def plain_math(latex: str) -> str:
    """The formula as plain text: ``q_{3}`` -> ``q3``, ``^\\circ`` -> ``°``, ``\\dot{q}`` ->
    ``q̇``, minus as U+2212."""
    text = latex.replace(r"^\circ", "°").replace(r"\,", " ").replace(r"\times", "×")
    text = re.sub(r"\\dot\{(\w)\}", "\\1\u0307", text)  # q̇: q, combining dot above
    text = re.sub(r"\\([A-Za-z]+)", lambda m: {"omega": "ω", "rho": "ρ", "top": "ᵀ",
                                                "sqrt": "√", "cdot": "·"}.get(m.group(1),
                                                                             m.group(1)), text)
    text = re.sub(r"[_^]\{([^{}]*)\}", r"\1", text).replace("_", "")
    return text.replace("{", "").replace("}", "").replace("-", "−")


def render(text: str, escape: Callable[[str], str], formula: Callable[[str], str]) -> str:
    """The sentence with its words through ``escape`` and its formulas through ``formula``."""
    return "".join(formula(piece) if is_math else escape(piece)
                   for is_math, piece in parts(text))


def plain(text: str) -> str:
    """The sentence as plain Unicode text (tests, logs, alt text)."""
    return render(text, lambda words: words, plain_math)
