"""The FastAPI application."""

from __future__ import annotations

from fastapi import FastAPI

from . import errors
from .limits import BodySizeLimit
from .routers import health, kinematics, reports, robots
from .settings import Settings, get_settings

DESCRIPTION = """
Geometry and direct kinematics of serial manipulators.

Send a chain (zero-configuration transforms `iTj_0` and joint types, course form) or the
name of a built-in robot, and q: one configuration or a list of them. Metres and radians;
matrices are row-major nested lists. Joint j turns about (revolute) or slides along
(prismatic) the z axis of frame j. Jacobian rows are angular first, `wx wy wz vx vy vz`,
unless `rows` says `linear_first`; every response labels its rows, columns and frames.

Every 4xx body is `{"detail": [{"loc": [...], "msg": "...", "type": "..."}]}`.
"""


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the app; ``settings`` default to the environment (``KINEMATICS_*``)."""
    settings = settings or get_settings()
    app = FastAPI(
        title="Kinematics service",
        version="0.1.0",
        description=DESCRIPTION,
    )
    app.state.settings = settings
    errors.install(app)
    app.add_middleware(BodySizeLimit, max_bytes=settings.max_body_bytes)
    app.include_router(health.router)
    app.include_router(kinematics.router)
    app.include_router(robots.router)
    app.include_router(reports.router)
    return app
