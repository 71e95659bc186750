"""A student's answers from a file, for ``kinematics-report --check``.

- JSON: ``{"answers": [...]}`` or the list alone, each answer as ``POST /v1/check`` takes it.
- Text: a MATLAB/Octave session as it printed, each matrix under its ``name =`` line. The
  name says what the matrix is, in the course's notation:

  ========================  =============================================
  ``bTe``, ``bT3``, ``T53``  a transform aTc (a, c: one-character frames)
  ``T_5_3``                  the same with any frame names: 5T3
  ``T_1_2_0``, ``1T2_0``     a link transform at the zero configuration
  ``J``, ``J_e``, ``J3``     the Jacobian of the last frame, of e, of 3
  ========================  =============================================

  A transform between consecutive frames at q is also that link's iTj(q).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import kinematics as K

_JACOBIAN = re.compile(r"^J(?:_?(?P<frame>[A-Za-z0-9]+))?$")
_TRANSFORM = re.compile(r"^(?:T_(?P<a>[^_]+)_(?P<c>[^_]+)|(?P<a1>[A-Za-z0-9])T(?P<c1>[A-Za-z0-9]+?)"
                        r"|T(?P<a2>[A-Za-z0-9])(?P<c2>[A-Za-z0-9]))(?P<zero>_0)?$")
NAMING = ("name matrices bTe (aTc), T_5_3 (5T3), T_1_2_0 (1T2 at the zero configuration) or "
          "J (J_e, J3: the Jacobian of that frame)")


class AnswersFileError(ValueError):
    """A file of answers that cannot be read, with the line at fault where there is one."""


def answer_from_name(name: str, value: K.PrintedMatrix, chain: K.Chain, line: int
                     ) -> K.Answer:
    """What a matrix named ``name`` answers (see the module's table)."""
    jacobian = _JACOBIAN.match(name)
    if jacobian:
        return K.Answer(name, "jacobian", value, frame=jacobian.group("frame"))
    match = _TRANSFORM.match(name)
    if match is None:
        raise AnswersFileError(f"line {line}: {name!r}: not a name this check reads; {NAMING}")
    a = match.group("a") or match.group("a1") or match.group("a2")
    c = match.group("c") or match.group("c1") or match.group("c2")
    if match.group("zero") is None:
        return K.Answer(name, "transform", value, frame=c, wrt=a)
    try:
        i, j = chain.frame_index(a), chain.frame_index(c)
    except K.UnknownFrameError as exc:
        raise AnswersFileError(f"line {line}: {name}: {exc}") from exc
    if j != i + 1:
        raise AnswersFileError(f"line {line}: {name}: a link transform at the zero "
                               "configuration is between consecutive frames (iTj_0, j = i + 1)")
    return K.Answer(name, "link_transform", value, link=j, at="zero")


def _json_answers(data: Any, path: str) -> list[K.Answer]:
    from pydantic import TypeAdapter, ValidationError

    from service.api.check import answer_from
    from service.api.errors import RequestError
    from service.api.schemas import AnswerSpec

    items = data.get("answers") if isinstance(data, dict) else data
    try:
        specs = TypeAdapter(list[AnswerSpec]).validate_python(items)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise AnswersFileError(f"{path}: answers.{where}: {first['msg']}") from exc
    try:
        return [answer_from(spec, i) for i, spec in enumerate(specs)]
    except RequestError as exc:
        raise AnswersFileError(f"{path}: answers.{'.'.join(map(str, exc.loc[2:]))}: "
                               f"{exc.msg}") from exc


def load_answers(path: str, chain: K.Chain) -> list[K.Answer]:
    """The answers in the file at ``path``: JSON if it parses as JSON, else MATLAB text."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise AnswersFileError(f"{path}: {exc}") from exc
    try:
        data = json.loads(text)
    except json.JSONDecodeError:
        data = None
    if data is not None:
        return _json_answers(data, path)
    try:
        named = K.parse_named_matrices(text)
    except K.MatrixTextError as exc:
        raise AnswersFileError(f"{path}: {exc}") from exc
    return [answer_from_name(name, value, chain, line) for name, line, value in named]
