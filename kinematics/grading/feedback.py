"""A class's results as files: each student's feedback page (Markdown, or PDF through Typst)
and the class's CSV (a row a submission, a column a method, the codes in each cell)."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .diagnosis import METHODS, MethodGrade
from .driver import matlab_setup
from .grader import Grade

__all__ = ["csv_rows", "markdown", "typst_source", "write_csv", "write_feedback"]

_VERDICT_WORDS = {"correct": "right", "wrong": "wrong", "error": "stopped by an error",
                  "missing": "not handed in"}


def _matrix(M: np.ndarray | None) -> str:
    if M is None:
        return "(no matrix)"
    M = np.atleast_2d(M)
    if M.ndim > 2:
        return "\n\n".join(f"(:,:,{k + 1})\n{_matrix(M[:, :, k])}" for k in range(M.shape[2]))
    return "\n".join(" ".join(f"{v:9.4f}" for v in row) for row in M)


def _method_lines(m: MethodGrade) -> list[str]:
    lines = [f"## {m.method}: {_VERDICT_WORDS[m.verdict]}", ""]
    lines += [f"- **{d.code}**: {d.message}" for d in m.diagnoses]
    if m.shown is not None:
        lines += ["", f"Shown by {m.shown_on}. To see it yourself:", "", "```matlab",
                  matlab_setup(m.shown.run), "```", ""]
        if m.shown.expected is not None or m.shown.got is not None:
            lines += ["Expected:", "", "```", _matrix(m.shown.expected), "```", "",
                      "Got:", "", "```", _matrix(m.shown.got), "```"]
    return [*lines, ""]


def markdown(grade: Grade) -> str:
    """The student's page: the verdict, then every method's verdict, the mistake in a
    sentence, where it shows, expected against got."""
    lines = [f"# {grade.submission}: {_VERDICT_WORDS[grade.verdict]}", ""]
    if grade.error is not None:
        where = f" ({grade.error.file}, line {grade.error.line})" if grade.error.file else ""
        lines += [f"Octave{where}: {grade.error.message}", ""]
    for method in grade.methods:
        lines += _method_lines(method)
    return "\n".join(lines)


def _typst_text(text: str) -> str:
    return "".join("\\" + c if c in "\\#$*_`@<>[]~/=-+'\"" else c for c in text)


def typst_source(grade: Grade) -> str:
    """The page as Typst: the same parts as :func:`markdown`, the matrices as raw blocks."""
    parts = [f"= {_typst_text(grade.submission)}: {_VERDICT_WORDS[grade.verdict]}\n"]
    if grade.error is not None:
        parts.append(f"Octave: {_typst_text(grade.error.message)}\n")
    for m in grade.methods:
        parts.append(f"== {m.method}: {_VERDICT_WORDS[m.verdict]}\n")
        parts += [f"- *{_typst_text(d.code)}*: {_typst_text(d.message)}" for d in m.diagnoses]
        if m.shown is not None:
            parts.append(f"\nShown by {_typst_text(m.shown_on)}. To see it yourself:\n"
                         f"```matlab\n{matlab_setup(m.shown.run)}\n```\n")
            for label, M in (("Expected", m.shown.expected), ("Got", m.shown.got)):
                if M is not None:
                    raw = _matrix(M).replace("`", "'")
                    parts.append(f"{label}:\n```\n{raw}\n```\n")
    return "#set page(paper: \"a4\")\n#set text(size: 10pt)\n" + "\n".join(parts)


def write_feedback(grades: Sequence[Grade], folder: Path, fmt: str = "md") -> list[Path]:
    """Each student's page in ``folder`` as ``<submission>.md`` or ``.pdf``."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for grade in grades:
        path = folder / f"{grade.submission}.{fmt}"
        if fmt == "pdf":
            import typst

            path.write_bytes(typst.compile(typst_source(grade).encode()))
        else:
            path.write_text(markdown(grade))
        written.append(path)
    return written


def csv_rows(grades: Sequence[Grade]) -> list[list[str]]:
    """The header, then a row a submission: its verdict, each method's verdict and codes,
    the error."""
    header = ["submission", "verdict", *(method for _, method in METHODS), "error"]
    rows = [header]
    for grade in grades:
        cells = [" ".join([m.verdict, *(d.code for d in m.diagnoses)]) for m in grade.methods]
        error = "" if grade.error is None else grade.error.message
        rows.append([grade.submission, grade.verdict, *cells, error])
    return rows


def write_csv(grades: Sequence[Grade], path: Path) -> None:
    """The class's CSV at ``path``."""
    with path.open("w", newline="") as stream:
        csv.writer(stream).writerows(csv_rows(grades))
