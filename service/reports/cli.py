"""``kinematics-report``: the assignment's report, written from the model.

Examples::

    kinematics-report                                  # Markdown of the assignment arm
    kinematics-report --format pdf --output report.pdf
    kinematics-report --chain robot.json --q "0, 0.5, 0.1" --frame 3 --wrt 5 --format latex
    kinematics-report --check answers.txt              # + "Checked against your answers"
"""

from __future__ import annotations

import argparse
import datetime
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import kinematics as K
from service.reports.answers_file import AnswersFileError, load_answers
from service.reports.context import ReportInput, UnprintableCharacterError, build_context, user_text
from service.reports.engines import DEFAULT_ENGINE, ENGINES, PdfError
from service.reports.motion import (
    COURSE_TOOL_ORIGIN,
    COURSE_TOOL_YPR,
    MotionInput,
    build_motion_context,
)
from service.reports.pdf import motion_pdf, report_pdf
from service.reports.render import FIGURES, figure_svgs, render, render_motion, templates_dir


class UsageError(Exception):
    """Bad arguments or input file: printed, exit status 2."""


def _parse_q(text: str) -> list[float]:
    try:
        value = json.loads(text if text.strip().startswith("[") else f"[{text}]")
    except json.JSONDecodeError as exc:
        raise UsageError(f"--q: expected numbers like '0.1, 0.2' or '[0.1, 0.2]' ({exc})") from exc
    if not isinstance(value, list):
        raise UsageError("--q: expected a list of numbers")
    return value


def _load_chain_file(path: str) -> tuple[dict[str, Any], Any]:
    """(chain spec, q or None) from a chain file or a whole request body."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise UsageError(f"--chain {path}: {exc}") from exc
    if isinstance(data, dict) and "chain" in data:
        return data["chain"], data.get("q")
    return data, None


def report_request(args: argparse.Namespace) -> ReportInput:
    """The chain, q and frame pair that the arguments ask for."""
    q: Any
    if args.chain is None:
        robot = K.get_robot("assignment2")
        chain, q = robot.chain, robot.q.tolist()
    else:
        spec, q = _load_chain_file(args.chain)
        chain = _chain_from_file(args.chain, spec)
    if args.q is not None:
        q = _parse_q(args.q)
    if q is None:
        raise UsageError("no q: give --q, or a chain file holding {\"chain\": ..., \"q\": ...}")
    answers = () if args.check is None else tuple(load_answers(args.check, chain))
    return ReportInput(chain=chain, q=q, frame=_frame(chain, args.frame), answers=answers,
                       wrt=_frame(chain, args.wrt), title=args.title, author=args.author,
                       group=args.group, paper=args.paper,
                       date=datetime.date.today().strftime("%d %B %Y")
                       if args.date == "today" else args.date)


def _chain_from_file(path: str, spec: dict[str, Any]) -> K.Chain:
    """The chain of a chain file, validated as the service validates a request's chain. The
    service's schemas (pydantic, FastAPI) are imported here, only when a file is given: the
    assignment's report starts without them."""
    from pydantic import ValidationError

    from service.api.chains import chain_from_spec
    from service.api.errors import RequestError, message
    from service.api.schemas import ChainSpec
    from service.settings import get_settings
    try:
        return chain_from_spec(ChainSpec.model_validate(spec), get_settings())
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise UsageError(f"--chain {path}: {where}: {message(first)}") from exc
    except RequestError as exc:
        raise UsageError(f"--chain {path}: {exc.msg}") from exc


def _frame(chain: K.Chain, text: str | None) -> str | int | None:
    """A frame argument: a frame's name, else (digits) its index, as in HTTP's ``0`` or
    ``"b"``."""
    if text is None or text in chain.frame_aliases or not text.isdigit():
        return text
    return int(text)


def _check_output(output: Path) -> None:
    """Refuse an output that is a folder. Every file a command writes (the report, and beside
    a Markdown report its figures ``<stem>-<name>.svg``) is overwritten, as TeX and pandoc
    overwrite theirs, so the same command runs twice."""
    if output.is_dir():
        raise UsageError(f"--output {output}: is a folder; give a file name, e.g. report.md")


def _write_pdf(pdf: bytes, output: Path | None, default: str) -> None:
    target = output or Path(default)
    target.write_bytes(pdf)
    print(f"wrote {target}", file=sys.stderr)


def _write_files(files: dict[Path, str]) -> None:
    """Write each file (text, UTF-8) and say so on stderr."""
    for path, text in files.items():
        path.write_text(text, encoding="utf-8")
        print(f"wrote {path}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="kinematics-report", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--format", choices=["markdown", "latex", "pdf"], default="markdown")
    parser.add_argument("--output", "-o", help="file to write (text formats: stdout without it;"
                        " pdf: report.pdf)")
    parser.add_argument("--chain", help="JSON file: a chain, or a request body {chain, q}")
    parser.add_argument("--q", help="configuration, e.g. '0.785, -0.785, 0, -0.785, 0, 0.15, 0'")
    parser.add_argument("--frame", help="frame c of the frame-to-frame transform aTc (default 3)")
    parser.add_argument("--wrt", help="frame a of aTc (default 5)")
    parser.add_argument("--title", help="title (default: the chain's name)")
    parser.add_argument("--author", help="author(s) on the title page")
    parser.add_argument("--group", help="group on the title page")
    parser.add_argument("--date", help="date on the title page: text, or 'today' "
                        "(default: none)")
    parser.add_argument("--paper", choices=["a4", "letter"], default="a4",
                        help="paper size of the LaTeX and PDF report (default a4)")
    parser.add_argument("--pdf-engine", choices=ENGINES, default=DEFAULT_ENGINE,
                        help="pdf: typst (built in, the default) or lualatex (the .tex "
                        "compiled by the system's TeX Live)")
    parser.add_argument("--check", metavar="FILE",
                        help="a student's answers to check (MATLAB/Octave output as it "
                        "printed, or JSON as POST /v1/check takes them): the report gains a "
                        "section 'Checked against your answers'")
    parser.add_argument("--pandoc-filter", action="store_true",
                        help="print the path of the pandoc Lua filter that reads the Markdown "
                        "report's math with pandoc older than 3.1, and exit")
    parser.add_argument("--assignment", choices=["geometry", "motion"], default="geometry",
                        help="geometry: direct kinematics (assignment 2); motion: tool frame, "
                        "cartesian control and its simulation (the next assignment)")
    parser.add_argument("--goal", help="motion: the tool's goal 'x y z yaw pitch roll' (m, "
                        "rad; default: the tool's pose at q + (0.3, -0.2, 0.1, 0.2, 0.3, 0.02, "
                        "-0.2))")
    parser.add_argument("--gains", default="2,2", help="motion: 'k_a,k_l' (default 2,2)")
    parser.add_argument("--duration", type=float, default=20.0, help="motion: seconds (20)")
    args = parser.parse_args(argv)
    if args.pandoc_filter:
        print(templates_dir() / "gfm-math.lua")
        return 0
    if args.assignment == "motion":
        return _motion(args)
    try:
        output = Path(args.output) if args.output else None
        figures = {name: output.with_name(f"{output.stem}-{name}.svg")
                   for name in FIGURES} if output is not None else {}
        if output is not None:
            _check_output(output)
        request = report_request(args)
        context = build_context(request)
        if args.format == "pdf":
            _write_pdf(report_pdf(context, fields=user_text(request), engine=args.pdf_engine),
                       output, "report.pdf")
        elif args.format == "latex":
            _write(render("latex", context), output)
        elif output is not None:
            _write_files({figures[name]: svg for name, svg in figure_svgs(context).items()})
            _write(render("markdown", context,
                          figure_hrefs={name: path.name for name, path in figures.items()}),
                   output)
        else:
            _write(render("markdown", context), None)
    except (UsageError, K.KinematicsError, PdfError, UnprintableCharacterError,
            AnswersFileError, OSError) as exc:
        print(f"kinematics-report: error: {exc}", file=sys.stderr)
        return 2
    return 0


def _motion(args: argparse.Namespace) -> int:
    """The motion report: simulate the tool to the goal, then write it."""
    try:
        spec = report_request(args)
        q = np.array(spec.q, dtype=np.float64)
        chain = spec.chain
        gains = [float(g) for g in args.gains.split(",")]
        if len(gains) != 2:
            raise UsageError("--gains: expected 'k_a,k_l'")
        if args.goal is None:
            offset = np.array([0.3, -0.2, 0.1, 0.2, 0.3, 0.02, -0.2])[:chain.dof]
            offset = np.pad(offset, (0, chain.dof - len(offset)))
            tool = K.with_tool(chain, ypr=COURSE_TOOL_YPR, origin=COURSE_TOOL_ORIGIN)
            goal = np.array(K.transform_wrt_base(tool, q + offset, "t"))
        else:
            values = [float(v) for v in args.goal.replace(",", " ").split()]
            if len(values) != 6:
                raise UsageError("--goal: expected 'x y z yaw pitch roll'")
            goal = K.transform_from(K.rotation_from_ypr(*values[3:]), values[:3])
        context = build_motion_context(MotionInput(chain=chain, q0=q, goal=goal,
                                                   k_a=gains[0], k_l=gains[1],
                                                   duration=args.duration, title=args.title))
        output = Path(args.output) if args.output else None
        if output is not None:
            _check_output(output)
        if args.format == "pdf":
            _write_pdf(motion_pdf(context, engine=args.pdf_engine), output, "motion.pdf")
        elif args.format == "latex":
            _write(render_motion("latex", context), output)
        elif output is None:
            _write(render_motion("markdown", context), None)
        else:
            images = {plot.name: output.with_name(f"{output.stem}-{plot.name}.svg")
                      for plot in context["plots"]}
            _write_files({images[plot.name]: plot.svg() for plot in context["plots"]})
            _write(render_motion("markdown", context,
                                 {name: path.name for name, path in images.items()}), output)
    except (UsageError, ValueError, K.KinematicsError, PdfError, OSError) as exc:
        print(f"kinematics-report: error: {exc}", file=sys.stderr)
        return 2
    return 0


def _write(text: str, output: Path | None) -> None:
    if output is None:
        sys.stdout.write(text)
    else:
        _write_files({output: text})



def run() -> None:
    """Console-script entry point."""
    sys.exit(main())
