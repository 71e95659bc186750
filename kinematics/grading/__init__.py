"""Grade a student's MATLAB code: the course template's ``geometricModel`` and
``kinematicModel`` classes, run in GNU Octave inside a sandbox on the course arm and on
general chains, each method judged against the model and its mistake named.

Knows nothing of HTTP; the ``kinematics-grade`` command (:mod:`.cli`) and the service's
``POST /v1/grade`` both call :func:`grade_submission`. Its public names are also at the
front door (``K.grade_submission``, …).
"""

from __future__ import annotations

from .grader import (
                     Grade,
                     GradingUnavailableError,
                     grade_submission,
                     grade_submissions,
                     grading_unavailable,
)
from .sandbox import SandboxLimits
from .submission import Submission, submission_from_files, submission_from_path, submission_from_zip

__all__ = ["Grade", "GradingUnavailableError", "SandboxLimits", "Submission",
           "grade_submission", "grade_submissions", "grading_unavailable",
           "submission_from_files", "submission_from_path", "submission_from_zip"]
