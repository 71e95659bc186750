"""A student's answers from a file, for ``kinematics-report --check``.

- JSON: ``{"answers": [...]}`` or the list alone, each answer as ``POST /v1/check`` takes it.
- Text: a MATLAB/Octave session as it printed, each matrix under its ``name =`` line. The
  name says what the matrix is, in the course's notation:

  ========================  =============================================
  ``bTe``, ``bT3``, ``T53``  a transform aTc (a, c: one-character frames)
  ``T_5_3``                  the same with any frame names: 5T3
  ``T_1_2_0``, ``1T2_0``     a link transform at the zero configuration
  ``J``, ``J_e``, ``J3``     the Jacobian of the last frame, of e, of 3
  ``iTj(:,:,3)``             link 3's transform iTj(q) (``iTj_0``: at zero)
  ========================  =============================================

  A transform between consecutive frames at q is also that link's iTj(q). ``ans =`` (MATLAB's
  name for an unnamed result) is read from the expression echoed on the line before it:
  ``gm.getTransformWrtBase(3)`` is bT3, ``gm.getToolTransformWrtBase()`` bTt, ``km.J`` J,
  ``km.getJacobianOfLinkWrtBase(3)`` J3, ``gm.iTj(:,:,3)`` link 3's iTj(q), a name of the
  table that name.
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
_PAGE = re.compile(r"^(?P<name>iTj(?P<zero>_0)?)\(:,\s*:,\s*(?P<link>\d+)\)$", re.A)
_PROMPT = re.compile(r"^(?:>>|octave:\d+>)\s*", re.A)
_EXPRESSIONS = (  # what MATLAB echoes before ``ans =``, and the name it stands for
    (re.compile(r"getTransformWrtBase\(\s*(?:\w+\s*,\s*)?(?P<k>\w+)\s*\)", re.A), "T_b_{k}"),
    (re.compile(r"getToolTransformWrtBase\(\s*(?:\w+\s*)?\)", re.A), "T_b_t"),
    (re.compile(r"getJacobianOfLinkWrtBase\(\s*(?:\w+\s*,\s*)?(?P<k>\w+)\s*\)", re.A), "J_{k}"),
    (re.compile(r"^\w+\.J$", re.A), "J"),
    (re.compile(r"^(?:\w+\.)?(?P<page>iTj(?:_0)?\(:,\s*:,\s*\d+\))$", re.A), "{page}"),
    (re.compile(r"^(?P<bare>[A-Za-z_]\w*)$", re.A), "{bare}"),
)
NAMING = ("name matrices bTe (aTc), T_5_3 (5T3), T_1_2_0 (1T2 at the zero configuration) or "
          "J (J_e, J3: the Jacobian of that frame)")


class AnswersFileError(ValueError):
    """A file of answers that cannot be read, with the line at fault where there is one."""


def answer_from_name(name: str, value: K.PrintedMatrix, chain: K.Chain, line: int
                     ) -> K.Answer:
    """What a matrix named ``name`` answers (see the module's table)."""
    page = _PAGE.match(name)
    if page:
        link = int(page.group("link"))
        return K.Answer(name, "link_transform", value, link=link,
                        at="zero" if page.group("zero") else "q")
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
    from service.api.errors import RequestError, message
    from service.api.schemas import AnswerSpec

    items = data.get("answers") if isinstance(data, dict) else data
    try:
        specs = TypeAdapter(list[AnswerSpec]).validate_python(items)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise AnswersFileError(f"{path}: answers.{where}: {message(first)}") from exc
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
    lines = text.splitlines()
    return [answer_from_name(_ans_named(lines, line) if name == "ans" else name, value,
                             chain, line)
            for name, line, value in named]


def _ans_named(lines: list[str], line: int) -> str:
    """The name ``ans =`` at ``line`` (1-based) stands for: that of the expression MATLAB
    echoed on the line before it (see the module's docstring)."""
    before = next((text.strip() for text in reversed(lines[:line - 1]) if text.strip()), "")
    expression = _PROMPT.sub("", before).rstrip(";").strip()
    for pattern, name in _EXPRESSIONS:
        match = pattern.search(expression)
        if match and (name != "{bare}" or match.group("bare") != "ans"):
            return name.format(**match.groupdict())
    shown = f"the line before is {expression[:60]!r}" if expression else "no line before it"
    raise AnswersFileError(f"line {line}: 'ans' is MATLAB's name for an unnamed result and "
                           f"{shown}, not an expression this check reads: assign the result "
                           f"a name ({NAMING})")
