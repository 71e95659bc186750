"""Everything a report template shows, computed from the chain and q through the library's
public calls (never typed by hand, never re-derived here)."""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

import kinematics as K
from service.reports import comments
from service.reports.comments import angle, metres, scientific
from service.reports.figure import Panel, build_figure
from service.reports.filters import length, number
from service.reports.prose import math
from service.reports.tex_characters import math_characters, needs_lualatex

Paper = Literal["a4", "letter"]
SAMPLE_RATE = 0.1  # rad/s or m/s of every joint in the sample twist
FD_TOLERANCE = 1e-7  # per metre of reach: central differences of step 1e-6 are ~1e-10 · reach
JACOBIAN_BLOCK = 8  # columns of a Jacobian table on one line of the page
_MATH_NAME = re.compile(r"[A-Za-z0-9]{1,4}")


@dataclass(frozen=True)
class ReportInput:
    """What to report on: a chain, q, the frame pair of the frame-to-frame transform, the
    cover (title, author, group, date, paper), and a student's answers to check."""

    chain: K.Chain
    q: np.ndarray
    frame: str | int | None = None  # c in aTc; default "3"
    wrt: str | int | None = None  # a in aTc; default "5"
    title: str | None = None
    author: str | None = None
    group: str | None = None
    date: str | None = None
    paper: Paper = "a4"
    answers: tuple[K.Answer, ...] = ()  # a student's answers, checked in a section of their own


def frame_label(chain: K.Chain, index: int) -> str:
    """'the base frame' or 'frame 3'."""
    return "the base frame" if index == 0 else f"frame {chain.frame_names[index]}"


def math_labels(chain: K.Chain) -> list[str]:
    """The symbol of each frame in formulas: its name where that is 1-4 letters or digits
    and unique, else its index (the nomenclature table gives the key). The base is 'b' and
    the last frame 'e', as the assignment writes bTe."""
    names = list(chain.frame_names)
    labels = [name if _MATH_NAME.fullmatch(name) else str(k) for k, name in enumerate(names)]
    labels[0], labels[-1] = "b", "e"
    if len(set(labels)) != len(labels):
        labels = ["b", *(str(k) for k in range(1, len(names) - 1)), "e"]
    return labels


def default_pair(chain: K.Chain) -> tuple[int, int]:
    """(c, a) of the frame-to-frame transform: the assignment's 5T3 where the chain has those
    frames, else the first link frame with respect to the last one."""
    names = chain.frame_names
    if "3" in names and "5" in names:
        return names.index("3"), names.index("5")
    return min(1, chain.n_links), chain.n_links


def joint_axis(chain: K.Chain, j: int) -> str | None:
    """Joint j's axis (z of frame j) in frame j-1, e.g. '$+y$ of frame 1'; None when fixed."""
    if chain.joint_types[j - 1] is K.JointType.FIXED:
        return None
    column = chain.zero_transforms[j - 1][:3, 2]
    aligned = comments.aligned_axis(column)
    if aligned is not None:
        sign = "+" if aligned[1] else "-"
        return f"{math(sign + comments.AXES[aligned[0]])} of {frame_label(chain, j - 1)}"
    return f"{comments.vector_text(column)} in {frame_label(chain, j - 1)}"


def _links(chain: K.Chain, q: np.ndarray, kin: K.Kinematics, labels: list[str]
           ) -> list[dict[str, Any]]:
    names = list(chain.frame_names)
    q_of = {link: float(q[col]) for col, link in enumerate(chain.moving_links)}
    links = []
    for j in range(1, chain.n_links + 1):
        joint = chain.joint_types[j - 1]
        value = q_of.get(j)
        zero, updated = chain.zero_transforms[j - 1], kin.link_transforms[j - 1]
        links.append({
            "index": j, "name": names[j], "parent": names[j - 1],
            "label": labels[j], "parent_label": labels[j - 1],
            "joint": joint.value, "code": joint.course_code, "axis": joint_axis(chain, j),
            "column": None if value is None else chain.moving_links.index(j) + 1,
            "q_text": None if value is None else (
                angle(value) if joint is K.JointType.REVOLUTE else metres(value)),
            "zero": zero.tolist(), "updated": updated.tolist(),
            "sentences": comments.axis_sentences(zero, f"frame {names[j]}",
                                                 frame_label(chain, j - 1)),
            "motion": comments.link_motion(joint, j, zero, updated, value),
        })
    return links


def _jacobian(chain: K.Chain, q: np.ndarray, kin: K.Kinematics) -> dict[str, Any]:
    J = kin.jacobian()
    fd_error = float(np.abs(J - K.numerical_jacobian(chain, q)).max())
    reach = K.reach(chain, q)
    tolerance = FD_TOLERANCE * max(1.0, reach)
    at_q = K.analyze(chain, q)
    at_zero = K.analyze(chain, np.zeros(chain.dof))
    assert isinstance(at_q, K.Analysis) and isinstance(at_zero, K.Analysis)
    qdot = np.full(chain.dof, SAMPLE_RATE)
    columns = list(range(chain.dof))
    return {
        "matrix": J.tolist(),
        "rows": list(K.row_labels()),
        "columns": list(chain.joint_names),
        "blocks": [columns[i:i + JACOBIAN_BLOCK] for i in range(0, chain.dof, JACOBIAN_BLOCK)],
        "fd_error_text": scientific(fd_error),
        "fd_tolerance_text": scientific(tolerance), "reach_text": length(reach),
        "fd_pass": fd_error <= tolerance,
        "column_sentences": comments.column_sentences(chain, J),
        "analysis_sentences": comments.analysis_sentences(at_q, f"at {math('q')}"),
        "zero_sentences": comments.analysis_sentences(at_zero, "at the zero configuration"),
        "sample_rate": number(SAMPLE_RATE, 1),
        "sample_twist": K.twist(chain, q, qdot).tolist(),
    }


def _pair(chain: K.Chain, kin: K.Kinematics, c: int, a: int, labels: list[str]
          ) -> dict[str, Any]:
    """aTc, and the check bTa · aTc = bTc."""
    T = kin.transform(c, a)
    residual = float(np.abs(kin.pose(a) @ T - kin.pose(c)).max())
    return {"frame": chain.frame_names[c], "wrt": chain.frame_names[a],
            "frame_label": labels[c], "wrt_label": labels[a], "wrt_is_base": a == 0,
            "T": T.tolist(), "check_residual": scientific(residual),
            "sentences": comments.pose_sentences(T, frame_label(chain, c), frame_label(chain, a))}


class UnprintableCharacterError(ValueError):
    """The user's text holds a control character (or a lone surrogate): no format prints it."""

    def __init__(self, character: str, field: str) -> None:
        self.character, self.field = character, field
        super().__init__(f"the character U+{ord(character):04X} in {field} is a control "
                         "character, which a report cannot print; remove it")


_LINE_BREAKS = frozenset("\t\n\r")  # printed as spaces


def check_printable(fields: dict[str, str]) -> None:
    """Raise :class:`UnprintableCharacterError` for the first control character or lone
    surrogate (Unicode categories Cc, Cs) in ``fields`` (name -> the user's text)."""
    for field, text in fields.items():
        for character in text:
            if character not in _LINE_BREAKS and unicodedata.category(character) in ("Cc", "Cs"):
                raise UnprintableCharacterError(character, field)


def user_text(request: ReportInput) -> dict[str, str]:
    """The user's own text in the report, by field (to name it in an error)."""
    fields = {name: value for name, value in (("title", request.title),
                                              ("author", request.author),
                                              ("group", request.group),
                                              ("date", request.date)) if value}
    fields["chain name"] = request.chain.name or ""
    for k, name in enumerate(request.chain.frame_names):
        fields[f"the name of frame {k}"] = name
    for i, answer in enumerate(request.answers, start=1):
        fields[f"the name of answer {i}"] = answer.name
    return fields


def build_context(request: ReportInput) -> dict[str, Any]:
    """The template context. Matrices are nested lists of floats; text is not yet escaped.
    Text that no format can print is refused first (:class:`UnprintableCharacterError`)."""
    check_printable(user_text(request))
    chain = request.chain
    q = K.check_chain_configuration(chain, request.q)
    if q.ndim != 1:
        raise K.JointCountError("a report takes one configuration", expected=chain.dof,
                                got=q.shape)
    c_default, a_default = default_pair(chain)
    c = c_default if request.frame is None else chain.frame_index(request.frame)
    a = a_default if request.wrt is None else chain.frame_index(request.wrt)
    kin = K.forward_kinematics(chain, q, jacobian_of=chain.n_links)
    zero = K.forward_kinematics(chain, np.zeros(chain.dof))
    names = list(chain.frame_names)
    labels = math_labels(chain)
    bTe = kin.pose(chain.n_links)
    rotation_error = float(np.abs(bTe[:3, :3].T @ bTe[:3, :3] - np.eye(3)).max())
    figures: dict[str, list[Panel]] = {
        "zero": build_figure(zero.base_transforms, labels),
        "q": build_figure(kin.base_transforms, labels),
    }
    texts = list(user_text(request).values())
    lualatex_only = needs_lualatex(texts)
    return {
        "math_characters": math_characters(texts),
        "lualatex_only": None if lualatex_only is None else
        f"U+{ord(lualatex_only):04X} {unicodedata.name(lualatex_only, 'unnamed character')}",
        "title": request.title or chain.name or "Serial manipulator",
        "author": request.author, "group": request.group, "date": request.date,
        "paper": request.paper,
        "n_links": chain.n_links, "dof": chain.dof,
        "base": names[0], "end": names[-1],
        "frames": [{"index": k, "name": name, "label": labels[k]}
                   for k, name in enumerate(names)],
        "long_names": any(labels[k] != name for k, name in enumerate(names)
                          if 0 < k < len(names) - 1),
        "links": _links(chain, q, kin, labels),
        "has_fixed": K.JointType.FIXED in chain.joint_types,
        "q": [float(v) for v in q],
        "bTe": bTe.tolist(),
        "bTe_sentences": comments.pose_sentences(bTe, frame_label(chain, chain.n_links),
                                                 "the base frame"),
        "bTe_rotation_error": scientific(rotation_error),
        "pair": _pair(chain, kin, c, a, labels),
        "jacobian": _jacobian(chain, q, kin),
        "figures": figures,
        "checks": [{"name": verdict.name, "correct": verdict.correct,
                    "sentences": comments.check_sentences(verdict)}
                   for verdict in K.check_answers(chain, q, list(request.answers))],
    }
