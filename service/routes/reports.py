"""The report, rendered by the same code as the ``kinematics-report`` command."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import Response

from service.routes.kinematics import ERRORS
from service.server.dispatch import WorkRoute, endpoint

router = APIRouter(prefix="/v1", tags=["reports"], route_class=WorkRoute)

router.post(
    "/report",
    summary="The assignment-style report (Markdown, LaTeX or PDF)",
    operation_id="get_report",
    response_class=Response,
    response_model=None,
    responses={**ERRORS, 200: {
        "description": "The report. Markdown shows the figures as data-URI SVG images; LaTeX "
        "draws them with TikZ and compiles with pdfLaTeX, XeLaTeX or LuaLaTeX; PDF is set by "
        "Typst (pdf_engine typst, built in) or is the LaTeX compiled by LuaLaTeX (pdf_engine "
        "lualatex).",
        "content": {"text/markdown": {"schema": {"type": "string"}},
                    "application/x-latex": {"schema": {"type": "string"}},
                    "application/pdf": {"schema": {"type": "string", "format": "binary"}}},
    }, 501: {"description": "pdf_engine lualatex asked of a server without LuaLaTeX.",
             "content": {"application/json": {"schema": {
                 "$ref": "#/components/schemas/ErrorResponse"}}}}},
)(endpoint("report"))
