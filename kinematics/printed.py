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

import numpy as np

from .exceptions import MatrixTextError

__all__ = ["PrintedMatrix", "parse_matrix_text", "parse_named_matrices",
           "printed_matrix"]

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:Inf|NaN)", re.I)
_NAME = re.compile(r"^[A-Za-z_]\w*\s*=\s*$")
_COLUMNS = re.compile(r"^Columns?\s+\d+(?:\s*(?:through|to|and|:)\s*\d+)?\s*:?$", re.I)
_SCALE = re.compile(r"^([+-]?\d+(?:\.\d*)?[eE][+-]?\d+)\s*\*$")
_COMMAND = re.compile(r"^(?:>>|octave:\d+>)|^format(?:\s+\w+)*\s*;?$", re.I)
DEFAULT_DECIMALS = 4
"""The course prints 4 decimals: the coarsest precision assumed where no exponent or scale
says otherwise."""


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


def _resolution(decimals: Sequence[int | None], scale: float, *, floor: bool) -> float:
    """Half a unit in the finest decimal shown, times the scale; with ``floor``, at least
    :data:`DEFAULT_DECIMALS` decimals."""
    shown = [d for d in decimals if d is not None]
    finest = max(shown, default=DEFAULT_DECIMALS)
    if floor:
        finest = max(finest, DEFAULT_DECIMALS)
    return 0.5 * 10.0 ** (-finest) * abs(scale)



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
        rows.append([float(t) for t in tokens])
        decimals += [_decimals(t) for t in tokens]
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


def parse_matrix_text(text: str) -> PrintedMatrix:
    """The matrix MATLAB or Octave printed in ``text`` (see the module's docstring). Raises
    :class:`MatrixTextError` naming the first line that is not part of a printed matrix.

    Parameters
    ----------
    text : str
        What MATLAB or Octave printed.

    Returns
    -------
    PrintedMatrix
        The values and the precision each was printed with.
    """
    if "[" in text:
        return _literal(text)
    blocks: list[list[list[float]]] = []
    decimals: list[int | None] = []
    scale, width, last = 1.0, None, None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or _NAME.match(line) or _COMMAND.match(line):
            continue
        if _COLUMNS.match(line):
            blocks.append([])
            width = None
            continue
        scaled = _SCALE.match(line)
        if scaled:
            scale = float(scaled.group(1))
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
        blocks[-1].append([float(t) * scale for t in tokens])
        decimals += [_decimals(t) for t in tokens]
    return PrintedMatrix(_stack([b for b in blocks if b], last),
                         _resolution(decimals, scale, floor=False))


_ASSIGNED = re.compile(r"^\s*(?:>>\s*)?([A-Za-z_]\w*)\s*=\s*$")


def parse_named_matrices(text: str) -> list[tuple[str, int, PrintedMatrix]]:
    """Every matrix of a MATLAB/Octave session's text, as ``(name, line, matrix)``: each
    display ``name =`` starts one (``line`` is that line, 1-based). Errors name the line in
    the whole text.

    Parameters
    ----------
    text : str
        A session's text.

    Returns
    -------
    list of (str, int, PrintedMatrix)
        Each matrix's name, first line (1-based) and values.
    """
    lines = text.splitlines()
    starts = [(number, match.group(1)) for number, line in enumerate(lines, start=1)
              if (match := _ASSIGNED.match(line))]
    if not starts:
        raise MatrixTextError("no 'name =' display found: paste what MATLAB printed, "
                              "e.g. 'bTe =' and its rows")
    found = []
    for k, (number, name) in enumerate(starts):
        end = starts[k + 1][0] - 1 if k + 1 < len(starts) else len(lines)
        block = "\n".join(lines[number:end])
        try:
            found.append((name, number, parse_matrix_text(block)))
        except MatrixTextError as exc:
            where = None if exc.line is None else exc.line + number
            message = str(exc).split(": ", 1)[1] if exc.line is not None else str(exc)
            raise MatrixTextError(f"{name}: {message}", line=where) from None
    return found
