"""The report, rendered by the same code as the ``kinematics-report`` command."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import Response

from .. import operations
from ..routing import WorkRoute
from .kinematics import ERRORS

router = APIRouter(prefix="/v1", tags=["reports"], route_class=WorkRoute)

router.post(
    "/report",
    summary="The assignment-style report (Markdown or LaTeX)",
    operation_id="get_report",
    response_class=Response,
    response_model=None,
    responses={**ERRORS, 200: {
        "description": "The report. Markdown embeds the figure as inline SVG; LaTeX draws it "
        "with TikZ.",
        "content": {"text/markdown": {"schema": {"type": "string"}},
                    "application/x-latex": {"schema": {"type": "string"}}},
    }},
)(operations.report)
