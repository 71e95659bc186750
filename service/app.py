"""The FastAPI application."""

from __future__ import annotations

import asyncio
import contextlib
import gc
import os
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from importlib.metadata import version
from typing import Any

from fastapi import FastAPI
from prometheus_client import multiprocess

import kinematics as K
from kinematics import Progress
from service.api import errors, limits, pipeline
from service.api.chains import ChainCache, ChainResolver
from service.routes import answers, grading, health, kinematics, reports, robots, web
from service.server.guard import BodyGuard
from service.server.observability import METRICS, Observability, configure_logging
from service.server.path_index import PathIndex
from service.server.pool import ComputePool
from service.server.preparation import Preparation
from service.settings import Settings, get_settings

DESCRIPTION = """
Geometry and direct kinematics of serial manipulators.

Send a chain (zero-configuration transforms `iTj_0` and joint types, course form) or the
name of a built-in robot, and q: one configuration or a list of them. Metres and radians;
matrices are row-major nested lists. Joint j turns about (revolute) or slides along
(prismatic) the z axis of frame j. Jacobian rows are angular first, `wx wy wz vx vy vz`,
unless `rows` says `linear_first`; every response labels its rows, columns and frames.

Every request's answer size is estimated before any work and refused (422) beyond the
response budget; large requests are computed in separate processes, within a deadline.
Every 4xx and 5xx body is `{"detail": [{"loc": [...], "msg": "...", "type": "..."}]}`.
"""


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the app; ``settings`` default to the environment (``KINEMATICS_*``). They govern
    everything the app does: its schema's limits and OpenAPI document, its budgets, its
    compute processes.

    The routes modules' routes are placed on the app's own router, not included: FastAPI
    walks an included router as a level of its own on every request (16 µs of a probe
    measured, a sixth of its cost); the routes keep their prefixes, tags and responses."""
    settings = settings or get_settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        K.set_threads(1)  # the event loop answers small requests only

        def prepare(progress: Progress) -> None:
            K.warm_up(progress=progress)  # compiled (or loaded) before /readyz says ready
            pipeline.warm(app.state.resolver)
            gc.collect()  # what the warm-up left over; the rest set aside for good, so that a
            gc.freeze()  # full collection on the loop scans only what came after (336 ms: 3 ms)

        app.state.preparation = Preparation(prepare)
        app.state.pool = ComputePool(settings)

        async def compute_processes() -> None:
            if await app.state.preparation.wait():  # after: they load the kernels compiled
                app.state.pool.start()

        app.state.preparation.start()  # in the background: the probes answer meanwhile
        starting = asyncio.get_running_loop().create_task(compute_processes())
        try:
            yield
        finally:
            starting.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await starting
            await app.state.pool.close()
            if os.environ.get("PROMETHEUS_MULTIPROC_DIR"):  # this worker's gauges end here
                multiprocess.mark_process_dead(os.getpid())  # type: ignore[no-untyped-call]

    configure_logging(settings.log_level)
    telemetry = settings.opentelemetry
    app = FastAPI(title="Kinematics service", version=version("kinematics-service"),
                  description=DESCRIPTION, lifespan=lifespan,
                  docs_url=None, redoc_url=None,  # web.py serves both
                  telemetry={"tracing": telemetry, "metrics": telemetry, "logs": telemetry})
    app.state.settings = settings
    app.state.pool = None
    app.state.preparation = None  # the lifespan's (none without one)
    app.state.resolver = ChainResolver(settings, ChainCache(settings.chain_cache_size,
                                                            METRICS.chain_lookup))
    errors.install(app)
    app.add_middleware(BodyGuard, max_bytes=settings.max_body_bytes)
    app.add_middleware(Observability)
    for module in (health, kinematics, robots, reports, answers, grading, web):
        app.router.routes.extend(module.router.routes)  # flat: see below
    app.mount("/static", web.static_files(), name="static")
    app.router.routes.insert(0, PathIndex(app.router.routes))  # after every route is in

    def openapi() -> dict[str, Any]:
        """The OpenAPI document, its limits those of ``settings`` (built once)."""
        if app.openapi_schema is None:
            with limits.using(settings):
                app.openapi_schema = FastAPI.openapi(app)
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
    return app
