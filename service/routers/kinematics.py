"""Direct geometry, frame-to-frame transforms and Jacobians."""

from __future__ import annotations

from typing import Any

import numpy as np
from fastapi import APIRouter

import kinematics as K

from ..convert import frame_name, jacobian_result, problem_from
from ..deps import SettingsDep
from ..responses import ArrayJSONResponse, ArrayJSONRoute
from ..schemas import (
    ErrorResponse,
    GeometryRequest,
    GeometryResponse,
    JacobianRequest,
    JacobianResponse,
    TransformRequest,
    TransformResponse,
)

ERRORS: dict[int | str, dict[str, Any]] = {
    413: {"model": ErrorResponse, "description": "Request body over the size limit."},
    422: {"model": ErrorResponse, "description": "Invalid request: `loc` names the field."},
}

router = APIRouter(prefix="/v1", tags=["kinematics"], responses=ERRORS,
                   default_response_class=ArrayJSONResponse, route_class=ArrayJSONRoute)


@router.post("/geometry", response_model=GeometryResponse, summary="Direct geometry")
async def geometry(request: GeometryRequest, settings: SettingsDep) -> ArrayJSONResponse:
    """Link transforms `iTj(q)` and base transforms `bTk(q)` of every frame (or of `frames`),
    plus, with `jacobian`, a Jacobian computed in the same pass. Batch q gives arrays with the
    configuration axis first."""
    problem = problem_from(request, settings)
    chain = problem.chain
    jacobian_frame = None
    if request.jacobian is not None:
        jacobian_frame = frame_name(chain, request.jacobian.frame, "body", "jacobian", "frame")
    frames = None
    if request.frames is not None:
        frames = [frame_name(chain, f, "body", "frames", i) for i, f in enumerate(request.frames)]
    kin = K.forward_kinematics(chain, problem.q, jacobian_of=jacobian_frame)
    body: dict[str, Any] = problem.info()
    if "link_transforms" in request.include:
        body["link_transforms"] = kin.link_transforms
    if "base_transforms" in request.include:
        if frames is None:
            body["base_frames"], body["base_transforms"] = list(chain.frame_names), \
                kin.base_transforms
        else:
            indices = [chain.frame_index(f) for f in frames]
            body["base_frames"] = frames
            body["base_transforms"] = np.ascontiguousarray(kin.base_transforms[..., indices, :, :])
    if request.jacobian is not None:
        body["jacobian"] = jacobian_result(kin, request.jacobian)
    return ArrayJSONResponse(body)


@router.post("/transform", response_model=TransformResponse, summary="Frame-to-frame transform")
async def transform(request: TransformRequest, settings: SettingsDep) -> ArrayJSONResponse:
    """`aTc = inv(bTa) · bTc`: the pose of `frame` (c) expressed in `wrt` (a). The assignment's
    `5T3` is `{"frame": "3", "wrt": "5"}`."""
    problem = problem_from(request, settings)
    target = frame_name(problem.chain, request.frame, "body", "frame")
    wrt = frame_name(problem.chain, 0 if request.wrt is None else request.wrt, "body", "wrt")
    kin = K.forward_kinematics(problem.chain, problem.q)
    return ArrayJSONResponse({**problem.info(), "frame": target, "wrt": wrt,
                              "transform": kin.transform(target, wrt)})


@router.post("/jacobian", response_model=JacobianResponse, summary="Geometric Jacobian")
async def jacobian(request: JacobianRequest, settings: SettingsDep) -> ArrayJSONResponse:
    """The 6 x dof geometric Jacobian of `frame` (default: the last frame) for the velocity of
    its origin, with row and column labels. Columns of joints after `frame` are zero."""
    problem = problem_from(request, settings)
    target = frame_name(problem.chain, request.frame, "body", "frame")
    kin = K.forward_kinematics(problem.chain, problem.q, jacobian_of=target)
    result = jacobian_result(kin, request, include_pose=request.include_pose)
    return ArrayJSONResponse({**problem.info(), "jacobian": result})
