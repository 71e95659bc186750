"""Speed: a submission in at most 2 s (median, Octave's start-up included), a class of 100
in at most 2 minutes on two cores: measured on 10 submissions (half right, half wrong: a
wrong one costs the diagnosis too), two at a time."""

from __future__ import annotations

import statistics
import time

from kinematics.grading import grade_submissions

from .octave import needs_grader
from .submissions import CORRECT, MISTAKEN, submission

CLASS = 100
CLASS_SECONDS = 120.0
MEDIAN_SECONDS = 2.0


def test_a_submission_takes_under_2_s_and_a_class_of_100_under_2_minutes():
    needs_grader()
    files = [*CORRECT.values(), *(f for f, _, _ in list(MISTAKEN.values())[:6])]
    submissions = [submission(f"s{i}", f) for i, f in enumerate(files)]
    grade_submissions(submissions[:2], workers=2)  # the model's compiled code loaded once
    start = time.monotonic()
    grades = grade_submissions(submissions, workers=2)
    elapsed = time.monotonic() - start
    median = statistics.median(g.seconds for g in grades)
    assert median <= MEDIAN_SECONDS, median
    assert elapsed / len(submissions) * CLASS <= CLASS_SECONDS, elapsed
