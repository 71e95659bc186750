"""Grade a student's MATLAB code: the course template's ``geometricModel`` and
``kinematicModel`` classes, run in GNU Octave inside a sandbox on the course arm and on
general chains, each method judged against the model and its mistake named.

Knows nothing of HTTP; the ``kinematics-grade`` command (:mod:`.cli`) and the service's
``POST /v1/grade`` both call :func:`grade`.
"""

from __future__ import annotations

from .diagnosis import Diagnosed, MethodGrade
from .grader import Grade, GradingUnavailableError, grade, grade_all, unavailable
from .runs import Run, standard_runs
from .sandbox import Limits
from .submission import Submission, SubmissionError, from_files, from_path, from_zip

__all__ = ["Diagnosed", "Grade", "GradingUnavailableError", "Limits", "MethodGrade", "Run",
           "Submission", "SubmissionError", "from_files", "from_path", "from_zip", "grade",
           "grade_all", "standard_runs", "unavailable"]
