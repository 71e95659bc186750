"""The built-in robots."""

from __future__ import annotations

from fastapi import APIRouter

import kinematics as K

from ..convert import chain_spec
from ..errors import RequestError
from ..schemas import ErrorResponse, RobotDetail, RobotSummary

router = APIRouter(prefix="/v1/robots", tags=["robots"])


def _summary(robot: K.Robot) -> dict[str, object]:
    return {"name": robot.name, "description": robot.description, "source": robot.source,
            "dof": robot.chain.dof, "links": robot.chain.n_links}


@router.get("", summary="List the built-in robots")
async def list_robots() -> list[RobotSummary]:
    """Every robot a request can name in its `robot` field."""
    return [RobotSummary.model_validate(_summary(factory())) for factory in K.ROBOTS.values()]


@router.get("/{name}", summary="One built-in robot: its chain and default q",
            responses={404: {"model": ErrorResponse, "description": "No robot of that name."}})
async def get_robot(name: str) -> RobotDetail:
    """The robot's chain in course form (usable as a request's `chain`) and its default q."""
    try:
        robot = K.get_robot(name)
    except K.UnknownRobotError as exc:
        raise RequestError(("path", "name"), str(exc), "unknown_robot", status=404) from exc
    return RobotDetail.model_validate(
        {**_summary(robot), "chain": chain_spec(robot.chain), "q": robot.q.tolist()}
    )
