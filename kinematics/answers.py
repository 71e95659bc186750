"""Check a student's answers (transforms, link transforms, Jacobians) against the model's,
and name the mistake that explains a wrong one.

A wrong answer is held against the mistakes students make, in a fixed order (:data:`MISTAKES`);
the first whose result equals the answer within the answer's printed precision is the
diagnosis. Mistakes of one joint or link are tried joint by joint and name it. Each
mistake's matrices are computed here from its definition (link transforms, their product,
the Jacobian's columns), not by the compiled kernel, so a mistake is exactly what it says.

Units: metres and radians; Jacobians are geometric, angular rows first, on the base axes
(the course's convention).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from .chain import Chain, JointType
from .exceptions import AnswerError, KinematicsError
from .forward import check_chain_configuration, jacobian, link_transforms, transform
from .printed import PrintedMatrix
from .transforms import rotation_z, transform_from

__all__ = ["MISTAKES", "Answer", "Diagnosis", "Verdict", "check_answer",
           "check_answers", "explanations"]

AnswerKind = Literal["transform", "link_transform", "jacobian"]
RELATIVE = 1e-9
"""Relative part of the tolerance, beside the printed precision (rounding of long formats)."""


@dataclass(frozen=True)
class Answer:
    """One answer: a ``transform`` aTc (``frame`` c, ``wrt`` a, default the base), a
    ``link_transform`` iTj of ``link`` j (1-based) at ``at`` = ``"zero"`` or ``"q"``, or a
    ``jacobian`` of ``frame`` (default the last)."""

    name: str
    kind: AnswerKind
    value: PrintedMatrix
    frame: str | int | None = None
    wrt: str | int | None = None
    link: int | None = None
    at: Literal["zero", "q"] = "q"


@dataclass(frozen=True)
class Diagnosis:
    """The mistake that explains a wrong answer: a stable ``code``, a sentence, and the joint
    (its name), link (1-based) or frame it concerns where it concerns one."""

    code: str
    message: str
    joint: str | None = None
    link: int | None = None
    frame: str | None = None


@dataclass(frozen=True)
class Verdict:
    """``correct`` when every entry is within ``tolerance`` (printed precision, plus
    :data:`RELATIVE` of the entry) of the model's ``expected``; else the entries that differ
    (row, column, 0-based) and a ``diagnosis`` (None: no listed mistake explains it)."""

    name: str
    correct: bool
    expected: np.ndarray
    max_difference: float
    tolerance: float
    differing: list[tuple[int, int]] = field(default_factory=list)
    diagnosis: Diagnosis | None = None


@dataclass(frozen=True)
class _Problem:
    chain: Chain
    q: np.ndarray
    answer: Answer
    frame: int  # c of aTc, or the Jacobian's frame (index)
    wrt: int  # a of aTc (index)


Candidate = tuple[np.ndarray, Diagnosis]
Mistake = Callable[[_Problem], Iterator[Candidate]]


# ---- the model computed from the definitions ------------------------------------------------

def _joint_motion(kind: JointType, value: float) -> np.ndarray:
    if kind is JointType.REVOLUTE:
        return transform_from(rotation_z(value), np.zeros(3))
    if kind is JointType.PRISMATIC:
        return transform_from(np.eye(3), [0.0, 0.0, value])
    return np.eye(4)


def _links(chain: Chain, q: np.ndarray, *, left: frozenset[int] = frozenset(),
           types: dict[int, JointType] | None = None) -> list[np.ndarray]:
    """Link transforms ``iTj_0 · M(q_j)``; links in ``left`` as ``M(q_j) · iTj_0``; joint types
    replaced by ``types`` (link -> type) where given."""
    column = {link: k for k, link in enumerate(chain.moving_links)}
    out = []
    for j, (T0, kind) in enumerate(zip(chain.zero_transforms, chain.joint_types, strict=True),
                                   start=1):
        kind = (types or {}).get(j, kind)
        motion = _joint_motion(kind, float(q[column[j]])) if j in column else np.eye(4)
        out.append(motion @ T0 if j in left else T0 @ motion)
    return out


def _poses(links: list[np.ndarray], *, reverse: bool = False) -> np.ndarray:
    """Base poses of frames 0..n: ``bT1 · 1T2 · …``, or the product taken right to left."""
    poses = [np.eye(4)]
    for A in links:
        poses.append(A @ poses[-1] if reverse else poses[-1] @ A)
    return np.array(poses)


def _frame_to_frame(poses: np.ndarray, c: int, a: int) -> np.ndarray:
    R, p = poses[a][:3, :3], poses[a][:3, 3]
    inverse = np.eye(4)
    inverse[:3, :3], inverse[:3, 3] = R.T, -R.T @ p
    relative: np.ndarray = inverse @ poses[c]
    return relative


def _geometric_jacobian(chain: Chain, poses: np.ndarray, k: int,
                        types: dict[int, JointType] | None = None) -> np.ndarray:
    """Columns ``[z_j; z_j × (r_k - r_j)]`` (revolute) or ``[0; z_j]`` (prismatic) for the
    moving joints up to frame k, zero after it; base axes, angular rows first."""
    J = np.zeros((6, chain.dof))
    for col, j in enumerate(chain.moving_links):
        if j > k:
            continue
        z, r = poses[j][:3, 2], poses[j][:3, 3]
        if (types or {}).get(j, chain.joint_types[j - 1]) is JointType.REVOLUTE:
            J[:3, col], J[3:, col] = z, np.cross(z, poses[k][:3, 3] - r)
        else:
            J[3:, col] = z
    return J


def _result(problem: _Problem, q: np.ndarray, *, left: frozenset[int] = frozenset(),
            types: dict[int, JointType] | None = None, reverse: bool = False) -> np.ndarray:
    """What the asked quantity would be with these mistakes in the computation."""
    chain, answer = problem.chain, problem.answer
    links = _links(chain, q, left=left, types=types)
    if answer.kind == "link_transform":
        assert answer.link is not None
        return links[answer.link - 1]
    poses = _poses(links, reverse=reverse)
    if answer.kind == "transform":
        return _frame_to_frame(poses, problem.frame, problem.wrt)
    return _geometric_jacobian(chain, poses, problem.frame, types)


def _q(problem: _Problem) -> np.ndarray:
    return problem.q if problem.answer.at == "q" else np.zeros(problem.chain.dof)


# ---- the mistakes, in the order they are tried ----------------------------------------------

def _transposed_rotation(p: _Problem) -> Iterator[Candidate]:
    if p.answer.kind != "jacobian":
        T = _result(p, _q(p)).copy()
        T[:3, :3] = T[:3, :3].T
        yield T, Diagnosis("transposed_rotation", "the rotation block is transposed: its "
                           "rows are the axes that should be its columns")


def _inverse(p: _Problem) -> Iterator[Candidate]:
    if p.answer.kind != "jacobian":
        yield np.linalg.inv(_result(p, _q(p))), Diagnosis(
            "inverse", "this is the inverse transform: the pose of the reference frame in "
            "the frame asked for (cTa for aTc)")


def _unit_slip(code: str, convert: Callable[[np.ndarray], np.ndarray], message: str
               ) -> Mistake:
    def mistake(p: _Problem) -> Iterator[Candidate]:
        revolute = p.chain.revolute_mask
        if p.answer.at == "q" and revolute.any():
            q = p.q.copy()
            q[revolute] = convert(q[revolute])
            yield _result(p, q), Diagnosis(code, message)
    return mistake


def _q_on_wrong_side(p: _Problem) -> Iterator[Candidate]:
    message = ("the joint motion is multiplied on the left, Rz(q)·iTj_0 (Tz for prismatic "
               "joints), instead of on the right, iTj_0·Rz(q)")
    moving = p.chain.moving_links
    yield _result(p, _q(p), left=frozenset(moving)), Diagnosis("q_on_wrong_side", message)
    for j in moving:
        yield _result(p, _q(p), left=frozenset([j])), Diagnosis(
            "q_on_wrong_side", f"{message}, in link {j}", link=j,
            joint=p.chain.joint_names[moving.index(j)])


def _prismatic_along_parent_axis(p: _Problem) -> Iterator[Candidate]:
    prismatic = frozenset(j for j in p.chain.moving_links
                          if p.chain.joint_types[j - 1] is JointType.PRISMATIC)
    if prismatic:
        yield _result(p, _q(p), left=prismatic), Diagnosis(
            "prismatic_along_parent_axis", "a prismatic joint moves its frame along the "
            "parent frame's z, Tz(q)·iTj_0, instead of along its own, iTj_0·Tz(q)")


def _joint_type(p: _Problem) -> Iterator[Candidate]:
    for col, j in enumerate(p.chain.moving_links):
        kind = p.chain.joint_types[j - 1]
        other = JointType.PRISMATIC if kind is JointType.REVOLUTE else JointType.REVOLUTE
        name = p.chain.joint_names[col]
        yield _result(p, _q(p), types={j: other}), Diagnosis(
            "joint_type", f"joint {name} is treated as {other.value}; it is {kind.value}",
            joint=name, link=j)
    for kind, other in ((JointType.PRISMATIC, JointType.REVOLUTE),
                        (JointType.REVOLUTE, JointType.PRISMATIC)):
        links = [j for j in p.chain.moving_links if p.chain.joint_types[j - 1] is kind]
        if len(links) > 1:
            yield _result(p, _q(p), types=dict.fromkeys(links, other)), Diagnosis(
                "joint_type", f"every {kind.value} joint is treated as {other.value}")


def _joint_sign(p: _Problem) -> Iterator[Candidate]:
    for col, name in enumerate(p.chain.joint_names):
        q = _q(p).copy()
        if q[col] == 0.0:
            continue
        q[col] = -q[col]
        yield _result(p, q), Diagnosis(
            "joint_sign", f"joint {name} is turned the wrong way: this is the answer for "
            f"q{col + 1} = {q[col]:.4g}", joint=name, link=p.chain.moving_links[col])
    revolute = p.chain.revolute_mask
    if np.count_nonzero(_q(p)[revolute]) > 1:
        q = _q(p).copy()
        q[revolute] = -q[revolute]
        yield _result(p, q), Diagnosis(
            "joint_sign", "every revolute joint is turned the wrong way, Rz(-q) for Rz(q): "
            "the sines' signs are swapped")


def _reversed_product(p: _Problem) -> Iterator[Candidate]:
    if p.answer.kind != "link_transform":
        yield _result(p, _q(p), reverse=True), Diagnosis(
            "reversed_product", "the link transforms are multiplied in the reverse order "
            "(… · 1T2 · bT1 instead of bT1 · 1T2 · …)")


def _rows_swapped(p: _Problem) -> Iterator[Candidate]:
    if p.answer.kind == "jacobian":
        J = _result(p, p.q)
        yield np.vstack([J[3:], J[:3]]), Diagnosis(
            "rows_swapped", "the angular and linear rows are swapped: [v; ω] instead of "
            "[ω; v]")


def _wrong_projection(p: _Problem) -> Iterator[Candidate]:
    if p.answer.kind == "jacobian":
        R = _poses(_links(p.chain, p.q))[p.frame][:3, :3]
        J = _result(p, p.q)
        frame = p.chain.frame_names[p.frame]
        yield np.vstack([R.T @ J[:3], R.T @ J[3:]]), Diagnosis(
            "wrong_projection", f"the Jacobian is projected on the axes of frame {frame} "
            "instead of the base's", frame=frame)


def _column_sign(p: _Problem) -> Iterator[Candidate]:
    if p.answer.kind == "jacobian":
        J = _result(p, p.q)
        for col, name in enumerate(p.chain.joint_names):
            if np.any(J[:, col]):
                wrong = J.copy()
                wrong[:, col] = -wrong[:, col]
                yield wrong, Diagnosis("column_sign", f"column {col + 1} (joint {name}) has "
                                       "the wrong sign", joint=name,
                                       link=p.chain.moving_links[col])


def _columns_permuted(p: _Problem) -> Iterator[Candidate]:
    """The answer's columns are the right ones in another order (each matched once)."""
    if p.answer.kind != "jacobian" or p.answer.value.values.shape != (6, p.chain.dof):
        return
    J, given = _result(p, p.q), p.answer.value.values
    tolerance = _tolerances(p.answer.value, J)
    order: list[int] = []
    for col in range(J.shape[1]):
        match = next((k for k in range(J.shape[1]) if k not in order
                      and np.all(np.abs(given[:, col] - J[:, k]) <= tolerance[:, k])), None)
        if match is None:
            return
        order.append(match)
    if order != sorted(order):
        moved = [f"column {col + 1} holds joint {p.chain.joint_names[k]}'s"
                 for col, k in enumerate(order) if col != k]
        yield J[:, order], Diagnosis("columns_permuted", "the columns are in the wrong order: "
                                     + ", ".join(moved))


def _other_frame(p: _Problem) -> Iterator[Candidate]:
    chain, names = p.chain, p.chain.frame_names
    if p.answer.kind == "link_transform":
        links = _links(chain, _q(p))
        for j, T in enumerate(links, start=1):
            if j != p.answer.link:
                yield T, Diagnosis("other_frame", f"this is the transform of link {j} (frame "
                                   f"{names[j]} in frame {names[j - 1]})", link=j,
                                   frame=names[j])
        return
    poses = _poses(_links(chain, p.q))
    for c in range(chain.n_links + 1):
        if p.answer.kind == "jacobian":
            if c != p.frame:
                yield _geometric_jacobian(chain, poses, c), Diagnosis(
                    "other_frame", f"this is the Jacobian of frame {names[c]}", frame=names[c])
            continue
        for a in range(chain.n_links + 1):
            if (c, a) != (p.frame, p.wrt) and (c != a or c == 0):
                yield _frame_to_frame(poses, c, a), Diagnosis(
                    "other_frame", f"this is the pose of frame {names[c]} with respect to "
                    f"frame {names[a]}", frame=names[c])


MISTAKES: tuple[tuple[str, Mistake], ...] = (
    ("transposed_rotation", _transposed_rotation),
    ("inverse", _inverse),
    ("degrees_as_radians", _unit_slip(
        "degrees_as_radians", np.degrees, "q was given in degrees to a formula that takes "
        "radians (45 where π/4 was meant)")),
    ("radians_as_degrees", _unit_slip(
        "radians_as_degrees", np.radians, "q in radians was given to a formula that takes "
        "degrees (cosd, sind, rotz in degrees)")),
    ("prismatic_along_parent_axis", _prismatic_along_parent_axis),
    ("q_on_wrong_side", _q_on_wrong_side),
    ("joint_type", _joint_type),
    ("joint_sign", _joint_sign),
    ("reversed_product", _reversed_product),
    ("rows_swapped", _rows_swapped),
    ("wrong_projection", _wrong_projection),
    ("column_sign", _column_sign),
    ("columns_permuted", _columns_permuted),
    ("other_frame", _other_frame),
)
"""The mistakes by code, in the order they are tried."""


# ---- checking -------------------------------------------------------------------------------

def _tolerances(value: PrintedMatrix, expected: np.ndarray) -> np.ndarray:
    tolerance: np.ndarray = value.resolution + RELATIVE * np.maximum(1.0, np.abs(expected))
    return tolerance


def _matches(value: PrintedMatrix, candidate: np.ndarray) -> bool:
    return bool(np.all(np.abs(value.values - candidate) <= _tolerances(value, candidate)))


def _problem(chain: Chain, q: np.ndarray, answer: Answer) -> _Problem:
    if answer.kind == "link_transform":
        if answer.link is None or not 1 <= answer.link <= chain.n_links:
            raise AnswerError(f"{answer.name}: unknown link {answer.link!r}; the chain has "
                              f"links 1 to {chain.n_links}", location=("link",))
        return _Problem(chain, q, answer, answer.link, answer.link - 1)
    return _Problem(chain, q, answer, _frame(chain, answer.frame, chain.n_links, "frame"),
                    _frame(chain, answer.wrt, 0, "wrt"))


def _frame(chain: Chain, frame: str | int | None, default: int, field_name: str) -> int:
    """The index of an answer's frame; an unknown one is located at its field."""
    if frame is None:
        return default
    try:
        return chain.frame_index(frame)
    except KinematicsError as exc:
        raise exc.at(field_name) from None


def _expected(p: _Problem) -> np.ndarray:
    chain, answer = p.chain, p.answer
    if answer.kind == "transform":
        return np.asarray(transform(chain, p.q, p.frame, wrt=p.wrt))
    if answer.kind == "jacobian":
        return np.asarray(jacobian(chain, p.q, p.frame))
    assert answer.link is not None
    return np.asarray(link_transforms(chain, _q(p))[answer.link - 1])


def _explaining(problem: _Problem) -> Iterator[Diagnosis]:
    """The listed mistakes whose result is the answer, in :data:`MISTAKES` order."""
    for _, mistake in MISTAKES:
        for candidate, found in mistake(problem):
            if _matches(problem.answer.value, candidate):
                yield found


def explanations(chain: Chain, q: np.ndarray, answer: Answer) -> list[Diagnosis]:
    """Every listed mistake whose result is the answer, in :data:`MISTAKES` order.

    Parameters
    ----------
    chain : Chain
        The chain the answer is about.
    q : array_like, shape (dof,)
        The configuration it was computed at: radians and metres.
    answer : Answer
        The student's matrix and what it claims to be.

    Returns
    -------
    list of Diagnosis
        None for a right answer (or mistakes that make no difference at ``q``); a mistake of
        one joint once for each joint it explains.
    """
    q = check_chain_configuration(chain, q)
    return list(_explaining(_problem(chain, q, answer)))


def check_answer(chain: Chain, q: np.ndarray, answer: Answer) -> Verdict:
    """The verdict on one answer at configuration ``q`` (see :class:`Verdict`).

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,)
        One configuration: radians (revolute), metres (prismatic).
    answer : Answer
        What the student gave, and which matrix it claims to be.

    Returns
    -------
    Verdict
        Correct within its printed precision, or wrong with the differences and a diagnosis.
    """
    q = check_chain_configuration(chain, q)
    if q.ndim != 1:
        raise AnswerError("answers are checked at one configuration, not a batch",
                          location=("q",))
    problem = _problem(chain, q, answer)
    expected = _expected(problem)
    given = answer.value.values
    if given.shape != expected.shape:
        rows, cols = expected.shape
        raise AnswerError(f"{answer.name}: a {answer.kind.replace('_', ' ')} is {rows}x{cols}"
                          f" here; the answer is {given.shape[0]}x{given.shape[1]}",
                          location=("value",))
    tolerance = _tolerances(answer.value, expected)
    difference = np.abs(given - expected)
    finite = np.where(np.isfinite(difference), difference, np.inf)
    wrong = finite > tolerance
    differing = [(int(i), int(j)) for i, j in zip(*np.nonzero(wrong), strict=True)]
    diagnosis = None if not differing else next(_explaining(problem), None)
    return Verdict(name=answer.name, correct=not differing, expected=expected,
                   max_difference=float(finite.max()), tolerance=answer.value.resolution,
                   differing=differing, diagnosis=diagnosis)


def check_answers(chain: Chain, q: np.ndarray, answers: list[Answer]) -> list[Verdict]:
    """The verdict on each answer; an :class:`AnswerError` is placed under its index
    (``location`` ``("answers", i, …)``).

    Parameters
    ----------
    chain : Chain
        The serial chain.
    q : array_like, shape (dof,)
        One configuration: radians (revolute), metres (prismatic).
    answers : list of Answer
        The answers to check.

    Returns
    -------
    list of Verdict
        One per answer, in order.
    """
    verdicts = []
    for i, answer in enumerate(answers):
        try:
            verdicts.append(check_answer(chain, q, answer))
        except KinematicsError as exc:
            raise exc.at("answers", i) from None
    return verdicts
