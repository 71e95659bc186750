"""The one place where library errors and limits become HTTP answers.

Every 4xx body has FastAPI's validation shape, ``{"detail": [{"loc", "msg", "type"}]}``, so a
client reads one format whatever went wrong.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from kinematics import InvalidTransformError, JointTypeError, KinematicsError

Loc = tuple[str | int, ...]


class RequestError(Exception):
    """A problem with one field of the request: answered as ``status`` with its location."""

    def __init__(self, loc: Loc, msg: str, type_: str, status: int = 422) -> None:
        super().__init__(msg)
        self.loc, self.msg, self.type, self.status = loc, msg, type_, status


def _type_name(exc: Exception) -> str:
    name = type(exc).__name__.removesuffix("Error")
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


@contextmanager
def at(*loc: str | int, status: int = 422) -> Iterator[None]:
    """Turn a library error raised inside the block into a RequestError located at ``loc``."""
    try:
        yield
    except KinematicsError as exc:
        where: Sequence[str | int] = loc
        link = getattr(exc, "link", None)
        if isinstance(exc, InvalidTransformError) and link is not None:
            where = (*loc, "links", link - 1, "transform")
        elif isinstance(exc, JointTypeError) and (m := re.match(r"link (\d+):", str(exc))):
            where = (*loc, "links", int(m.group(1)) - 1, "joint")
        raise RequestError(tuple(where), str(exc), _type_name(exc), status) from exc


def error_body(loc: Loc, msg: str, type_: str) -> dict[str, list[dict[str, object]]]:
    return {"detail": [{"loc": list(loc), "msg": msg, "type": type_}]}


async def _request_error(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, RequestError)
    return JSONResponse(error_body(exc.loc, exc.msg, exc.type), status_code=exc.status)


def body_too_large_response(limit: int) -> JSONResponse:
    """The 413 answer for a body over ``limit`` bytes."""
    msg = (f"request body is larger than the limit of {limit} bytes"
           " (setting KINEMATICS_MAX_BODY_BYTES)")
    return JSONResponse(error_body(("body",), msg, "body_too_large"), status_code=413)


async def _http_error(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, StarletteHTTPException)
    if exc.status_code == 413:
        return body_too_large_response(request.app.state.settings.max_body_bytes)
    return JSONResponse({"detail": exc.detail}, status_code=exc.status_code,
                        headers=getattr(exc, "headers", None))


async def _validation_error(request: Request, exc: Exception) -> JSONResponse:
    """pydantic's errors without their ``input`` and ``ctx``: those may hold NaN or a huge
    body, which are neither valid JSON nor worth sending back."""
    assert isinstance(exc, RequestValidationError)
    detail = [{"loc": list(e["loc"]), "msg": _message(e), "type": e["type"]} for e in exc.errors()]
    return JSONResponse({"detail": detail}, status_code=422)


def _message(error: Mapping[str, Any]) -> str:
    if error["type"] == "json_invalid":  # say where and why
        reason = str(error.get("ctx", {}).get("error", "malformed"))
        hint = ""
        if any(word in reason for word in ("infinity", "unexpected character", "digit")):
            hint = " (numbers must be finite; NaN and Infinity are not JSON)"
        return f"invalid JSON at character {error['loc'][-1]}: {reason}{hint}"
    return str(error["msg"])


async def _kinematics_error(request: Request, exc: Exception) -> JSONResponse:
    """A library error that no ``at(...)`` located: still the client's input, so a 422."""
    assert isinstance(exc, KinematicsError)
    return JSONResponse(error_body(("body",), str(exc), _type_name(exc)), status_code=422)


def install(app: FastAPI) -> None:
    """Register the handlers on ``app``."""
    app.add_exception_handler(RequestError, _request_error)
    app.add_exception_handler(KinematicsError, _kinematics_error)
    app.add_exception_handler(RequestValidationError, _validation_error)
    app.add_exception_handler(StarletteHTTPException, _http_error)
