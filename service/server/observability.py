"""What the service tells about itself: one JSON log line per request, a request id on every
answer, and Prometheus metrics.

The middleware here is the outermost layer, so it sees every answer, refusals included, and
answers a request cancelled in flight (on SIGTERM, past the grace period) with a JSON 503.
With several workers the metrics are prometheus-client's multiprocess kind: every worker
writes its values to files in ``PROMETHEUS_MULTIPROC_DIR`` (a private temporary folder that
``kinematics-service`` makes and removes), and ``/metrics`` answers their sum, whichever
worker is asked.
"""

from __future__ import annotations

import asyncio
import itertools
import logging
import os
import re
import time
from typing import Any

import orjson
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

from service.api.errors import error_body
from service.server.log_writer import BufferedStderrHandler

BYTES_IN = "kinematics.bytes_in"
"""Scope key: the body bytes the app read (the access log's ``bytes_in``), recorded by what
reads the body (the computing routes, the guard of a chunked one): receive is not wrapped
to count them on every request."""
REQUEST_ID = re.compile(r"[A-Za-z0-9._:\-]{1,128}")
"""A client's X-Request-ID is kept when it looks like this; otherwise one is generated."""

log = logging.getLogger("kinematics.access")
_ID_PREFIX = os.urandom(8).hex()
_ID_COUNTER = itertools.count()
"""Generated request ids: 32 hex digits, this process's random prefix then a counter (unique
without a system call a request)."""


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
        self._shared = bool(os.environ.get("PROMETHEUS_MULTIPROC_DIR"))
        self._in_flight = 0  # one process: a plain count, read when scraped
        if not self._shared:
            self.in_flight.set_function(lambda: self._in_flight)
        self.refusals = Counter("kinematics_refusals", "Requests refused, by reason.",
                                ["reason"], registry=self.registry)
        self._children: dict[tuple[str, str, int], tuple[Any, Any]] = {}
        self.chain_cache = Counter("kinematics_chain_cache", "Inline chains looked up in the "
                                   "chain cache, by result.", ["result"], registry=self.registry)
        self._lookups = {result: self.chain_cache.labels(result) for result in ("hit", "miss")}

    def chain_lookup(self, result: str) -> None:
        """An inline chain looked up in the chain cache: ``hit`` or ``miss`` (the labelled
        children kept: ``labels()`` then ``inc()`` took 1.3 µs, the kept child's ``inc()``
        0.4)."""
        self._lookups[result].inc()


    def started(self) -> None:
        """A request is being answered (a plain count in one process: a gauge's inc() and
        dec() were a twentieth of a probe's cost; every worker's files with several)."""
        if self._shared:
            self.in_flight.inc()
        else:
            self._in_flight += 1

    def finished(self) -> None:
        if self._shared:
            self.in_flight.dec()
        else:
            self._in_flight -= 1

    def count(self, route: str, method: str, status: int, seconds: float) -> None:
        """One request answered: its count and its latency (the labelled children are kept,
        not looked up again: a third of a probe's cost was in ``labels()``)."""
        key = (route, method, status)
        children = self._children.get(key)
        if children is None:
            children = self._children[key] = (self.requests.labels(route, method, str(status)),
                                              self.latency.labels(route, method))
        children[0].inc()
        children[1].observe(seconds)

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

    _second = -1
    _stamp = ""

    def stamp(self, created: float) -> str:
        """``created`` (s since the epoch) as ISO 8601 UTC with milliseconds (strftime once a
        second, not once a line)."""
        second = int(created)
        if second != self._second:
            self._second = second
            self._stamp = time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(second))
        return f"{self._stamp}.{int((created - second) * 1000):03d}Z"

    def format(self, record: logging.LogRecord) -> str:
        entry: dict[str, Any] = {
            "time": self.stamp(record.created),
            "level": record.levelname.lower(), "logger": record.name,
            "message": record.getMessage(),
        }
        entry.update(getattr(record, "fields", {}))
        if record.exc_info:
            entry["exception"] = self.formatException(record.exc_info)
        return orjson.dumps(entry, default=str).decode()


_ACCESS: list[BufferedStderrHandler] = []
"""The handler that access lines go straight to (no LogRecord: its construction was a tenth
of a probe's cost), once :func:`configure_logging` has set it up."""
_FORMAT = JSONFormatter()
_SERVICE_LOG = logging.getLogger("kinematics")


def access_stamp() -> str:
    """The time of an access line (as every line's: :meth:`JSONFormatter.stamp`)."""
    return _FORMAT.stamp(time.time())


def log_access(entry: dict[str, Any]) -> None:
    """One access log line at info level: ``entry`` is the whole line, ``time``, ``level``,
    ``logger`` and ``message`` first, then its fields."""
    if not _ACCESS or log.handlers or _SERVICE_LOG.handlers != _ACCESS:  # reconfigured
        fields = {key: value for key, value in entry.items()
                  if key not in ("time", "level", "logger", "message")}
        log.info(entry["message"], extra={"fields": fields})
        return
    _ACCESS[0].write(orjson.dumps(entry, default=str).decode())


def configure_logging(level: str) -> None:
    """JSON lines on stderr for the service's own loggers and uvicorn's, written in batches
    (:class:`BufferedStderrHandler`)."""
    handler = BufferedStderrHandler()
    handler.setFormatter(JSONFormatter())
    for replaced in _ACCESS:  # an app made before, in this process: its writer thread ends
        replaced.close()
    _ACCESS[:] = [handler]
    for name in ("kinematics", "uvicorn", "uvicorn.error"):
        logger = logging.getLogger(name)
        logger.handlers[:] = [handler]
        logger.setLevel(level.upper())
        logger.propagate = False
    logging.getLogger("uvicorn.access").disabled = True  # one line per request is ours


_SHUTTING_DOWN = error_body((), "the service is shutting down and this request did not "
                            "finish within its grace period (KINEMATICS_SHUTDOWN_TIMEOUT); "
                            "retry", "shutting_down")
_SHUTTING_DOWN_HEADERS = [(b"content-type", b"application/json"),
                          (b"content-length", str(len(_SHUTTING_DOWN)).encode()),
                          (b"retry-after", b"1"), (b"connection", b"close")]
"""The answer to a request cancelled in flight (uvicorn's own would be a plain-text 500)."""


class Observability:
    """Request id, access log line and metrics for every HTTP request."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        start = time.perf_counter()
        given = b""
        for name, value in scope["headers"]:
            if name == b"x-request-id":
                given = value
        text = given.decode("latin-1")
        request_id = text if text and REQUEST_ID.fullmatch(text) else \
            f"{_ID_PREFIX}{next(_ID_COUNTER):016x}"
        scope["kinematics.request_id"] = request_id
        status, sent = 0, 0  # 0: no answer started

        async def tagging_send(message: Message) -> None:
            nonlocal status, sent
            if message["type"] == "http.response.start":
                status = message["status"]
                message["headers"] = [*message.get("headers", []),
                                      (b"x-request-id", request_id.encode())]
            elif message["type"] == "http.response.body":
                sent += len(message.get("body", b""))
            await send(message)

        METRICS.started()
        try:
            await self.app(scope, receive, tagging_send)
        except asyncio.CancelledError:  # uvicorn ends what SIGTERM's grace period left
            if status:  # an answer started: it cannot be replaced
                raise
            scope["kinematics.refusal"] = "shutting_down"
            await tagging_send({"type": "http.response.start", "status": 503,
                                "headers": _SHUTTING_DOWN_HEADERS})
            await tagging_send({"type": "http.response.body", "body": _SHUTTING_DOWN})
        finally:
            status = status or 500  # nothing sent: uvicorn answers 500
            METRICS.finished()
            duration = time.perf_counter() - start
            route = scope.get("route")
            path = getattr(route, "path", "unmatched")
            method = scope["method"]
            METRICS.count(path, method, status, duration)
            reason = scope.get("kinematics.refusal")
            if status >= 400:
                METRICS.refusals.labels(reason or f"http_{status}").inc()
            if log.isEnabledFor(logging.INFO):
                log_access({
                    "time": access_stamp(), "level": "info", "logger": "kinematics.access",
                    "message": f"{method} {scope['path']} {status}",
                    "request_id": request_id, "method": method, "path": scope["path"],
                    "route": path, "status": status, "duration_ms": round(duration * 1e3, 3),
                    "configurations": scope.get("kinematics.configurations", 0),
                    "work_bytes": scope.get("kinematics.work_bytes", 0),
                    "bytes_in": scope.get(BYTES_IN, 0), "bytes_out": sent,
                    **({"refusal": reason} if reason and status >= 400 else {})})
