"""The built-in robots."""

from __future__ import annotations

from collections.abc import Awaitable, Callable
from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import Response

import kinematics as K
from service.api.errors import RequestError
from service.api.schemas import ErrorResponse, RobotDetail, RobotSummary
from service.server.dispatch import StaticRoute

router = APIRouter(prefix="/v1/robots", tags=["robots"], route_class=StaticRoute)

NOT_FOUND: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorResponse, "description": "No robot of that name."},
    422: {"model": ErrorResponse, "description": "Invalid path: `loc` names it."}}
XML_TYPES = ("application/xml", "text/xml")
"""URDF and MJCF are XML: application/xml (RFC 7303), or its alias text/xml, which more client
generators read as text."""


def _robot(name: str) -> K.Robot:
    try:
        return K.get_robot(name)
    except K.UnknownRobotError as exc:
        raise RequestError(("path", "name"), str(exc), "unknown_robot", status=404) from exc


def _summary(robot: K.Robot) -> dict[str, object]:
    return {"name": robot.name, "description": robot.description, "source": robot.source,
            "dof": robot.chain.dof, "links": robot.chain.n_links}


@router.get("", summary="List the built-in robots", operation_id="list_robots")
async def list_robots() -> list[RobotSummary]:
    """Every robot a request can name in its `robot` field."""
    return [RobotSummary.model_validate(_summary(factory())) for factory in K.ROBOTS.values()]


@router.get("/{name}", summary="One built-in robot: its chain and default q",
            response_model_exclude_none=True, operation_id="get_robot", responses=NOT_FOUND)
async def get_robot(name: str) -> RobotDetail:
    """The robot's chain in course form (usable as a request's `chain`) and its default q."""
    robot = _robot(name)
    return RobotDetail.model_validate(
        {**_summary(robot), "chain": K.chain_to_dict(robot.chain), "q": robot.q.tolist()}
    )


def _xml_route(form: str, write: Callable[[K.Chain], str], description: str
               ) -> Callable[[str, Request], Awaitable[Response]]:
    """``GET /v1/robots/{name}/<form>``: the chain written by ``write``, as application/xml,
    or text/xml (the same document) when the Accept header prefers it."""

    async def endpoint(name: str, request: Request) -> Response:
        accept = request.headers.get("accept", "")
        text = "text/xml" in accept and "application/xml" not in accept
        return Response(write(_robot(name).chain),
                        media_type=XML_TYPES[1] if text else XML_TYPES[0])

    endpoint.__doc__ = description
    return router.get(
        f"/{{name}}/{form}", summary=f"One built-in robot as {form.upper()}",
        response_class=Response, operation_id=f"get_robot_{form}", responses={
            **NOT_FOUND, 200: {
                "content": {media: {"schema": {"type": "string"}} for media in XML_TYPES},
                "description": f"The robot's chain as {form.upper()}: application/xml, or "
                "text/xml (the same document) when the Accept header prefers it."}})(endpoint)


get_robot_urdf = _xml_route(
    "urdf", K.chain_to_urdf, "The chain written as URDF (one link per frame, axes along z); it "
    "reads back, here or in any URDF tool, as the same chain.")
get_robot_mjcf = _xml_route(
    "mjcf", K.chain_to_mjcf, "The chain written as MJCF that MuJoCo loads (one body per frame, "
    "nested; hinge and slide joints along z; ranges in radians where the robot has limits); "
    "it reads back as the same chain.")
