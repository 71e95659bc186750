"""Jinja2 environments and rendering of the report templates (``templates/``)."""

from __future__ import annotations

import base64
from functools import cache
from pathlib import Path
from typing import Any, Literal

from jinja2 import Environment, FileSystemLoader, StrictUndefined
from markupsafe import escape

from service.reports.figure import COLOURS, Panel
from service.reports.filters import (
    breakable_latex,
    decimal_aligned,
    escape_latex,
    escape_markdown,
    escape_typst,
    exact,
    length,
    number,
    typst_label,
    typst_string,
)
from service.reports.typeset import TEXT_RULE

Format = Literal["markdown", "latex", "typst"]


def templates_dir() -> Path:
    """The report templates: ``service/templates`` in an installed package (the wheel ships
    ``templates/`` there), else ``templates/`` of the source tree."""
    here = Path(__file__).resolve()
    installed = here.parents[1] / "templates"
    return installed if installed.is_dir() else here.parents[2] / "templates"


def _filters(env: Environment) -> Environment:
    env.filters.update(num=number, exact=exact, length=length, aligned=decimal_aligned,
                       tex=escape_latex, texbreak=breakable_latex, md=escape_markdown,
                       typ=escape_typst, typm=typst_label, typstr=typst_string,
                       minus=lambda text: str(text).replace("-", "\u2212"),
                       xml=lambda text: str(escape(str(text))))
    env.globals.update(colours=COLOURS, typst_text_rule=TEXT_RULE)
    return env


@cache
def latex_environment() -> Environment:
    """LaTeX and Typst templates: ``<% %>`` blocks, ``<%= %>`` values, ``<# #>`` comments, so
    TeX's and Typst's own braces, percent and hash signs need no escaping; undefined
    variables are errors."""
    return _filters(Environment(
        loader=FileSystemLoader(templates_dir()),
        block_start_string="<%", block_end_string="%>",
        variable_start_string="<%=", variable_end_string="%>",
        comment_start_string="<#", comment_end_string="#>",
        undefined=StrictUndefined, autoescape=False,
        trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True,
    ))


@cache
def markdown_environment() -> Environment:
    """Markdown and SVG templates: Jinja's default delimiters, undefined variables are errors."""
    return _filters(Environment(
        loader=FileSystemLoader(templates_dir()), undefined=StrictUndefined, autoescape=False,
        trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True,
    ))


TEMPLATES = {("report", "latex"): "report.tex.jinja", ("report", "typst"): "report.typ.jinja",
             ("motion", "latex"): "motion.tex.jinja", ("motion", "typst"): "motion.typ.jinja"}
FIGURES = ("zero", "q")  # the report's figures: frames at the zero configuration and at q


def render_svg(panels: list[Panel]) -> str:
    """One figure (its four views, two by two) as a standalone SVG document."""
    return markdown_environment().get_template("figure.svg.jinja").render(panels=panels)


def figure_svgs(context: dict[str, Any]) -> dict[str, str]:
    """The report's figures as SVG documents, by name (:data:`FIGURES`)."""
    return {name: render_svg(context["figures"][name]) for name in FIGURES}


def figure_inputs(context: dict[str, Any]) -> dict[str, str]:
    """The report's figures as Typst's ``sys.inputs``: ``figure-<name>`` -> SVG."""
    return {f"figure-{name}": svg for name, svg in figure_svgs(context).items()}


def plot_inputs(context: dict[str, Any]) -> dict[str, str]:
    """The motion report's plots as Typst's ``sys.inputs``: ``plot-<name>`` -> SVG."""
    return {f"plot-{plot.name}": plot.svg() for plot in context["plots"]}


def data_uri(svg: str) -> str:
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode()).decode()


def render(fmt: Format, context: dict[str, Any], *,
           figure_hrefs: dict[str, str] | None = None) -> str:
    """The report as Markdown, LaTeX or Typst. In Markdown each figure is the image
    ``figure_hrefs[name]`` (an SVG file beside the report) when given, else a data URI; Typst
    reads the figures from ``sys.inputs`` (:func:`figure_inputs`)."""
    if fmt != "markdown":
        return latex_environment().get_template(TEMPLATES["report", fmt]).render(context)
    if figure_hrefs is None:
        figure_hrefs = {name: data_uri(svg) for name, svg in figure_svgs(context).items()}
    return markdown_environment().get_template("report.md.jinja").render(
        context, figure_hrefs=figure_hrefs)


def render_motion(fmt: Format, context: dict[str, Any], images: dict[str, str] | None = None
                  ) -> str:
    """The motion report as LaTeX (pgfplots), Typst or Markdown; Markdown shows each plot as
    the image ``images[name]`` (a file name, or a data URI of the SVG when not given), Typst
    reads them from ``sys.inputs`` (:func:`plot_inputs`)."""
    if fmt != "markdown":
        return latex_environment().get_template(TEMPLATES["motion", fmt]).render(context)
    if images is None:
        images = {plot.name: data_uri(plot.svg()) for plot in context["plots"]}
    return markdown_environment().get_template("motion.md.jinja").render(context,
                                                                         images=images)
