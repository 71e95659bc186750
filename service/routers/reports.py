"""The report, rendered by the same code as the ``kinematics-report`` command."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import Response

from ..convert import frame_name, problem_from
from ..deps import SettingsDep
from ..errors import RequestError, at
from ..reports.context import ReportInput, build_context
from ..reports.render import render
from ..responses import ArrayJSONRoute
from ..schemas import ReportRequest
from .kinematics import ERRORS

MEDIA_TYPES = {"markdown": "text/markdown; charset=utf-8", "latex": "application/x-latex"}

router = APIRouter(prefix="/v1", tags=["reports"], route_class=ArrayJSONRoute)


@router.post(
    "/report",
    summary="The assignment-style report (Markdown or LaTeX)",
    response_class=Response,
    responses={**ERRORS, 200: {
        "description": "The report. Markdown embeds the figure as inline SVG; LaTeX draws it "
        "with TikZ.",
        "content": {"text/markdown": {"schema": {"type": "string"}},
                    "application/x-latex": {"schema": {"type": "string"}}},
    }},
)
async def report(request: ReportRequest, settings: SettingsDep) -> Response:
    """The chain, its zero-configuration and updated transforms, bTe and a frame-to-frame
    transform, the end-effector Jacobian with a finite-difference check, and a figure."""
    problem = problem_from(request, settings)
    if problem.batch:
        raise RequestError(("body", "q"), "a report takes one configuration, not a batch",
                           "batch_not_supported")
    frame = wrt = None
    if request.frame is not None:
        frame = frame_name(problem.chain, request.frame, "body", "frame")
    if request.wrt is not None:
        wrt = frame_name(problem.chain, request.wrt, "body", "wrt")
    with at("body"):
        context = build_context(ReportInput(chain=problem.chain, q=problem.q, frame=frame,
                                            wrt=wrt, title=request.title))
    return Response(render(request.format, context), media_type=MEDIA_TYPES[request.format])
