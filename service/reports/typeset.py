"""Typeset a Typst report to PDF in process (the PDF engine ``typst``).

The ``typst`` wheel holds the compiler and its fonts (New Computer Modern, Libertinus Serif,
DejaVu Sans Mono): system fonts are ignored, so the PDF is the same after ``pip install .``,
in the container and on any machine. Typst draws a box for a character that no font has and
says nothing, so :func:`missing_character` looks for it first: it sets each character of the
user's text alone and compares the pixels with the box that a character of no font gets.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from functools import cache
from types import ModuleType

from service.reports.engines import EngineMissingError, MissingCharacterError, PdfError, field_of

FONTS = "New Computer Modern, Libertinus Serif, DejaVu Sans Mono"
"""The fonts the wheel embeds, in the order the report's text falls back on them."""
TEXT_RULE = '#set text(font: ("New Computer Modern", "Libertinus Serif", "DejaVu Sans Mono"))'
"""The report's text font, as the templates and :func:`missing_character` set it."""
_NO_FONT_HAS = "\U000F0000"  # plane 15's private use area: in no font
_PROBE_PAGE = "#set page(width: 24pt, height: 24pt, margin: 2pt)\n" + TEXT_RULE + "\n"
INSTALL_HINT = "pip install typst (a dependency of this package: reinstall it)"


def _typst() -> ModuleType:
    try:
        import typst
    except ImportError as exc:
        raise EngineMissingError(f"the PDF engine typst is not installed: {INSTALL_HINT}") \
            from exc
    return typst


def _pages_as_png(characters: list[str]) -> list[bytes]:
    source = _PROBE_PAGE + "#pagebreak()\n".join(
        f'#text(size: 16pt, "{c}")\n' for c in characters)
    pages = _typst().compile(source.encode(), format="png", ppi=72, ignore_system_fonts=True)
    return pages if isinstance(pages, list) else [pages]


@cache
def _printable(character: str) -> bool:
    box, alone = _pages_as_png([_NO_FONT_HAS, character])
    return bool(box != alone)


def missing_character(texts: Iterable[str]) -> str | None:
    """The first character of ``texts`` that none of :data:`FONTS` has, or None. ASCII is
    always there; others are set alone once each and remembered."""
    for character in dict.fromkeys(c for text in texts for c in text if not c.isascii()):
        if not _printable(character):
            return character
    return None


def compile_typst(source: str, *, inputs: Mapping[str, str],
                  fields: Mapping[str, str] | None = None) -> bytes:
    """The PDF of the Typst ``source``; ``inputs`` are its ``sys.inputs`` (the figures' SVG),
    ``fields`` (name -> the user's text) are checked for characters no font has first."""
    missing = missing_character((fields or {}).values())
    if missing is not None:
        raise MissingCharacterError(missing, field_of(missing, fields), FONTS)
    typst = _typst()
    try:
        pdf = typst.compile(source.encode(), ignore_system_fonts=True, sys_inputs=dict(inputs))
    except typst.TypstError as exc:
        raise PdfError(f"typst failed: {exc.message}") from exc
    assert isinstance(pdf, bytes)
    return pdf
