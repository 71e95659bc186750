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
    """Answers ``{"status": "ok"}`` while the process serves requests, from its first second
    (its kernels may still be being prepared: ``/readyz`` tells)."""
    return Response(_OK, media_type="application/json")


_STARTING: dict[int | str, dict[str, Any]] = {
    503: {"description": "Still starting: `reason` says what is left (the compiled kernels "
          "being prepared, with the step; compute processes starting)."}}


def not_ready(request: Request) -> str:
    """Why the app is not ready yet ("" once it is): its kernels still being prepared, or its
    compute processes starting."""
    preparation, pool = request.app.state.preparation, request.app.state.pool
    if preparation is None or pool is None:
        return "starting"
    if not preparation.done:
        return str(preparation.reason)
    return str(pool.reason)


@router.head("/readyz", summary="Readiness probe (status only)", operation_id="head_readiness",
             response_class=Response, responses={
                 200: {"description": "Ready; no body."},
                 503: {"description": "Still starting; no body."}})
async def readyz_head(request: Request) -> Response:
    """200 once the kernels are prepared and the compute processes warm, 503 before; without
    a body."""
    return Response(status_code=503 if not_ready(request) else 200)


@router.get("/readyz", summary="Readiness probe", operation_id="get_readiness",
            responses=_STARTING)
async def readyz(request: Request) -> JSONResponse:
    """200 once the compiled kernels are prepared and the compute processes are up and warm;
    503 before (and while one that was replaced restarts), with the reason."""
    reason = not_ready(request)
    pool = request.app.state.pool
    body = {"status": "starting", "reason": reason} if reason else {"status": "ready"}
    return JSONResponse({**body, "compute_processes_in_flight": 0 if pool is None
                         else pool.in_flight}, status_code=503 if reason else 200)


@router.get("/metrics", summary="Prometheus metrics", operation_id="get_metrics",
            response_class=Response,
            responses={200: {"content": {"text/plain": {"schema": {"type": "string"}}},
                             "description": "Metrics in the Prometheus text format."}})
async def metrics() -> Response:
    """Requests by route, method and status; latency histograms; requests in flight;
    refusals by reason; chain-cache hits and misses. With several workers, their sum."""
    body, media_type = METRICS.exposition()
    return Response(body, media_type=media_type)
