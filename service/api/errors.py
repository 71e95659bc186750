"""The one place where library errors, invalid input and limits become HTTP answers.

Every 4xx and 5xx body has FastAPI's validation shape, ``{"detail": [{"loc", "msg", "type"}]}``,
so a client reads one format whatever went wrong. The functions here build bodies (they are
used on the event loop and in the compute processes alike); :func:`install` registers the
handlers for what FastAPI itself raises.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import TracebackType
from typing import TYPE_CHECKING, Any

import orjson
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import Response
from pydantic import ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

from kinematics import KinematicsError

if TYPE_CHECKING:
    from service.settings import Settings

Loc = tuple[str | int, ...]

# Where a pydantic "too long" error comes from: what is counted, the setting that bounds it
# and the error type the answer gives.
_SIZE_LIMITS: dict[tuple[str, ...], tuple[str, str, str]] = {
    ("chain", "links"): ("a chain may have at most {max} links, got {got}",
                         "KINEMATICS_MAX_LINKS", "too_many_links"),
    ("chain", "iTj_0"): ("a chain may have at most {max} links, got {got}",
                         "KINEMATICS_MAX_LINKS", "too_many_links"),
    ("chain", "jointType"): ("a chain may have at most {max} links, got {got} joint types",
                             "KINEMATICS_MAX_LINKS", "too_many_links"),
    ("chain", "dh", "rows"): ("a DH table may have at most {max} rows, got {got}",
                              "KINEMATICS_MAX_LINKS", "too_many_links"),
    ("q",): ("at most {max} configurations per request, got {got}",
             "KINEMATICS_MAX_CONFIGURATIONS", "too_many_configurations"),
}


def check_sizes(data: object, settings: Settings) -> None:
    """Refuse, before validation, a parsed body whose chain or q is longer than the running
    settings allow, with the error validation would give: validating
    200,000 links only to count them took 1.2 s."""
    if not isinstance(data, dict):
        return
    chain = data.get("chain")
    if isinstance(chain, dict):
        for form in ("links", "iTj_0", "jointType"):
            _check_size(chain.get(form), settings.max_links, ("chain", form))
        dh = chain.get("dh")
        if isinstance(dh, dict):
            _check_size(dh.get("rows"), settings.max_links, ("chain", "dh", "rows"))
    q = data.get("q")  # in every request: checked here, without a call
    if isinstance(q, list) and len(q) > settings.max_configurations:
        _check_size(q, settings.max_configurations, ("q",))


def _check_size(value: object, most: int, path: tuple[str, ...]) -> None:
    """Refuse ``value`` at ``path`` if it is a list of more than ``most`` items."""
    if isinstance(value, list) and len(value) > most:
        text, setting, kind = _SIZE_LIMITS[path]
        raise RequestError(("body", *path), text.format(max=most, got=len(value))
                           + f" (setting {setting})", kind)


# Numbers whose upper bound is a setting: the message names it.
_VALUE_LIMITS: dict[tuple[str | int, ...], str] = {
    ("samples",): "KINEMATICS_MAX_WORKSPACE_SAMPLES"}


class RequestError(Exception):
    """A problem with one field of the request: answered as ``status`` with its location."""

    def __init__(self, loc: Loc, msg: str, type_: str, status: int = 422,
                 headers: Mapping[str, str] | None = None) -> None:
        super().__init__(msg)
        self.loc, self.msg, self.type, self.status = loc, msg, type_, status
        self.headers = dict(headers or {})


def located(exc: KinematicsError, loc: Loc, status: int = 422) -> RequestError:
    """A library error as a RequestError at ``loc``, followed by the error's own location
    (``exc.location``: e.g. ``links, 3, transform``). For a hot path, where a ``try`` costs
    nothing until it catches and :class:`at` costs two calls."""
    return RequestError((*loc, *exc.location), str(exc), exc.code, status)


class at:  # noqa: N801 (used as ``with at(...)``, like a function)
    """``with at(*loc):`` turns a library error raised inside the block into a RequestError
    at ``loc`` followed by the error's own location (``exc.location``: e.g. ``links, 3,
    transform``). A class, not a generator: entering and leaving cost a tenth as much, and
    a request passes through several."""

    __slots__ = ("loc", "status")

    def __init__(self, *loc: str | int, status: int = 422) -> None:
        self.loc, self.status = loc, status

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 trace: TracebackType | None) -> None:
        if isinstance(exc, KinematicsError):
            raise located(exc, self.loc, self.status) from exc


def error_body(loc: Loc, msg: str, type_: str) -> bytes:
    """The JSON body of an error answer."""
    return orjson.dumps({"detail": [{"loc": list(loc), "msg": msg, "type": type_}]})


def validation_details(exc: ValidationError | RequestValidationError,
                       prefix: Loc = ()) -> list[dict[str, Any]]:
    """pydantic's errors as ``{loc, msg, type}``, without their ``input`` and ``ctx`` (those
    may hold a huge body, which is not worth sending back), with size errors naming the
    setting behind the limit."""
    details = []
    errors = _one_member_per_union(exc.errors())
    for error in errors:
        # the union tags of q, qdot and q0 ('one', 'batch') and union members' names
        # ('PoseSpec', 'list[list[float]]') name no field of the request: leave them out
        loc = (*prefix, *(p for i, p in enumerate(error["loc"])
                          if not (i == 1 and error["loc"][0] in _Q_FIELDS
                                  and p in ("one", "batch"))
                          and not _is_member_tag(p)))
        msg, kind = message(error), error["type"]
        if kind == "too_long":
            known = _SIZE_LIMITS.get(tuple(str(p) for p in loc[len(prefix):]))
            if known is not None:
                context = error.get("ctx", {})
                text, setting, kind = known
                msg = text.format(max=context.get("max_length"),
                                  got=context.get("actual_length")) + f" (setting {setting})"
        if kind == "less_than_equal" and tuple(error["loc"]) in _VALUE_LIMITS:
            msg += f" (setting {_VALUE_LIMITS[tuple(error['loc'])]})"
        details.append({"loc": list(loc), "msg": msg, "type": kind})
    return details


def message(error: Mapping[str, Any]) -> str:
    """The message of one of pydantic's errors, as it is shown: without the "Value error, "
    pydantic puts before the message of a ValueError raised by a validator."""
    return str(error["msg"]).removeprefix("Value error, ")


_Q_FIELDS = ("q", "qdot", "q0")
"""Fields of q's type: one configuration or a batch, told apart by a tagged union."""

_TYPE_MISMATCH = {"list_type", "dict_type", "model_type", "model_attributes_type",
                  "float_type", "int_type", "string_type"}


def _is_member_tag(part: object) -> bool:
    """A union member's name in a loc: a model's class name or a type like 'list[float]'."""
    return isinstance(part, str) and ("[" in part or part[:1].isupper())


def _one_member_per_union(errors: Sequence[Any]) -> list[Any]:
    """Of a union's errors, those of the member the input has the shape of: an error that
    only says the input is not that member's type is dropped where another member's error
    remains at the same place."""
    def place(error: Any) -> tuple[object, ...]:
        loc = error["loc"]
        tag = next((i for i, p in enumerate(loc) if _is_member_tag(p)), None)
        return tuple(loc[:tag]) if tag is not None else tuple(loc)

    tagged = [e for e in errors if any(_is_member_tag(p) for p in e["loc"])]
    informative = {place(e) for e in tagged if e["type"] not in _TYPE_MISMATCH}
    return [e for e in errors if not (e in tagged and e["type"] in _TYPE_MISMATCH
                                      and place(e) in informative)]


def json_error(body: bytes, exc: ValueError) -> tuple[Loc, str]:
    """Where and why a body is not JSON: ``(("body", character offset), message)``, from a
    parser message that ends "at line L column C"."""
    text = str(exc)
    reason, _, where = text.rpartition(" at line ")
    offset = 0
    try:
        line_text, column_text = where.split(" column ")
        line, column = int(line_text), int(column_text)
        lines = body.split(b"\n", line - 1)
        offset = sum(len(part) + 1 for part in lines[:line - 1]) + column - 1
    except ValueError:
        reason = text
    hint = ""
    if reason.startswith("expected value") or "number" in reason:
        hint = " (numbers must be finite; NaN and Infinity are not JSON)"
    return ("body", offset), f"invalid JSON at character {offset}: {reason}{hint}"


def body_too_large_response(limit: int) -> Response:
    """The 413 answer for a body over ``limit`` bytes."""
    msg = (f"request body is larger than the limit of {limit} bytes"
           " (setting KINEMATICS_MAX_BODY_BYTES)")
    return Response(error_body(("body",), msg, "body_too_large"), status_code=413,
                    media_type="application/json")


async def _request_error(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, RequestError)
    return Response(error_body(exc.loc, exc.msg, exc.type), status_code=exc.status,
                    headers=exc.headers, media_type="application/json")


async def _http_error(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, StarletteHTTPException)
    settings = request.app.state.settings
    if exc.status_code == 413:
        return body_too_large_response(settings.max_body_bytes)
    loc: Loc = ()
    msg = str(exc.detail)
    kind = {404: "not_found", 405: "method_not_allowed"}.get(exc.status_code, "http_error")
    if exc.status_code == 404:
        loc = ("path",)
    elif exc.status_code == 408:
        loc, kind = ("body",), "body_timeout"
        msg = (f"the request body did not arrive within {settings.body_timeout:g} s "
               "(setting KINEMATICS_BODY_TIMEOUT)")
    return Response(error_body(loc, msg, kind), status_code=exc.status_code,
                    headers=getattr(exc, "headers", None), media_type="application/json")


async def _validation_error(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, RequestValidationError)
    return Response(orjson.dumps({"detail": validation_details(exc)}), status_code=422,
                    media_type="application/json")


async def _kinematics_error(request: Request, exc: Exception) -> Response:
    """A library error that no ``at(...)`` located: still the client's input, so a 422."""
    assert isinstance(exc, KinematicsError)
    return Response(error_body(("body", *exc.location), str(exc), exc.code), status_code=422,
                    media_type="application/json")


def install(app: FastAPI) -> None:
    """Register the handlers on ``app``."""
    app.add_exception_handler(RequestError, _request_error)
    app.add_exception_handler(KinematicsError, _kinematics_error)
    app.add_exception_handler(RequestValidationError, _validation_error)
    app.add_exception_handler(StarletteHTTPException, _http_error)
