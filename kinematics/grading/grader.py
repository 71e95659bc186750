"""Grade a submission: run its classes in the sandbox on every robot, then judge each method.

:func:`grade_submission` is the one entry point; :func:`grade_submissions` grades several in
parallel (each in its own Octave, one start a submission). :meth:`Grade.as_json` is the
one-line JSON the CLI and the service print.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from ..exceptions import GradingUnavailableError
from .diagnosis import METHODS, Diagnosed, MethodGrade, Signature, grade_method
from .driver import Call, Observation, Raised, read_output, write_driver
from .runs import Run, standard_runs
from .sandbox import Outcome, SandboxLimits, SandboxUnavailableError, run, sandbox_problem
from .submission import Submission

__all__ = ["OCTAVE", "Grade", "GradingUnavailableError", "grade_submission",
           "grade_submissions", "grading_unavailable"]

OCTAVE = ("octave-cli", "--norc", "--no-history", "--no-init-file", "--no-site-file",
          "--quiet", "--no-window-system", "driver.m")
"""How Octave is started, in the work folder."""

Verdict = Literal["correct", "wrong", "error"]


def grading_unavailable(*, sandbox: bool = True) -> str | None:
    """Why grading cannot run here, or None when it can.

    Parameters
    ----------
    sandbox : bool
        Whether the sandbox is needed too (its probe runs once per process).

    Returns
    -------
    str or None
        "GNU Octave … is not installed", "no sandbox can be made: …", or None.
    """
    if shutil.which(OCTAVE[0]) is None:
        return "GNU Octave (octave-cli) is not installed"
    if sandbox:
        problem = sandbox_problem()
        if problem is not None:
            return f"no sandbox can be made: {problem}"
    return None


@dataclass(frozen=True)
class Grade:
    """A submission's verdict: each method's grade and the error that stopped it, if any."""

    submission: str
    verdict: Verdict
    methods: list[MethodGrade]
    error: Raised | None
    seconds: float

    def as_json(self) -> dict[str, Any]:
        """The issue's schema: one object a submission."""
        return {
            "submission": self.submission,
            "verdict": self.verdict,
            "methods": [{"method": m.method, "verdict": m.verdict,
                         "diagnoses": [{"code": d.code, "message": d.message}
                                       for d in m.diagnoses],
                         "shown_on": m.shown_on} for m in self.methods],
            "error": None if self.error is None else {
                "message": self.error.message, "file": self.error.file,
                "line": self.error.line},
        }


_FUNCTION = re.compile(r"^\s*function\s+(?:\[?([\w\s,]*?)\]?\s*=\s*)?(\w+)\s*"
                       r"(?:\(([^)]*)\))?", re.MULTILINE)


def _signatures(files: Mapping[str, str]) -> dict[str, Signature]:
    """Each function's outputs and parameters as the submission declares them (the first
    declaration of a name)."""
    found: dict[str, Signature] = {}
    for text in files.values():
        for outputs, name, parameters in _FUNCTION.findall(text):
            found.setdefault(name, Signature(
                tuple(re.findall(r"\w+", outputs)), tuple(re.findall(r"\w+", parameters))))
    return found


def _propagated(observations: dict[Call, Observation], runs: Sequence[Run]
                ) -> dict[Call, Observation]:
    """A constructor's error stands for every call of its class's methods on that run."""
    filled = dict(observations)
    for i, robot in enumerate(runs, start=1):
        for cls, method in METHODS:
            failed = observations.get((i, cls, 0))
            if failed is None or failed.error is None:
                continue
            ks = range(1, robot.chain.n_links + 1) if method == "getTransformWrtBase" else [0]
            for k in ks:
                filled.setdefault((i, method, k), failed)
    return filled


def _stop(outcome: Outcome, last: Call | None, runs: Sequence[Run], limits: SandboxLimits,
          finished: bool) -> Diagnosed | None:
    """Why the run ended before the driver's end, in a sentence; None if it did not."""
    if finished and outcome.stopped is None:
        return None
    where = "" if last is None else f" in {last[1]} on {runs[last[0] - 1].describe()}"
    if outcome.stopped == "time":
        why = f"was stopped after {limits.wall_seconds:g} s of wall-clock time{where}: an " \
              "endless loop, or far too slow"
    elif outcome.stopped == "cpu":
        why = f"used up its {limits.cpu_seconds} s of CPU time{where}"
    elif outcome.stopped == "output":
        why = f"printed more than {limits.output_bytes} bytes{where}"
    else:
        tail = outcome.output.strip().splitlines()[-1:] or [""]
        why = f"ended (status {outcome.returncode}){where} before grading finished: " \
              f"{tail[0][:300]}"
    return Diagnosed("runtime_error", f"Octave {why}")


def _work_folder(submission: Submission, helpers: Mapping[str, str], runs: Sequence[Run]
                 ) -> tuple[tempfile.TemporaryDirectory[str], Path, str]:
    """A private folder with the driver, the blocked functions and the submission (after
    the helpers, so its own files win), readable by the sandbox's user."""
    holder = tempfile.TemporaryDirectory(prefix="kinematics-grade-")
    Path(holder.name).chmod(0o711)
    folder = Path(holder.name) / "work"
    (folder / "submission").mkdir(parents=True)
    tag = write_driver(folder, runs, submission.classes)
    for name, text in {**helpers, **submission.files}.items():
        (folder / "submission" / name).write_text(text)
    for path in [folder, *folder.rglob("*")]:
        path.chmod(0o755 if path.is_dir() else 0o644)
    return holder, folder, tag


def grade_submission(submission: Submission, *, runs: Sequence[Run] | None = None,
                     helpers: Mapping[str, str] | None = None,
                     limits: SandboxLimits | None = None, sandbox: bool = True) -> Grade:
    """Run a submission's classes in one Octave on every run and grade each method.

    Parameters
    ----------
    submission : Submission
        The student's ``.m`` files.
    runs : sequence of Run, optional
        The robots and q (metres, radians) to run on; default
        :func:`~kinematics.grading.runs.standard_runs`.
    helpers : mapping of str to str, optional
        ``.m`` files the course template provides (the submission's own win).
    limits : SandboxLimits, optional
        CPU, memory, processes, output and wall clock of the run.
    sandbox : bool
        Run in the sandbox (False: only the resource limits bound it).

    Returns
    -------
    Grade
        The verdict, each method's, and the error that stopped the run.

    Raises
    ------
    GradingUnavailableError
        No Octave, or no sandbox while one is asked for.
    """
    problem = grading_unavailable(sandbox=sandbox)
    if problem is not None:
        raise GradingUnavailableError(problem)
    runs = standard_runs() if runs is None else runs
    limits = limits or SandboxLimits()
    holder, folder, tag = _work_folder(submission, helpers or {}, runs)
    with holder:
        try:
            outcome = run(folder, OCTAVE, limits, sandbox=sandbox)
        except SandboxUnavailableError as exc:
            raise GradingUnavailableError(str(exc)) from None
    output = read_output(outcome.output, tag)
    stop = _stop(outcome, output.last_call, runs, limits, output.finished)
    observations = _propagated(output.observations, runs)
    signatures = _signatures(submission.files)
    methods = [grade_method(method, runs, observations, signatures, stop, output.last_call)
               if cls in submission.classes else MethodGrade(method, "missing")
               for cls, method in METHODS]
    return Grade(submission.name, _verdict(methods), methods, _error(methods, stop),
                 outcome.seconds)


def _verdict(methods: Sequence[MethodGrade]) -> Verdict:
    graded = [m for m in methods if m.verdict != "missing"]
    if any(m.verdict == "error" for m in graded):
        return "error"
    return "correct" if all(m.verdict == "correct" for m in graded) else "wrong"


def _error(methods: Sequence[MethodGrade], stop: Diagnosed | None) -> Raised | None:
    """The stop, or the first error a method raised, as the JSON's ``error``."""
    if stop is not None:
        return Raised("", stop.message, "", 0, "")
    return next((m.error for m in methods if m.verdict == "error" and m.error is not None),
                None)


def grade_submissions(submissions: Iterable[Submission], *, workers: int = 2, **options: Any
                      ) -> list[Grade]:
    """:func:`grade_submission` for each submission, ``workers`` at a time.

    Parameters
    ----------
    submissions : iterable of Submission
        A class's submissions.
    workers : int
        How many are graded at once (each an Octave of its own).
    options : Any
        :func:`grade_submission`'s keywords, the same for every one.

    Returns
    -------
    list of Grade
        In the submissions' order.
    """
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(lambda s: grade_submission(s, **options), submissions))
