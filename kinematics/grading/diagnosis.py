"""Each method's verdict and the mistake that explains it, from its behaviour on every run.

A method is right when every run's result equals the model's (:mod:`kinematics.forward`)
within :data:`TOLERANCE`. A wrong one is held against the catalogue of
:data:`kinematics.answers.MISTAKES` run by run; the mistake is the one that explains every
wrong result of every run (the first in the catalogue's order if several do). Beside it:
``not_implemented`` (iTj left at iTj_0, J left zero, getTransformWrtBase returning nothing),
``hard_coded_robot`` (right on the course arm only), ``wrong_signature`` (the template's call
refused), ``runtime_error`` (Octave's message, file and line); else ``not_explained``, shown
on the smallest robot where the method is wrong (the mistake's sentence is the one of the
largest, which names the most).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..answers import MISTAKES, Answer, Diagnosis, check_answer, explanations
from ..exceptions import KinematicsError
from ..printed import PrintedMatrix
from .driver import Call, Observation, Raised
from .runs import Run

__all__ = ["METHODS", "TOLERANCE", "Diagnosed", "MethodGrade", "Shown", "Signature",
           "grade_method"]

METHODS = (("geometricModel", "updateDirectGeometry"), ("geometricModel", "getTransformWrtBase"),
           ("kinematicModel", "updateJacobian"))
"""The graded methods and the class each belongs to."""
TOLERANCE = 1e-9
"""Absolute tolerance of a result (plus the catalogue's relative part)."""
ORDER = ["not_implemented", "wrong_signature", *(code for code, _ in MISTAKES),
         "hard_coded_robot", "runtime_error", "not_explained"]
"""Codes in the order they are preferred when several explain a method."""

MethodVerdict = Literal["correct", "wrong", "error", "missing"]


@dataclass(frozen=True)
class Diagnosed:
    """A named mistake: a stable code and a sentence."""

    code: str
    message: str


@dataclass(frozen=True)
class Signature:
    """A function as the submission declares it: its outputs and parameters, by name."""

    outputs: tuple[str, ...]
    parameters: tuple[str, ...]


@dataclass(frozen=True)
class Shown:
    """Where a difference shows: the run, the call, and expected against got (None where
    the call gave no matrix)."""

    run: Run
    call: str
    expected: np.ndarray | None
    got: np.ndarray | None


@dataclass(frozen=True)
class MethodGrade:
    """One method's verdict, its diagnoses, where it shows (``shown`` None when correct or
    missing) and the error it raised, if any."""

    method: str
    verdict: MethodVerdict
    diagnoses: list[Diagnosed] = field(default_factory=list)
    shown: Shown | None = None
    error: Raised | None = None

    @property
    def shown_on(self) -> str:
        return "" if self.shown is None else f"{self.shown.call} on {self.shown.run.describe()}"


@dataclass(frozen=True)
class _Result:
    """One run of one method: right, or wrong with the codes that explain all of it (each
    with its message on the last wrong call), or an error; ``shown`` the first wrong call."""

    run_index: int
    correct: bool
    codes: dict[str, str] = field(default_factory=dict)
    not_implemented: bool = False
    error: Raised | None = None
    shown: Shown | None = None


def _answers(method: str, run: Run) -> list[tuple[int, Answer, str]]:
    """(k, the answer's description, the call's text) of a method on a run, without values."""
    n = run.chain.n_links
    if method == "updateDirectGeometry":
        return [(0, Answer(f"iTj(:,:,{j})", "link_transform", _EMPTY, link=j),
                 f"updateDirectGeometry(q), iTj(:,:,{j})") for j in range(1, n + 1)]
    if method == "getTransformWrtBase":
        return [(k, Answer(f"bT{k}", "transform", _EMPTY, frame=k),
                 f"getTransformWrtBase({k})") for k in range(1, n + 1)]
    return [(0, Answer("J", "jacobian", _EMPTY, frame=n), "updateJacobian(), J")]


_EMPTY = PrintedMatrix(np.zeros((0, 0)), TOLERANCE)


def _value_of(method: str, run: Run, answer: Answer, value: np.ndarray) -> np.ndarray:
    """The part of a call's value that is this answer (a link of iTj), as a matrix."""
    if method == "updateDirectGeometry":
        assert answer.link is not None
        stack = value.reshape(4, 4, 1) if value.shape == (4, 4) else value
        if stack.ndim != 3 or stack.shape[:2] != (4, 4) or stack.shape[2] < answer.link:
            return np.asarray(value)  # the wrong size: found wrong by its shape
        return np.asarray(stack[:, :, answer.link - 1])
    return value


def _messages(diagnoses: Sequence[Diagnosis], call: str) -> dict[str, str]:
    """A sentence for each code: the one about no single joint or link where there is one
    (a slip in every joint), else the first."""
    chosen: dict[str, Diagnosis] = {}
    for d in diagnoses:
        if d.code not in chosen or (d.joint is None and d.link is None
                                    and (chosen[d.code].joint or chosen[d.code].link)):
            chosen[d.code] = d
    return {code: f"{call}: {d.message}" for code, d in chosen.items()}


def _not_implemented(method: str, run: Run, observations: dict[Call, Observation],
                     index: int) -> bool:
    if method == "updateDirectGeometry":
        value = observations[(index, method, 0)].value
        zero = run.chain.zero_transforms.transpose(1, 2, 0)
        return (value is not None and value.size == zero.size
                and np.allclose(value.reshape(zero.shape, order="F"), zero))
    if method == "updateJacobian":
        value = observations[(index, method, 0)].value
        return value is not None and value.size > 0 and not np.any(value)
    values = [observations[(index, method, k)].value for k in range(1, run.chain.n_links + 1)]
    return all(v is not None and v.shape == (4, 4) and (np.array_equal(v, np.eye(4))
                                                        or not np.any(v)) for v in values)


def _judge(method: str, run: Run, index: int, observations: dict[Call, Observation]
           ) -> _Result | None:
    """The run's result; None if the method never ran there (the submission was stopped)."""
    codes: dict[str, str] | None = None
    shown: Shown | None = None
    for k, answer, call in _answers(method, run):
        observation = observations.get((index, method, k))
        if observation is None:
            return None
        if observation.error is not None:
            return _Result(index, False, error=observation.error,
                           shown=Shown(run, call, None, None))
        if observation.value is None:
            return _Result(index, False, shown=Shown(run, f"{call} (gave {observation.other})",
                                                     None, None))
        got = _value_of(method, run, answer, observation.value)
        value = PrintedMatrix(got, TOLERANCE)
        given = Answer(answer.name, answer.kind, value, frame=answer.frame, link=answer.link)
        try:
            verdict = check_answer(run.chain, run.q, given)
        except KinematicsError:  # the wrong size
            codes, shown = {}, shown or Shown(run, call, None, got)
            continue
        if verdict.correct:
            continue
        shown = shown or Shown(run, call, verdict.expected, got)
        found = _messages(explanations(run.chain, run.q, given), call)
        codes = found if codes is None else {c: m for c, m in found.items() if c in codes}
    if shown is None:
        return _Result(index, True)
    return _Result(index, False, codes=codes or {}, shown=shown,
                   not_implemented=_not_implemented(method, run, observations, index))


_UNDEFINED = re.compile(r"'(\w+)' undefined")


def _error_diagnosis(error: Raised, method: str, signatures: dict[str, Signature]
                     ) -> Diagnosed:
    """wrong_signature (the call refused, or a parameter the template does not pass),
    not_implemented (the output never set) or runtime_error."""
    if error.identifier == "Octave:invalid-fun-call" and error.line <= 0:
        return Diagnosed("wrong_signature", f"{error.function or method} cannot be called the "
                         f"way the course template calls it: {error.message}")
    undefined = _UNDEFINED.search(error.message)
    declared = signatures.get(error.function)
    if undefined and declared is not None:
        name = undefined.group(1)
        if name in declared.parameters:
            listed = ", ".join(declared.parameters)
            return Diagnosed("wrong_signature", f"{error.function}({listed}) needs {name}, "
                             "which the course template's call does not pass")
        if error.function == method and name in declared.outputs:
            return Diagnosed("not_implemented", f"{method} never sets its output {name}: it "
                             "is not implemented")
    where = f" ({error.file}, line {error.line})" if error.file else ""
    return Diagnosed("runtime_error", f"Octave stopped with an error{where}: {error.message}")


def _smallest(results: Sequence[_Result], runs: Sequence[Run]) -> _Result:
    return min(results, key=lambda r: (runs[r.run_index - 1].chain.n_links, r.run_index))


def grade_method(method: str, runs: Sequence[Run], observations: dict[Call, Observation],
                 signatures: dict[str, Signature], stop: Diagnosed | None,
                 running: Call | None = None) -> MethodGrade:
    """The verdict on one present method from every run's observations (run indices are
    1-based, as the driver prints them); ``signatures`` are the submission's functions as it
    declares them; ``stop`` is why the run was stopped, if it was, and ``running`` the call
    it was stopped in."""
    results = [_judge(method, run, i, observations) for i, run in enumerate(runs, start=1)]
    done = [r for r in results if r is not None]
    if stop is not None and len(done) < len(runs):
        shown = None
        if running is not None and running[1] == method:
            shown = Shown(runs[running[0] - 1], method if not running[2] else
                          f"{method}({running[2]})", None, None)
        return MethodGrade(method, "error", [stop], shown)
    errors = [r for r in done if r.error is not None]
    course = [r for r in done if runs[r.run_index - 1].course]
    wrong = [r for r in done if not r.correct]
    if not wrong:
        return MethodGrade(method, "correct")
    common = _common(wrong)
    if course and all(r.correct for r in course) and (errors or common is None):
        first = _smallest(wrong, runs)
        diagnoses = [Diagnosed("hard_coded_robot", f"{method} is right on the course arm "
                               "and wrong on other robots: it is written for that arm only")]
        if first.error is not None:
            diagnoses.append(_error_diagnosis(first.error, method, signatures))
        return MethodGrade(method, "wrong", diagnoses, first.shown, first.error)
    if errors:
        first = _smallest(errors, runs)
        assert first.error is not None
        return MethodGrade(method, "error", [_error_diagnosis(first.error, method, signatures)],
                           first.shown, first.error)
    first = _smallest(wrong, runs)
    if all(r.not_implemented for r in wrong):
        left = {"updateJacobian": "J is left zero", "updateDirectGeometry": "iTj is left at "
                "iTj_0"}.get(method, "it returns the identity for every frame")
        return MethodGrade(method, "wrong", [Diagnosed(
            "not_implemented", f"{method} changes nothing ({left}): it is not implemented")],
            first.shown)
    if common is None:
        return MethodGrade(method, "wrong", [Diagnosed(
            "not_explained", "no listed mistake explains these results: compare expected "
            "and got on the configuration shown")], first.shown)
    widest = max(wrong, key=lambda r: (runs[r.run_index - 1].chain.n_links, -r.run_index))
    return MethodGrade(method, "wrong", [Diagnosed(common, widest.codes[common])], first.shown)


def _common(wrong: Sequence[_Result]) -> str | None:
    """The first code, in :data:`ORDER`, that explains every wrong run."""
    return next((code for code in ORDER if all(code in r.codes for r in wrong)), None)
