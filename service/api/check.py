"""The answers of ``POST /v1/check`` to the library's (:func:`kinematics.check_answers`) and
its verdicts back to JSON: translation only."""

from __future__ import annotations

from typing import Any

import kinematics as K
from service.api.errors import at
from service.api.schemas import AnswerSpec


def answer_from(spec: AnswerSpec, index: int) -> K.Answer:
    """The library's answer; pasted text that is not a matrix is an error at its value."""
    with at("body", "answers", index, "value"):
        value = (K.parse_matrix_text(spec.value) if isinstance(spec.value, str)
                 else K.printed_matrix(spec.value))
    return K.Answer(name=spec.name, kind=spec.kind, value=value, frame=spec.frame,
                    wrt=spec.wrt, link=spec.link, at=spec.at)


def verdict_json(verdict: K.Verdict, kind: str) -> dict[str, Any]:
    diagnosis = verdict.diagnosis
    return {
        "name": verdict.name, "kind": kind,
        "verdict": "correct" if verdict.correct else "wrong",
        "max_difference": verdict.max_difference, "tolerance": verdict.tolerance,
        "expected": verdict.expected, "differing": [list(ij) for ij in verdict.differing],
        "diagnosis": None if diagnosis is None else {
            "code": diagnosis.code, "message": diagnosis.message, "joint": diagnosis.joint,
            "link": diagnosis.link, "frame": diagnosis.frame},
    }
