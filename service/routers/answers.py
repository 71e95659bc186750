"""Check a student's answers (the operation lives in ``service.operations``)."""

from __future__ import annotations

from fastapi import APIRouter

from .. import operations
from ..responses import ArrayJSONResponse
from ..routing import WorkRoute
from ..schemas import CheckResponse
from .kinematics import ERRORS

router = APIRouter(prefix="/v1", tags=["answers"], responses=ERRORS,
                   default_response_class=ArrayJSONResponse, route_class=WorkRoute)

router.post("/check", response_model=CheckResponse, summary="Check a student's answers",
            operation_id="check_answers")(operations.check)
