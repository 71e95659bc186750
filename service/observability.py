"""What the service tells about itself: one JSON log line per request, a request id on every
answer, and Prometheus metrics.

The middleware here is the outermost layer, so it sees every answer, refusals included.
With several workers the metrics are prometheus-client's multiprocess kind: every worker
writes its values to files in ``PROMETHEUS_MULTIPROC_DIR`` (a private temporary folder that
``kinematics-service`` makes and removes), and ``/metrics`` answers their sum, whichever
worker is asked.
"""

from __future__ import annotations

import json
import logging
import os
import re
import sys
import time
from typing import Any

from prometheus_client import (
    CONTENT_TYPE_LATEST,
    CollectorRegistry,
    Counter,
    Gauge,
    Histogram,
    generate_latest,
    multiprocess,
)
from starlette.types import ASGIApp, Message, Receive, Scope, Send

REQUEST_ID = re.compile(r"[A-Za-z0-9._:\-]{1,128}")
"""A client's X-Request-ID is kept when it looks like this; otherwise one is generated."""

log = logging.getLogger("kinematics.access")


class Metrics:
    """The service's Prometheus metrics, in their own registry."""

    def __init__(self) -> None:
        self.registry = CollectorRegistry()
        self.requests = Counter("kinematics_requests", "Requests answered, by route, method "
                                "and status.", ["route", "method", "status"],
                                registry=self.registry)
        self.latency = Histogram(
            "kinematics_request_duration_seconds", "Time from request to last byte sent.",
            ["route", "method"], registry=self.registry,
            buckets=(0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5,
                     5, 10, 30))
        self.in_flight = Gauge("kinematics_requests_in_flight", "Requests being answered.",
                               registry=self.registry, multiprocess_mode="livesum")
        self.refusals = Counter("kinematics_refusals", "Requests refused, by reason.",
                                ["reason"], registry=self.registry)
        self.chain_cache = Counter("kinematics_chain_cache", "Inline chains looked up in the "
                                   "chain cache, by result.", ["result"], registry=self.registry)


    def exposition(self) -> tuple[bytes, str]:
        """The metrics in Prometheus's text format, and its media type: this process's, or
        with several workers every worker's summed (gauges: over the live ones)."""
        if os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
            registry = CollectorRegistry()
            multiprocess.MultiProcessCollector(registry)  # type: ignore[no-untyped-call]
            return generate_latest(registry), CONTENT_TYPE_LATEST
        return generate_latest(self.registry), CONTENT_TYPE_LATEST


METRICS = Metrics()
"""This process's metrics."""


class JSONFormatter(logging.Formatter):
    """A log record as one JSON object: time, level, logger, message and its extra fields."""

    def format(self, record: logging.LogRecord) -> str:
        entry: dict[str, Any] = {
            "time": time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(record.created))
            + f".{int(record.msecs):03d}Z",
            "level": record.levelname.lower(), "logger": record.name,
            "message": record.getMessage(),
        }
        entry.update(getattr(record, "fields", {}))
        if record.exc_info:
            entry["exception"] = self.formatException(record.exc_info)
        return json.dumps(entry, ensure_ascii=False)


def configure_logging(level: str) -> None:
    """JSON lines on stderr for the service's own loggers and uvicorn's."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(JSONFormatter())
    for name in ("kinematics", "uvicorn", "uvicorn.error"):
        logger = logging.getLogger(name)
        logger.handlers[:] = [handler]
        logger.setLevel(level.upper())
        logger.propagate = False
    logging.getLogger("uvicorn.access").disabled = True  # one line per request is ours


class Observability:
    """Request id, access log line and metrics for every HTTP request."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        start = time.perf_counter()
        given = next((value for name, value in scope["headers"] if name == b"x-request-id"),
                     b"").decode("latin-1")
        request_id = given if REQUEST_ID.fullmatch(given) else os.urandom(16).hex()
        scope["kinematics.request_id"] = request_id
        status, sent, received = 500, 0, 0

        async def counting_receive() -> Message:
            nonlocal received
            message = await receive()
            received += len(message.get("body", b""))
            return message

        async def tagging_send(message: Message) -> None:
            nonlocal status, sent
            if message["type"] == "http.response.start":
                status = message["status"]
                message["headers"] = [*message.get("headers", []),
                                      (b"x-request-id", request_id.encode())]
            elif message["type"] == "http.response.body":
                sent += len(message.get("body", b""))
            await send(message)

        METRICS.in_flight.inc()
        try:
            await self.app(scope, counting_receive, tagging_send)
        finally:
            METRICS.in_flight.dec()
            duration = time.perf_counter() - start
            route = scope.get("route")
            path = getattr(route, "path", "unmatched")
            method = scope["method"]
            METRICS.requests.labels(path, method, str(status)).inc()
            METRICS.latency.labels(path, method).observe(duration)
            reason = scope.get("kinematics.refusal")
            if status >= 400:
                METRICS.refusals.labels(reason or f"http_{status}").inc()
            if log.isEnabledFor(logging.INFO):
                log.info("%s %s %d", method, scope["path"], status, extra={"fields": {
                    "request_id": request_id, "method": method, "path": scope["path"],
                    "route": path, "status": status, "duration_ms": round(duration * 1e3, 3),
                    "configurations": scope.get("kinematics.configurations", 0),
                    "work_bytes": scope.get("kinematics.work_bytes", 0),
                    "bytes_in": received, "bytes_out": sent,
                    **({"refusal": reason} if reason and status >= 400 else {})}})
