"""Jinja2 environments and rendering of the report templates (``templates/``)."""

from __future__ import annotations

import base64
from functools import cache
from pathlib import Path
from typing import Any, Literal

from jinja2 import Environment, FileSystemLoader, StrictUndefined
from markupsafe import escape

from .filters import escape_latex, escape_markdown, length, number

Format = Literal["markdown", "latex"]


def templates_dir() -> Path:
    """The report templates: ``service/templates`` in an installed package (the wheel ships
    ``templates/`` there), else ``templates/`` of the source tree."""
    here = Path(__file__).resolve()
    installed = here.parents[1] / "templates"
    return installed if installed.is_dir() else here.parents[2] / "templates"


def _filters(env: Environment) -> Environment:
    env.filters.update(num=number, length=length, tex=escape_latex, md=escape_markdown,
                       xml=lambda text: str(escape(str(text))))
    return env


@cache
def latex_environment() -> Environment:
    """LaTeX templates: ``<% %>`` blocks, ``<%= %>`` values, ``<# #>`` comments, so TeX's own
    braces and percent signs need no escaping; undefined variables are errors."""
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


def render_svg(context: dict[str, Any]) -> str:
    """The figure as a standalone SVG document."""
    return markdown_environment().get_template("figure.svg.jinja").render(context)


def render(fmt: Format, context: dict[str, Any], *, figure_href: str | None = None) -> str:
    """The report as Markdown or LaTeX. In Markdown the figure is the SVG file ``figure_href``
    when given, else embedded inline."""
    if fmt == "latex":
        return latex_environment().get_template("report.tex.jinja").render(context)
    svg = None if figure_href is not None else render_svg(context)
    return markdown_environment().get_template("report.md.jinja").render(
        context, figure_href=figure_href, figure_svg=svg)


def render_motion(fmt: Format, context: dict[str, Any], images: dict[str, str] | None = None
                  ) -> str:
    """The motion report as LaTeX (pgfplots) or Markdown; Markdown shows each plot as the
    image ``images[name]`` (a file name, or a data URI of the SVG when not given)."""
    if fmt == "latex":
        return latex_environment().get_template("motion.tex.jinja").render(context)
    if images is None:
        images = {plot.name: "data:image/svg+xml;base64,"
                  + base64.b64encode(plot.svg().encode()).decode() for plot in context["plots"]}
    return markdown_environment().get_template("motion.md.jinja").render(context,
                                                                         images=images)
