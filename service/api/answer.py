"""What an operation returns (:class:`Answer`), and the answers to a refusal or a defect."""

from __future__ import annotations

from dataclasses import dataclass, field

from service.api.errors import RequestError, error_body

JSON = "application/json"


@dataclass
class Answer:
    """What an operation returns: status, media type, body, and figures for the logs."""

    body: bytes | memoryview
    status: int = 200
    media_type: str = JSON
    headers: dict[str, str] = field(default_factory=dict)
    configurations: int = 0
    refusal: str | None = None  # why a request was refused (for the metrics), if it was
    work_bytes: int = 0  # the working-memory estimate (bytes), once the request was costed


def internal_error() -> Answer:
    """The answer to a request that met a defect of ours (logged where it happened)."""
    return Answer(error_body((), "internal error; it has been logged", "internal_error"),
                  status=500, refusal="internal_error")


def error_answer(exc: RequestError) -> Answer:
    return Answer(error_body(exc.loc, exc.msg, exc.type), status=exc.status,
                  headers=exc.headers, refusal=exc.type)
