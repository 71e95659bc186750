"""``kinematics-grade``: a class folder (submission folders and a zip) graded in parallel,
one JSON line a submission, the class's CSV, each student's feedback page; bad arguments
are exit status 2."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import tomllib
import zipfile
from pathlib import Path

import pytest

import kinematics as K
from kinematics.grading import grader
from kinematics.grading.cli import main

from .octave import needs_grader
from .submissions import CORRECT, MISTAKEN

ROOT = Path(__file__).parents[3]


def write(folder: Path, files: dict[str, str]) -> Path:
    folder.mkdir(parents=True)
    for name, text in files.items():
        (folder / name).write_text(text)
    return folder


@pytest.fixture
def a_class(tmp_path: Path) -> Path:
    """Three students: a right folder (nested, as the template's zip unpacks), a zip with a
    mistake, and a folder whose only class has another."""
    write(tmp_path / "class" / "ada" / "template_MATLAB-assignment2", CORRECT["loops"])
    with zipfile.ZipFile(tmp_path / "class" / "bob.zip", "w") as archive:
        for name, text in MISTAKEN["q_on_wrong_side"][0].items():
            archive.writestr(f"bob/{name}", text)
    write(tmp_path / "class" / "cy", MISTAKEN["rows_swapped"][0])
    return tmp_path / "class"


def test_a_class_as_json_csv_and_feedback(a_class, tmp_path, capsys):
    needs_grader()
    table, pages = tmp_path / "class.csv", tmp_path / "feedback"
    status = main([str(a_class), "--json", "--csv", str(table), "--feedback", str(pages)])
    assert status == 0
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    verdicts = {line["submission"]: line["verdict"] for line in lines}
    assert verdicts == {"ada": "correct", "bob": "wrong", "cy": "wrong"}
    rows = list(csv.reader(table.read_text().splitlines()))
    assert rows[0] == ["submission", "verdict", "updateDirectGeometry", "getTransformWrtBase",
                       "updateJacobian", "error"]
    by_name = {row[0]: row for row in rows[1:]}
    assert by_name["bob"][2] == "wrong q_on_wrong_side"
    assert by_name["cy"][2:5] == ["missing", "missing", "wrong rows_swapped"]
    page = (pages / "bob.md").read_text()
    assert "q_on_wrong_side" in page and "Expected:" in page and "Got:" in page
    assert "## updateJacobian: not handed in" in page
    assert "jointType = [0]" in page  # the robot that shows it, to run again


def test_feedback_as_pdf(tmp_path, capsys):
    needs_grader()
    folder = write(tmp_path / "eve", MISTAKEN["inverse"][0])
    assert main([str(folder), "--feedback", str(tmp_path / "pages"), "--format", "pdf"]) == 0
    pdf = tmp_path / "pages" / "eve.pdf"
    assert pdf.read_bytes().startswith(b"%PDF")
    if shutil.which("pdftotext") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("pdftotext is missing: .ci/system-packages installs it")
        return
    text = subprocess.run(["pdftotext", str(pdf), "-"], capture_output=True, text=True,
                          check=True, timeout=60).stdout
    assert "getTransformWrtBase: wrong" in text and "inverse" in text


def test_loose_m_files_are_one_submission(tmp_path, capsys):
    needs_grader()
    folder = write(tmp_path / "dee", CORRECT["vectorised"])
    status = main([str(folder / "geometricModel.m"), str(folder / "kinematicModel.m")])
    assert status == 0
    assert capsys.readouterr().out.startswith("dee: correct")


def test_another_robot_stands_for_the_course_arm(tmp_path, capsys):
    needs_grader()
    folder = write(tmp_path / "fay", MISTAKEN["joint_sign"][0])
    chain = K.Chain.from_transforms([K.transform_from(K.rotation_x(0.5), [0.1, 0, 0.2])] * 3,
                                    [0, 1, 0])
    (tmp_path / "planar.json").write_text(json.dumps(K.chain_to_dict(chain)))
    assert main([str(folder), "--chain", str(tmp_path / "planar.json"), "--json"]) == 0
    [line] = [json.loads(text) for text in capsys.readouterr().out.splitlines()]
    assert line["methods"][0]["diagnoses"][0]["code"] == "joint_sign"
    assert main([str(folder), "--robot", "ur5"]) == 2  # its tool link is fixed
    assert "fixed joints" in capsys.readouterr().err


def test_bad_arguments_are_status_2(tmp_path, capsys):
    needs_grader()
    assert main([str(tmp_path / "nothing")]) == 2
    assert "no such file" in capsys.readouterr().err
    empty = write(tmp_path / "empty", {"notes.m": "x = 1;\n"})
    assert main([str(empty)]) == 2
    assert "neither geometricModel.m nor kinematicModel.m" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exited:
        main([str(empty), "--format", "docx"])
    assert exited.value.code == 2


def test_without_a_sandbox_it_refuses_unless_no_sandbox(tmp_path, capsys, monkeypatch):
    needs_grader()
    monkeypatch.setattr(grader, "sandbox_problem", lambda: "no user namespaces")
    folder = write(tmp_path / "gil", CORRECT["loops"])
    assert main([str(folder)]) == 2
    assert "no sandbox can be made: no user namespaces" in capsys.readouterr().err
    assert main([str(folder), "--no-sandbox"]) == 0
    assert capsys.readouterr().out.startswith("gil: correct")


def test_the_command_is_installed():
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts["kinematics-grade"] == "kinematics.grading.cli:run"
