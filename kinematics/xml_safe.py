"""XML robot descriptions parsed safely: expat with DTDs refused outright (no entity can be
declared, so none is expanded: XML bombs and external entities fail before any expansion),
a bound on the document's bytes, elements and nesting, and each element's line kept for
errors; and numbers read as the formats write them (:func:`xml_float`)."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Callable
from xml.parsers import expat

from .exceptions import ChainError, shown

__all__: list[str] = []  # the readers' own helpers (urdf, mjcf): no public name

LINE = "_line"
"""Attribute under which each parsed element keeps its line number."""

ErrorFactory = Callable[..., ChainError]
"""The format's error class: called as ``error(message, line=...)``."""
MAX_DEPTH = 1_000
"""Deepest nesting of elements read by default (an MJCF model nests a body per link)."""
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
                      r"|[+-]?(?:inf|infinity|nan)", re.IGNORECASE | re.ASCII)
_XML_SPACE = " \t\r\n"


def xml_float(token: str) -> float:
    """A number as URDF and MJCF write it: an ASCII decimal (``-1.5e3``; ``inf`` and ``nan``
    too, which the formats then refuse as not finite). Raises ValueError for anything else
    that ``float()`` would take: ``1_0``, Arabic-Indic ``١``, full-width ``１``."""
    if not _DECIMAL.fullmatch(token):
        raise ValueError(f"{token!r} is not a decimal number")
    return float(token)


def xml_floats(text: str) -> list[float]:
    """The numbers of a list attribute (``"0 0.1 1e-3"``): :func:`xml_float` of each, between
    XML's white space (space, tab, CR, LF; not a no-break space)."""
    return [xml_float(token) for token in re.split(f"[{_XML_SPACE}]+", text.strip(_XML_SPACE))
            if token]


def line_of(element: ET.Element) -> int | None:
    line = element.get(LINE)
    return None if line is None else int(line)


def parse_xml(text: str | bytes, *, root: str, what: str, error: ErrorFactory,
              max_bytes: int, max_elements: int, max_depth: int = MAX_DEPTH) -> ET.Element:
    """The document's root element, which must be ``<root>``; ``what`` names the format in
    messages (``URDF``, ``MJCF``). At most ``max_bytes`` bytes, ``max_elements`` elements,
    nested at most ``max_depth`` deep (the root is at depth 1)."""
    if isinstance(text, str):
        # Text is already decoded: expat must not decode it again by an encoding declaration.
        data, encoding = text.encode("utf-8"), "utf-8"
    else:
        data, encoding = text, None
    if len(data) > max_bytes:
        raise error(f"{what} is {len(data)} bytes; the limit is {max_bytes}")
    builder = ET.TreeBuilder()
    parser = expat.ParserCreate(encoding)
    count = depth = 0

    def start(tag: str, attributes: dict[str, str]) -> None:
        nonlocal count, depth
        count, depth = count + 1, depth + 1
        if count > max_elements:
            raise error(f"{what} has more than {max_elements} elements; the limit follows "
                        "from the most links a chain may have", line=parser.CurrentLineNumber)
        if depth > max_depth:
            raise error(f"{what} nests elements more than {max_depth} deep; the limit follows "
                        "from the most links a chain may have", line=parser.CurrentLineNumber)
        builder.start(tag, {**attributes, LINE: str(parser.CurrentLineNumber)})

    def end(tag: str) -> None:
        nonlocal depth
        depth -= 1
        builder.end(tag)

    def refuse_dtd(*_: object) -> int:
        raise error(f"{what} must not contain a DTD (<!DOCTYPE ...>): entity declarations "
                    "are refused, so that nothing is expanded")

    parser.StartDoctypeDeclHandler = refuse_dtd
    parser.EntityDeclHandler = refuse_dtd
    parser.ExternalEntityRefHandler = refuse_dtd
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        raise error(f"malformed XML: {expat.ErrorString(exc.code)}, column {exc.offset}",
                    line=exc.lineno) from None
    element = builder.close()
    if element.tag != root:
        raise error(f"the root element must be <{root}>, got <{shown(element.tag)[1:-1]}>",
                    line=line_of(element))
    return element
