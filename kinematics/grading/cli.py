"""``kinematics-grade``: grade students' MATLAB classes in a sandboxed Octave.

``kinematics-grade SUBMISSION... [--robot NAME | --chain FILE] [--helpers DIR] [--json]
[--csv FILE] [--feedback DIR] [--format md|pdf] [--timeout S]``. A submission is a folder, a
zip or ``.m`` files; a folder of submission folders (or zips) is a class, graded in parallel.
Exit status 2: a bad argument, or no Octave or sandbox here (``--no-sandbox`` runs without
one, bounded only by resource limits: for your own code, never for others').
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from ..exceptions import KinematicsError
from ..robots import get_robot
from .feedback import write_csv, write_feedback
from .grader import Grade, GradingUnavailableError, grade_submissions, grading_unavailable
from .runs import Run, standard_runs
from .sandbox import SandboxLimits
from .submission import (
    Submission,
    class_folders,
    is_class_folder,
    submission_from_files,
    submission_from_path,
)

__all__ = ["main", "run"]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="kinematics-grade", description=__doc__.split(
        "\n\n")[0].strip("`"))
    parser.add_argument("submissions", nargs="+", metavar="SUBMISSION", type=Path,
                        help="a folder, a zip or .m files; a folder of them is a class")
    robot = parser.add_mutually_exclusive_group()
    robot.add_argument("--robot", default="assignment2",
                       help="the built-in robot standing for the course arm")
    robot.add_argument("--chain", type=Path,
                       help="a chain (JSON, the service's form) standing for the course arm")
    parser.add_argument("--helpers", type=Path,
                        help="a folder of .m functions the course template provides")
    parser.add_argument("--json", action="store_true", help="one JSON line a submission")
    parser.add_argument("--csv", type=Path, help="write the class's CSV here")
    parser.add_argument("--feedback", type=Path, help="write each student's page here")
    parser.add_argument("--format", choices=["md", "pdf"], default="md",
                        help="the feedback pages' format")
    parser.add_argument("--timeout", type=float, default=SandboxLimits.wall_seconds,
                        help="wall-clock seconds a submission may take")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                        help="submissions graded at once")
    parser.add_argument("--no-sandbox", action="store_true",
                        help="run Octave without the sandbox (resource limits only)")
    return parser


def _submissions(paths: Sequence[Path]) -> list[Submission]:
    """One submission of loose .m files, else one a path (a class folder: one a member)."""
    if all(p.suffix == ".m" and p.is_file() for p in paths):
        return [submission_from_files(paths[0].parent.name or "submission",
                           {p.name: p.read_bytes() for p in paths})]
    found = []
    for path in paths:
        if not path.exists():
            raise KinematicsError(f"{path}: no such file or folder")
        members = class_folders(path) if is_class_folder(path) else [path]
        found += [submission_from_path(member) for member in members]
    return found


def _runs(args: argparse.Namespace) -> list[Run]:
    """The course arm, or ``--robot``'s or ``--chain``'s robot in its place, then the general
    chains."""
    if args.chain is not None:
        from ..formats import chain_from_dict

        chain = chain_from_dict(json.loads(args.chain.read_text()))
        q, label = None, f"the chain {args.chain.name}"
    elif args.robot != "assignment2":
        robot = get_robot(args.robot)
        chain, q, label = robot.chain, robot.q, f"the robot {robot.name}"
    else:
        return standard_runs()
    if any(kind.course_code is None for kind in chain.joint_types):
        raise KinematicsError(f"{label} has fixed joints: the course template's jointType "
                              "holds only 0 (revolute) and 1 (prismatic)")
    return standard_runs(chain, q, label)


def _summary(grade: Grade) -> str:
    parts = [f"{grade.submission}: {grade.verdict} ({grade.seconds:.1f} s)"]
    for m in grade.methods:
        codes = ", ".join(d.code for d in m.diagnoses)
        parts.append(f"  {m.method}: {m.verdict}" + (f" [{codes}]" if codes else "")
                     + (f" on {m.shown_on}" if m.shown_on else ""))
    return "\n".join(parts)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; returns the exit status."""
    args = _parser().parse_args(argv)
    problem = grading_unavailable(sandbox=not args.no_sandbox)
    if problem is not None:
        print(f"kinematics-grade: {problem} (--no-sandbox runs without one)", file=sys.stderr)
        return 2
    try:
        submissions = _submissions(args.submissions)
        helpers = {} if args.helpers is None else {
            p.name: p.read_text() for p in sorted(args.helpers.glob("*.m"))}
        runs = _runs(args)
    except (KinematicsError, OSError) as exc:
        print(f"kinematics-grade: {exc}", file=sys.stderr)
        return 2
    limits = SandboxLimits(wall_seconds=args.timeout)
    try:
        grades = grade_submissions(submissions, workers=max(1, args.workers), runs=runs,
                           helpers=helpers, limits=limits, sandbox=not args.no_sandbox)
    except GradingUnavailableError as exc:
        print(f"kinematics-grade: {exc}", file=sys.stderr)
        return 2
    for grade in grades:
        print(json.dumps(grade.as_json()) if args.json else _summary(grade), flush=True)
    if args.csv is not None:
        write_csv(grades, args.csv)
    if args.feedback is not None:
        write_feedback(grades, args.feedback, args.format)
    return 0


def run() -> None:
    """The console script's entry point."""
    sys.exit(main())
