"""Grading: hand-written submissions (tests/kinematics/grading/submissions.py) run in the
sandboxed Octave on the course arm and the general chains; the right ones are graded right,
each mistaken one wrong in its method with its mistake named, right in the others."""

from __future__ import annotations

import pytest

from kinematics.grading import Grade, grade_submissions
from kinematics.grading.driver import CLASSES, reference_class

from .octave import needs_grader
from .submissions import CORRECT, MISTAKEN, PARSE_ERROR, SKEW, jacobian_with, km_only, submission

RUNTIME_ERROR_FILES = MISTAKEN["runtime_error"][0]


@pytest.fixture(scope="module")
def grades() -> dict[str, Grade]:
    needs_grader()
    submissions = [submission(f"correct_{name}", files) for name, files in CORRECT.items()]
    submissions += [submission(name, files) for name, (files, _, _) in MISTAKEN.items()]
    submissions.append(submission("parse_error", PARSE_ERROR))
    return {g.submission: g for g in grade_submissions(submissions, workers=2)}


def methods(grade: Grade) -> dict[str, tuple[str, list[str]]]:
    return {m.method: (m.verdict, [d.code for d in m.diagnoses]) for m in grade.methods}


def test_the_projects_reference_classes_are_graded_right():
    """The MATLAB classes the grader gives a submission for the file it lacks."""
    needs_grader()
    files = {f"{name}.m": reference_class(name) for name in CLASSES}
    [grade] = grade_submissions([submission("reference", files)])
    assert grade.verdict == "correct", grade.as_json()
    assert [m.verdict for m in grade.methods] == ["correct"] * 3


@pytest.mark.parametrize("name", list(CORRECT))
def test_a_right_submission_is_right_in_every_method(grades, name):
    grade = grades[f"correct_{name}"]
    assert grade.verdict == "correct", grade.as_json()
    assert all(m.verdict == "correct" and not m.diagnoses for m in grade.methods)
    assert grade.error is None


@pytest.mark.parametrize("name", list(MISTAKEN))
def test_each_mistake_is_named_in_its_method_and_the_others_are_right(grades, name):
    _, wrong, code = MISTAKEN[name]
    grade = grades[name]
    found = methods(grade)
    for method in (wrong,) if isinstance(wrong, str) else wrong:
        verdict, codes = found.pop(method)
        assert codes[:1] == [code], grade.as_json()
        assert verdict in ("wrong", "error")
        assert grade.verdict == verdict
        shown = next(m for m in grade.methods if m.method == method).shown_on
        assert shown  # the configuration that shows it
    for other, (other_verdict, other_codes) in found.items():
        assert other_verdict in ("correct", "missing"), (other, grade.as_json())
        assert not other_codes


def test_the_smallest_robot_that_shows_a_mistake_is_named(grades):
    """A mistake no catalogue entry explains is shown on the fewest joints that show it: the
    cross product taken the wrong way round is right on one joint (its lever arm is zero),
    wrong on the 2-joint chain."""
    method = next(m for m in grades["not_explained"].methods if m.method == "updateJacobian")
    assert method.shown is not None and method.shown.run.chain.n_links == 2
    assert "2-joint RP chain" in method.shown_on
    assert method.shown.expected is not None and method.shown.got is not None
    assert abs(method.shown.expected - method.shown.got).max() > 1e-3


def test_a_prismatic_joint_along_its_parents_axis_is_right_on_the_course_arm(grades):
    """The mistake the course arm cannot show (its link 6 keeps z where it was): shown on a
    general chain, named, not mistaken for a hard-coded robot."""
    method = next(m for m in grades["prismatic_along_parent_axis"].methods
                  if m.method == "updateDirectGeometry")
    assert method.shown is not None and not method.shown.run.course


def test_a_runtime_error_names_octaves_message_the_file_and_the_line(grades):
    grade = grades["runtime_error"]
    assert grade.verdict == "error"
    assert grade.error is not None
    assert "skew" in grade.error.message
    assert grade.error.file == "kinematicModel.m"
    lines = RUNTIME_ERROR_FILES["kinematicModel.m"].splitlines()
    assert "skew" in lines[grade.error.line - 1]


def test_a_helper_the_template_provides_is_given_with_helpers():
    needs_grader()
    files = {"kinematicModel.m": RUNTIME_ERROR_FILES["kinematicModel.m"]}
    [grade] = grade_submissions([submission("with_skew", files)], helpers={"skew.m": SKEW})
    assert grade.verdict == "correct", grade.as_json()


def test_a_parse_error_is_an_error_with_octaves_message_file_and_line(grades):
    grade = grades["parse_error"]
    assert grade.verdict == "error"
    assert grade.error is not None and "parse error" in grade.error.message
    assert grade.error.file == "geometricModel.m"
    line = PARSE_ERROR["geometricModel.m"].splitlines()[grade.error.line - 1]
    assert "[1 2" in line or line.strip() == "end"


def test_one_file_is_graded_with_the_reference_for_the_other(grades):
    found = methods(grades["rows_swapped"])
    assert found["updateDirectGeometry"] == ("missing", [])
    assert found["getTransformWrtBase"] == ("missing", [])
    assert found["updateJacobian"] == ("wrong", ["rows_swapped"])


def test_the_json_is_the_issues_schema(grades):
    document = grades["runtime_error"].as_json()
    assert set(document) == {"submission", "verdict", "methods", "error"}
    assert set(document["error"]) == {"message", "file", "line"}
    assert isinstance(document["error"]["line"], int)
    for method in document["methods"]:
        assert set(method) == {"method", "verdict", "diagnoses", "shown_on"}
        assert all(set(d) == {"code", "message"} for d in method["diagnoses"])
    assert grades["correct_loops"].as_json()["error"] is None


def test_a_column_mistake_in_a_right_loop_is_still_seen():
    """The grader is not fooled by a result right on most columns (guards the tolerance)."""
    needs_grader()
    files = km_only(jacobian_with(after="self.J(6, end) = self.J(6, end) + 1e-6;"))
    [grade] = grade_submissions([submission("off", files)])
    assert methods(grade)["updateJacobian"][0] == "wrong"
