"""Probes and metrics: liveness, readiness, Prometheus."""

from __future__ import annotations

from typing import Any, Literal

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel

from service.server.dispatch import StaticRoute
from service.server.observability import METRICS

router = APIRouter(tags=["health"], route_class=StaticRoute)


@router.head("/healthz", summary="Liveness probe (status only)", operation_id="head_health",
             response_class=Response, responses={200: {"description": "Alive; no body."}})
async def healthz_head() -> Response:
    """200 while the process serves requests, without a body."""
    return Response(status_code=200)


_OK = b'{"status":"ok"}'


class Health(BaseModel):
    """Liveness."""

    status: Literal["ok"]


@router.get("/healthz", summary="Liveness probe", operation_id="get_health",
            response_class=Response, responses={200: {"model": Health}})
async def healthz() -> Response:
    """Answers ``{"status": "ok"}`` while the process serves requests (its kernels are
    compiled before it starts serving)."""
    return Response(_OK, media_type="application/json")


_STARTING: dict[int | str, dict[str, Any]] = {
    503: {"description": "Still warming up: compute processes starting."}}


@router.head("/readyz", summary="Readiness probe (status only)", operation_id="head_readiness",
             response_class=Response, responses={
                 200: {"description": "Ready; no body."},
                 503: {"description": "Still warming up; no body."}})
async def readyz_head(request: Request) -> Response:
    """200 once the compute processes are warm, 503 before; without a body."""
    pool = request.app.state.pool
    return Response(status_code=200 if pool is not None and pool.ready else 503)


@router.get("/readyz", summary="Readiness probe", operation_id="get_readiness",
            responses=_STARTING)
async def readyz(request: Request) -> JSONResponse:
    """200 once the compute processes are up and warm, 503 before (and while one that was
    replaced restarts)."""
    pool = request.app.state.pool
    ready = pool is not None and pool.ready
    return JSONResponse({"status": "ready" if ready else "starting",
                         "compute_processes_in_flight": 0 if pool is None else pool.in_flight},
                        status_code=200 if ready else 503)


@router.get("/metrics", summary="Prometheus metrics", operation_id="get_metrics",
            response_class=Response,
            responses={200: {"content": {"text/plain": {"schema": {"type": "string"}}},
                             "description": "Metrics in the Prometheus text format."}})
async def metrics() -> Response:
    """Requests by route, method and status; latency histograms; requests in flight;
    refusals by reason; chain-cache hits and misses. With several workers, their sum."""
    body, media_type = METRICS.exposition()
    return Response(body, media_type=media_type)
