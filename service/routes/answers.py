"""Check a student's answers (the operation lives in ``service.api.operations``)."""

from __future__ import annotations

from fastapi import APIRouter

from service.api.responses import ArrayJSONResponse
from service.api.schemas import CheckResponse
from service.routes.kinematics import ERRORS
from service.server.dispatch import WorkRoute, endpoint

router = APIRouter(prefix="/v1", tags=["answers"], responses=ERRORS,
                   default_response_class=ArrayJSONResponse, route_class=WorkRoute)

router.post("/check", response_model=CheckResponse, summary="Check a student's answers",
            operation_id="check_answers")(endpoint("check"))
