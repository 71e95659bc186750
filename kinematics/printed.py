"""Matrices as people print them: MATLAB/Octave console text or JSON numbers, with the
precision they were printed to.

:func:`parse_matrix_text` reads what MATLAB or Octave shows for a matrix, pasted as is::

    bTe =                       ans =               >> disp(J)
                                                       Columns 1 through 4
       -0.5000   -0.5000 ...      1.0e+03 *            ...
             0         0 ...      0.0012 ...           Columns 5 through 7
                                                       ...

with ``format short``, ``format long`` or ``format long g`` numbers, a common scale line
(``1.0e+03 *``), column blocks (``Columns 1 through 4``, Octave's ``Columns 5 and 6:``),
prompts and blank lines, or a MATLAB literal ``[1 2; 3 4]``. The precision of a printed
matrix is half a unit in the last printed decimal of its finest entry (times the scale): the
tolerance within which it says what the exact matrix is. JSON numbers lose their trailing
zeros (``0.1`` may stand for ``0.1000``), so a JSON matrix is taken to have at least the
course's 4 decimals.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .exceptions import MatrixTextError

__all__ = ["PrintedMatrix", "parse_matrix_text", "parse_named_matrices",
           "printed_matrix"]

# re.ASCII everywhere: MATLAB prints ASCII, and \d alone also matches '١' or '１' (which
# float() reads as 1)
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:Inf|NaN)",
                     re.I | re.A)
_NAME = re.compile(r"^[A-Za-z_]\w*\s*=\s*$", re.A)
_COLUMNS = re.compile(r"^Columns?\s+\d+(?:\s*(?:through|to|and|:)\s*\d+)?\s*:?$",
                      re.I | re.A)
_SCALE = re.compile(r"^([+-]?\d+(?:\.\d*)?[eE][+-]?\d+)\s*\*$", re.A)
_COMMAND = re.compile(r"^(?:>>|octave:\d+>)|^format(?:\s+\w+)*\s*;?$", re.I | re.A)
DEFAULT_DECIMALS = 4
"""The course prints 4 decimals: the coarsest precision assumed where no exponent or scale
says otherwise."""
FLOAT_DIGITS = 307
"""float64 holds magnitudes from 1e-307 to 1e307 and more (normal numbers): a printed
number, its precision and its scale must lie within them."""


@dataclass(frozen=True)
class PrintedMatrix:
    """A matrix and the precision it was printed to: each entry stands for any value within
    ``resolution`` of it."""

    values: np.ndarray
    resolution: float


def _decimals(token: str) -> int | None:
    """Decimal places a token shows, in units of its own exponent (``1.2346e+03`` -> -1);
    None for an integer, which is printed exactly."""
    mantissa, _, exponent = token.lower().partition("e")
    if "." not in mantissa:
        return None if not exponent else -int(exponent)
    places = len(mantissa.split(".")[1])
    return places - int(exponent or 0)


def _number(token: str, line: int | None = None) -> tuple[float, int | None]:
    """A printed number (matched by ``_NUMBER``) and its decimals; a MatrixTextError at
    ``line`` for a number or a precision beyond float64 (``1e400``, ``1e-400``)."""
    exponent = token.lower().partition("e")[2].lstrip("+-")
    if len(exponent) <= 5:  # else beyond any float; int() of 4,300 digits is refused
        value, decimals = float(token), _decimals(token)
        if (math.isfinite(value) or token.strip("+-").isalpha()) \
                and abs(decimals or 0) <= FLOAT_DIGITS:
            return value, decimals
    raise MatrixTextError(f"{token[:20]!r} is beyond float64, whose numbers and precisions "
                          f"span 1e-{FLOAT_DIGITS} to 1e{FLOAT_DIGITS}", line=line)


def _resolution(decimals: Sequence[int | None], scale: float, *, floor: bool,
                line: int | None = None) -> float:
    """Half a unit in the finest decimal shown (each within :data:`FLOAT_DIGITS`), times the
    scale; with ``floor``, at least :data:`DEFAULT_DECIMALS` decimals. A MatrixTextError at
    ``line`` (the scale's) if that is beyond float64."""
    shown = [d for d in decimals if d is not None]
    finest = max(shown, default=DEFAULT_DECIMALS)
    if floor:
        finest = max(finest, DEFAULT_DECIMALS)
    resolution = 0.5 * 10.0 ** (-finest) * abs(scale)
    if not 0 < resolution < math.inf:
        raise MatrixTextError(f"a precision of 1e{-finest} times the scale {scale:g} is "
                              "beyond float64", line=line)
    return resolution



def printed_matrix(rows: Sequence[Sequence[float]]) -> PrintedMatrix:
    """A JSON matrix, its precision read from the shortest decimal form of each number.

    Parameters
    ----------
    rows : sequence of sequence of float
        A matrix as JSON numbers.

    Returns
    -------
    PrintedMatrix
        The values and each one's precision.
    """
    try:
        values = np.array(rows, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MatrixTextError("rows of different lengths: not a matrix") from exc
    if values.ndim != 2:
        raise MatrixTextError("not a matrix: expected a list of rows of numbers")
    decimals = [None if float(v).is_integer() else _decimals(repr(round(float(v), 12)))
                for v in values.ravel() if math.isfinite(v)]  # round: no binary noise
    return PrintedMatrix(values, _resolution(decimals, 1.0, floor=True))


def _literal(text: str) -> PrintedMatrix:
    """``[a b c; d e f]`` (commas or spaces between entries, ``;`` or new lines between
    rows)."""
    inside = text[text.index("[") + 1:text.rindex("]")] if "]" in text else None
    if inside is None:
        raise MatrixTextError("'[' without ']'")
    rows: list[list[float]] = []
    decimals: list[int | None] = []
    for number, row in enumerate(re.split(r";|\n", inside), start=1):
        tokens = row.replace(",", " ").split()
        if not tokens:
            continue
        if not all(_NUMBER.fullmatch(t) for t in tokens):
            bad = next(t for t in tokens if not _NUMBER.fullmatch(t))
            raise MatrixTextError(f"{bad!r} is not a number (row {number} of the literal)")
        try:
            numbers = [_number(t) for t in tokens]
        except MatrixTextError as exc:
            raise MatrixTextError(f"{exc} (row {number} of the literal)") from None
        rows.append([value for value, _ in numbers])
        decimals += [places for _, places in numbers]
    return PrintedMatrix(_stack([rows], None), _resolution(decimals, 1.0, floor=False))


def _stack(blocks: list[list[list[float]]], line: int | None) -> np.ndarray:
    if not blocks or not blocks[0]:
        raise MatrixTextError("no rows of numbers found", line=line)
    for block in blocks:
        if len({len(row) for row in block}) != 1:
            raise MatrixTextError("rows of different lengths: not a matrix", line=line)
    if len({len(block) for block in blocks}) != 1:
        raise MatrixTextError("column blocks with different numbers of rows", line=line)
    return np.hstack([np.array(block, dtype=np.float64) for block in blocks])


def _rows(lines: Sequence[str]) -> PrintedMatrix:
    """A displayed matrix from its lines (rows, column blocks, a scale line, prompts);
    errors name the line, 1-based within ``lines``."""
    blocks: list[list[list[float]]] = []
    decimals: list[int | None] = []
    scale, width, last, scale_line = 1.0, None, None, None
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or _NAME.match(line) or _COMMAND.match(line):
            continue
        if _COLUMNS.match(line):
            blocks.append([])
            width = None
            continue
        scaled = _SCALE.match(line)
        if scaled:
            scale, scale_line = _number(scaled.group(1), number)[0], number
            continue
        tokens = line.split()
        bad = next((t for t in tokens if not _NUMBER.fullmatch(t)), None)
        if bad is not None:
            raise MatrixTextError(f"{raw.strip()[:60]!r} is not a row of numbers "
                                  f"({bad[:20]!r} is not a number)", line=number)
        if width is not None and len(tokens) != width:
            raise MatrixTextError(f"this row has {len(tokens)} numbers, the rows above "
                                  f"{width}", line=number)
        width, last = len(tokens), number
        if not blocks:
            blocks.append([])
        numbers = [_number(t, number) for t in tokens]
        row = [value * scale for value, _ in numbers]
        if any(math.isfinite(v) and not math.isfinite(v * scale) for v, _ in numbers):
            raise MatrixTextError(f"this row times the scale {scale:g} is beyond float64",
                                  line=number)
        blocks[-1].append(row)
        decimals += [places for _, places in numbers]
    return PrintedMatrix(_stack([b for b in blocks if b], last),
                         _resolution(decimals, scale, floor=False, line=scale_line))


_ASSIGNED = re.compile(r"^(?:>>|octave:\d+>)?\s*(?P<name>[A-Za-z_]\w*(?:\(:,\s*:,\s*\d+\))?)"
                       r"\s*=\s*(?P<rest>.*?)\s*$", re.A)
_PROMPT = re.compile(r"^(?:>>|octave:\d+>)\s*", re.A)


@dataclass(frozen=True)
class _Segment:
    """One matrix of a session: its name, the 0-based index of its first line, how it was
    shown (a ``display`` ``name =`` with rows below, a ``literal`` ``name = [...]``, or a
    ``scalar`` ``name = 0.5``), and its lines (a display's rows, without the header)."""

    name: str
    start: int
    kind: Literal["display", "literal", "scalar"]
    lines: tuple[str, ...]
    body: int
    """0-based index of the first of ``lines``."""


def _literal_end(lines: Sequence[str], start: int) -> int:
    """Index of the line that closes the literal opened at ``start`` (raises if none)."""
    for end in range(start, len(lines)):
        if "]" in lines[end]:
            return end
    raise MatrixTextError("'[' without ']'", line=start + 1)


def _segments(lines: Sequence[str]) -> list[_Segment]:
    """The matrices of a session, in order: each way MATLAB and Octave print or echo an
    assignment starts one (``name =`` and its rows, ``name = [a b; c d]``, ``name = 0.5``,
    Octave's pages ``name(:,:,k) =``); a prompt or a statement that is not a matrix ends the
    display before it."""
    segments: list[_Segment] = []
    current: tuple[str, int] | None = None
    rows: list[str] = []

    def close() -> None:
        nonlocal current
        if current is not None:
            segments.append(_Segment(current[0], current[1], "display", tuple(rows),
                                     current[1] + 1))
        current = None
        rows.clear()

    k = 0
    while k < len(lines):
        line = lines[k]
        match = _ASSIGNED.match(line.strip())
        if match is None:
            if _PROMPT.match(line.strip()):
                close()
            elif current is not None:
                rows.append(line)
            k += 1
            continue
        close()
        name, rest = match.group("name"), match.group("rest")
        if not rest:
            current = (name, k)
        elif rest.startswith("["):
            end = _literal_end(lines, k)
            text = "\n".join(lines[k:end + 1])
            segments.append(_Segment(name, k, "literal", (text[text.index("["):],), k))
            k = end
        elif _NUMBER.fullmatch(rest.rstrip(";").strip()):
            segments.append(_Segment(name, k, "scalar", (rest.rstrip(";").strip(),), k))
        # else: a statement such as ``bTe = gm.getTransformWrtBase(7)``: not a matrix
        k += 1
    close()
    return _without_echoes(segments)


def _without_echoes(segments: list[_Segment]) -> list[_Segment]:
    """Drop what is shown twice: a literal or scalar echoed by MATLAB as the display that
    follows it (``>> A = [1 2]`` then ``A =``), and Octave's empty ``name =`` before the pages
    ``name(:,:,k) =`` of a 3-D array."""
    kept = []
    for k, segment in enumerate(segments):
        following = segments[k + 1] if k + 1 < len(segments) else None
        if following is not None and following.kind == "display":
            if segment.kind != "display" and following.name == segment.name:
                continue
            if (segment.kind == "display" and not any(r.strip() for r in segment.lines)
                    and following.name.startswith(segment.name + "(")):
                continue
        kept.append(segment)
    return kept


def _parse_segment(segment: _Segment, *, prefix: bool) -> PrintedMatrix:
    """The matrix of one segment; errors name the line in the whole text (and, with
    ``prefix``, the matrix)."""
    try:
        if segment.kind == "literal":
            return _literal(segment.lines[0])
        return _rows(segment.lines)
    except MatrixTextError as exc:
        where = None if exc.line is None else exc.line + segment.body
        message = str(exc).split(": ", 1)[1] if exc.line is not None else str(exc)
        if exc.line is None and segment.kind == "literal":
            where = segment.start + 1
        shown = f"{segment.name}: {message}" if prefix else message
        raise MatrixTextError(shown, line=where) from None


def parse_matrix_text(text: str) -> PrintedMatrix:
    """The one matrix MATLAB or Octave printed in ``text`` (see the module's docstring).
    Raises :class:`MatrixTextError` naming the first line that is not part of a printed
    matrix, or the names where the text holds more than one matrix.

    Parameters
    ----------
    text : str
        What MATLAB or Octave printed.

    Returns
    -------
    PrintedMatrix
        The values and the precision each was printed with.
    """
    lines = text.splitlines()
    segments = _segments(lines)
    if not segments:
        return _literal(text) if "[" in text else _rows(lines)
    if len(segments) > 1:
        names = ", ".join(f"{s.name} (line {s.start + 1})" for s in segments)
        raise MatrixTextError(f"{len(segments)} matrices here: {names}; one answer is one "
                              "matrix", line=segments[1].start + 1)
    for number, line in enumerate(lines[:segments[0].start], start=1):
        if line.strip() and not _COMMAND.match(line.strip()):
            raise MatrixTextError(f"{line.strip()[:60]!r} is not a row of numbers",
                                  line=number)
    return _parse_segment(segments[0], prefix=False)


def parse_named_matrices(text: str) -> list[tuple[str, int, PrintedMatrix]]:
    """Every matrix of a MATLAB/Octave session's text, as ``(name, line, matrix)``: each way
    MATLAB and Octave print or echo an assignment is one matrix (``name =`` and its rows,
    ``name = [a b; c d]``, ``name = 0.5``, Octave's pages ``name(:,:,k) =``), ``line`` its
    first line (1-based). A literal echoed as the display that follows it counts once. Errors
    name the line in the whole text.

    Parameters
    ----------
    text : str
        A session's text.

    Returns
    -------
    list of (str, int, PrintedMatrix)
        Each matrix's name, first line (1-based) and values.
    """
    segments = _segments(text.splitlines())
    if not segments:
        raise MatrixTextError("no 'name =' display found: paste what MATLAB printed, "
                              "e.g. 'bTe =' and its rows")
    return [(s.name, s.start + 1, _parse_segment(s, prefix=True))
            for s in segments]
