"""POST /v1/check and kinematics-report --check, through the app (in process): the
assignment's printed matrices check clean, a transposed rotation is named, and every bad
answer is a 422 at its field (pasted text: its line)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import kinematics as K
from service.api.schemas import CheckRequest
from service.reports import lualatex, pdf
from service.reports.answers_file import AnswersFileError, answer_from_name
from service.reports.context import ReportInput, build_context
from service.reports.render import render

from ..reference import PRINTED_5T3, PRINTED_UPDATED, PRINTED_bTe
from .test_reports import pdf_bytes_text

ARM = K.assignment_arm()
BTE_TEXT = """>> bTe = getTransformWrtBase(7)

bTe =

   -0.5000   -0.5000   -0.7071   -0.7039
    0.5000    0.5000   -0.7071   -0.7039
    0.7071   -0.7071         0    0.5155
         0         0         0    1.0000
"""
# 5T3 with its rotation block transposed, by hand from the printed matrix
T53_TRANSPOSED = [[0, -1, 0, 0.2298], [0.7071, 0, 0.7071, 0], [-0.7071, 0, 0.7071, -0.3248],
                  [0, 0, 0, 1]]


def check(client, *answers, **extra):
    return client.post("/v1/check", json={"robot": "assignment2", "answers": list(answers),
                                          **extra})


def test_printed_matrices_are_correct_and_a_transposed_rotation_is_named(client):
    r = check(client,
              {"name": "bTe", "kind": "transform", "value": BTE_TEXT},
              {"name": "5T3", "kind": "transform", "frame": "3", "wrt": "5",
               "value": PRINTED_5T3},
              {"name": "4T5", "kind": "link_transform", "link": 5, "value": PRINTED_UPDATED[4]},
              {"name": "5T3 again", "kind": "transform", "frame": "3", "wrt": "5",
               "value": T53_TRANSPOSED})
    assert r.status_code == 200, r.text
    verdicts = r.json()["answers"]
    assert [v["verdict"] for v in verdicts] == ["correct", "correct", "correct", "wrong"]
    assert verdicts[0]["tolerance"] == 5e-05 and verdicts[0]["max_difference"] < 5e-5
    np.testing.assert_allclose(verdicts[0]["expected"], PRINTED_bTe, atol=5e-5)
    wrong = verdicts[3]
    assert wrong["diagnosis"]["code"] == "transposed_rotation"
    assert sorted(map(tuple, wrong["differing"])) == [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0),
                                                       (2, 1)]


def test_the_documented_example_is_answered_as_documented(client):
    example = CheckRequest.model_json_schema()["examples"][0]
    verdicts = client.post("/v1/check", json=example).json()["answers"]
    assert [(v["verdict"], (v["diagnosis"] or {}).get("code")) for v in verdicts] == [
        ("correct", None), ("wrong", "transposed_rotation"), ("correct", None)]


@pytest.mark.parametrize(("answer", "loc", "words"), [
    ({"name": "J", "kind": "jacobian", "value": "J =\n 1 2\n 3 x"}, ["value"],
     "line 3: '3 x' is not a row of numbers"),
    ({"name": "J", "kind": "jacobian", "value": [[1.0] * 6] * 6}, ["value"],
     "a jacobian is 6x7 here; the answer is 6x6"),
    ({"name": "bTe", "kind": "transform", "frame": "zz", "value": PRINTED_bTe}, ["frame"],
     "unknown frame 'zz'"),
    ({"name": "7T8", "kind": "link_transform", "link": 8, "value": PRINTED_bTe}, ["link"],
     "unknown link 8; the chain has links 1 to 7"),
    ({"name": "bTe", "kind": "transform", "value": "bTe =\n 1e99999999999 0 0 0\n"},
     ["value"], "line 2: '1e99999999999' is beyond float64"),  # was a 500 (OverflowError)
    ({"name": "bTe", "kind": "transform", "value": "bTe =\n 0 0 0 \uff11\n"}, ["value"],
     "line 2: '0 0 0 \uff11' is not a row of numbers"),  # a full-width 1 is not a digit
])
def test_bad_answers_are_422_at_their_field(client, answer, loc, words):
    r = check(client, {"name": "ok", "kind": "transform", "value": PRINTED_bTe}, answer)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["body", "answers", 1, *loc] and words in detail["msg"], detail


def test_a_page_number_is_ascii_digits():
    """``int()`` reads an Arabic-Indic or full-width digit as 1: not a link number here."""
    value = K.printed_matrix(PRINTED_UPDATED[0])
    assert answer_from_name("iTj(:,:,1)", value, ARM.chain, 3).link == 1
    for name in ("iTj(:,:,\u0661)", "iTj(:,:,\uff11)"):
        with pytest.raises(AnswersFileError, match="not a name this check reads"):
            answer_from_name(name, value, ARM.chain, 3)


def test_answers_that_do_not_fit_their_kind_are_refused_by_the_schema(client):
    r = check(client, {"name": "T", "kind": "link_transform", "value": PRINTED_bTe})
    assert r.status_code == 422 and "names its 'link'" in r.text
    r = check(client, {"name": "J", "kind": "jacobian", "wrt": "b", "value": PRINTED_bTe})
    assert r.status_code == 422 and "takes no 'wrt'" in r.text
    r = check(client, {"name": "bTe", "kind": "transform", "value": PRINTED_bTe},
              q=[[0.0] * 7, [0.1] * 7])
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "q"]


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "service.reports", *args],
                          capture_output=True, text=True, check=False, timeout=120)


def test_the_report_checks_a_matlab_session(tmp_path):
    session = tmp_path / "answers.txt"
    transposed = "\n".join(" ".join(f"{v:9.4f}" for v in row) for row in T53_TRANSPOSED)
    session.write_text(BTE_TEXT + "\nT_5_3 =\n\n" + transposed + "\n")
    result = run_cli("--check", str(session))
    assert result.returncode == 0, result.stderr
    section = result.stdout.split("## 5. Checked against your answers")[1]
    assert "**bTe.** Correct" in section
    assert "**T\\_5\\_3.** Wrong: 6 entries differ" in section
    assert "The mistake: the rotation block is transposed" in section


def test_the_report_checks_a_json_file_and_names_a_bad_line(tmp_path):
    answers = tmp_path / "answers.json"
    answers.write_text(json.dumps({"answers": [{"name": "bTe", "kind": "transform",
                                                "value": PRINTED_bTe}]}))
    result = run_cli("--check", str(answers), "--format", "latex")
    assert result.returncode == 0, result.stderr
    assert r"\section{Checked against your answers}" in result.stdout
    bad = tmp_path / "bad.txt"
    bad.write_text("bTe =\n\n  1 0 0 0\n  0 1 x 0\n")
    result = run_cli("--check", str(bad))
    assert result.returncode == 2 and "line 4: bTe: '0 1 x 0' is not a row" in result.stderr
    unknown = tmp_path / "unknown.txt"
    unknown.write_text("speed =\n 1 2\n")
    result = run_cli("--check", str(unknown))
    assert result.returncode == 2 and "line 1: 'speed': not a name this check reads" in \
        result.stderr



def test_the_report_reads_a_literal_after_a_display_and_ans_from_its_expression(tmp_path):
    """The newcomer's session: T_5_3 then a T_1_2_0 literal (the literal was read into T_5_3,
    judged wrong, and T_1_2_0 vanished), and ``ans =`` under the expression MATLAB echoed."""
    printed = "\n".join(" ".join(f"{v:9.4f}" for v in row) for row in PRINTED_5T3)
    bte = BTE_TEXT.replace(">> bTe = getTransformWrtBase(7)", ">> gm.getTransformWrtBase(7)")
    session = tmp_path / "answers.txt"
    session.write_text("T_5_3 =\n\n" + printed + "\n\nT_1_2_0 = [0 1 0 0; 0 0 1 0; "
                       "1 0 0 0.11; 0 0 0 1]\n" + bte.replace("bTe =", "ans ="))
    result = run_cli("--check", str(session))
    assert result.returncode == 0, result.stderr
    section = result.stdout.split("## 5. Checked against your answers")[1]
    for name in ("T\\_5\\_3", "T\\_1\\_2\\_0", "T\\_b\\_7"):
        assert f"**{name}.** Correct" in section, section
    unnamed = tmp_path / "unnamed.txt"
    unnamed.write_text(">> inv(bT5) * bT3\nans =\n 1 2\n")
    result = run_cli("--check", str(unnamed))
    assert result.returncode == 2
    assert ("line 2: 'ans' is MATLAB's name for an unnamed result and the line before is "
            "'inv(bT5) * bT3'") in result.stderr and "assign the result a name" in result.stderr


@pytest.mark.parametrize("engine", ["typst", "pdflatex"])
def test_the_checked_section_prints(engine):
    arm = K.assignment_arm()
    answers = (K.Answer("bTe", "transform", K.printed_matrix(PRINTED_bTe)),
               K.Answer("5T3", "transform", K.printed_matrix(T53_TRANSPOSED), frame="3",
                        wrt="5"))
    context = build_context(ReportInput(chain=arm.chain, q=arm.q, answers=answers))
    if engine == "typst":
        data = pdf.report_pdf(context)
    else:
        if shutil.which("pdflatex") is None and os.environ.get("CI") != "true":
            pytest.skip("pdflatex not installed")
        compiled = lualatex.compile_tex(render("latex", context), program="pdflatex")
        assert all(width <= 1.0 for width in compiled.overfull_boxes())
        data = compiled.pdf
    text = " ".join(pdf_bytes_text(data).split())
    assert "Checked against your answers" in text
    assert "bTe. Correct" in text and "The mistake: the rotation block is transposed" in text
