"""Direct geometry, frame-to-frame transforms and Jacobians (the operations live in
``service.api.operations``; this module only places them on paths)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from service.api.responses import ArrayJSONResponse
from service.api.schemas import (
    AnalysisResponse,
    ChainDescription,
    ErrorResponse,
    GeometryResponse,
    IKResponse,
    JacobianResponse,
    SimulateResponse,
    TrajectoryResponse,
    TransformResponse,
    VelocityResponse,
    WorkspaceResponse,
)
from service.server.dispatch import WorkRoute, endpoint

ERRORS: dict[int | str, dict[str, Any]] = {
    413: {"model": ErrorResponse, "description": "Request body over the size limit."},
    415: {"model": ErrorResponse, "description": "The body is not sent as application/json."},
    422: {"model": ErrorResponse, "description": "Invalid request, or an answer over the "
          "response budget: `loc` names the field."},
    503: {"model": ErrorResponse, "description": "Too many large requests at once, or the "
          "service still starting (see /readyz): retry after `Retry-After` seconds."},
    504: {"model": ErrorResponse, "description": "The request did not finish within the "
          "request timeout."},
}

router = APIRouter(prefix="/v1", tags=["kinematics"], responses=ERRORS,
                   default_response_class=ArrayJSONResponse, route_class=WorkRoute)

router.post("/chain", response_model=ChainDescription, summary="Describe a chain",
            operation_id="describe_chain")(endpoint("describe"))
router.post("/geometry", response_model=GeometryResponse, summary="Direct geometry",
            operation_id="get_geometry")(endpoint("geometry"))
router.post("/transform", response_model=TransformResponse, summary="Frame-to-frame transform",
            operation_id="get_transform")(endpoint("transform"))
router.post("/jacobian", response_model=JacobianResponse, summary="Geometric Jacobian",
            operation_id="get_jacobian")(endpoint("jacobian"))
router.post("/velocity", response_model=VelocityResponse, summary="Twist for joint velocities",
            operation_id="get_velocity")(endpoint("velocity"))
router.post("/analysis", response_model=AnalysisResponse,
            summary="Singularities and manipulability",
            operation_id="get_analysis")(endpoint("analysis"))
router.post("/ik", response_model=IKResponse, summary="Inverse kinematics",
            operation_id="solve_ik")(endpoint("ik"))
router.post("/workspace", response_model=WorkspaceResponse,
            summary="Workspace and manipulability map",
            operation_id="map_workspace")(endpoint("workspace"))
router.post("/simulate", response_model=SimulateResponse,
            summary="Kinematic simulation of cartesian control",
            operation_id="simulate_motion")(endpoint("simulate"))
router.post("/trajectory", response_model=TrajectoryResponse,
            summary="Joint or Cartesian trajectory",
            operation_id="plan_trajectory")(endpoint("trajectory"))
