"""The report as a PDF, by one of two engines.

- ``typst`` (the default): Typst in process, from the ``typst`` wheel with the fonts it
  embeds; nothing to install beyond ``pip install .``, a page in a few milliseconds.
- ``lualatex``: the ``.tex`` report compiled by the system's LuaLaTeX, for the PDF of the very
  ``.tex`` a student hands in.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from service.reports import lualatex, typeset
from service.reports.engines import DEFAULT_ENGINE, PdfEngine
from service.reports.render import figure_inputs, plot_inputs, render, render_motion


def report_pdf(context: dict[str, Any], *, fields: Mapping[str, str] | None = None,
               engine: PdfEngine = DEFAULT_ENGINE) -> bytes:
    """The geometry report as a PDF; ``fields`` (name -> the user's text) name the field of
    a character that no font has (:class:`.engines.MissingCharacterError`)."""
    if engine == "lualatex":
        return lualatex.compile_pdf(render("latex", context), fields=fields)
    return typeset.compile_typst(render("typst", context), inputs=figure_inputs(context),
                                 fields=fields)


def motion_pdf(context: dict[str, Any], *, fields: Mapping[str, str] | None = None,
               engine: PdfEngine = DEFAULT_ENGINE) -> bytes:
    """The motion report as a PDF."""
    if engine == "lualatex":
        return lualatex.compile_pdf(render_motion("latex", context), fields=fields)
    return typeset.compile_typst(render_motion("typst", context), inputs=plot_inputs(context),
                                 fields=fields)
