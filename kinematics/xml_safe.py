"""XML robot descriptions parsed safely: expat with DTDs refused outright (no entity can be
declared, so none is expanded: XML bombs and external entities fail before any expansion),
a bound on the document's bytes and elements, and each element's line kept for errors."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable
from xml.parsers import expat

from .exceptions import ChainError, shown

__all__: list[str] = []  # the readers' own helpers (urdf, mjcf): no public name

LINE = "_line"
"""Attribute under which each parsed element keeps its line number."""

ErrorFactory = Callable[..., ChainError]
"""The format's error class: called as ``error(message, line=...)``."""


def line_of(element: ET.Element) -> int | None:
    line = element.get(LINE)
    return None if line is None else int(line)


def parse_xml(text: str | bytes, *, root: str, what: str, error: ErrorFactory,
              max_bytes: int, max_elements: int) -> ET.Element:
    """The document's root element, which must be ``<root>``; ``what`` names the format in
    messages (``URDF``, ``MJCF``)."""
    if isinstance(text, str):
        # Text is already decoded: expat must not decode it again by an encoding declaration.
        data, encoding = text.encode("utf-8"), "utf-8"
    else:
        data, encoding = text, None
    if len(data) > max_bytes:
        raise error(f"{what} is {len(data)} bytes; the limit is {max_bytes}")
    builder = ET.TreeBuilder()
    parser = expat.ParserCreate(encoding)
    count = 0

    def start(tag: str, attributes: dict[str, str]) -> None:
        nonlocal count
        count += 1
        if count > max_elements:
            raise error(f"{what} has more than {max_elements} elements; the limit follows "
                        "from the most links a chain may have", line=parser.CurrentLineNumber)
        builder.start(tag, {**attributes, LINE: str(parser.CurrentLineNumber)})

    def refuse_dtd(*_: object) -> int:
        raise error(f"{what} must not contain a DTD (<!DOCTYPE ...>): entity declarations "
                    "are refused, so that nothing is expanded")

    parser.StartDoctypeDeclHandler = refuse_dtd
    parser.EntityDeclHandler = refuse_dtd
    parser.ExternalEntityRefHandler = refuse_dtd
    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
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
