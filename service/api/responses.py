"""JSON on the wire, by orjson: it writes numpy arrays directly (no nested Python lists),
and never a non-finite number (which orjson would write as ``null``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import orjson
from fastapi.responses import JSONResponse

from service.api.errors import RequestError


def _default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):  # non-contiguous views fall through to here
        return np.ascontiguousarray(obj)
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"cannot encode {type(obj).__name__} as JSON")


def _non_finite(content: Any) -> bool:
    """Whether ``content`` holds NaN or an infinity (in an array, a float, a container): by
    exact type, as answers build them (faster than isinstance chains)."""
    kind = type(content)
    if kind is dict:
        return any(map(_non_finite, content.values()))
    if kind is np.ndarray:
        return content.dtype.kind in "fc" and not np.isfinite(content).all()
    if kind is list or kind is tuple:
        return any(map(_non_finite, content))
    if kind is float or isinstance(content, np.floating):
        return not math.isfinite(content)
    return False  # str, int, bool, None, a Fragment (labels, encoded once: finite)


def dumps(content: Any) -> bytes:
    """``content`` as JSON bytes, numpy arrays included. A RequestError (422 at the body) if
    it holds NaN or an infinity: a result that overflowed float64 is refused, not sent as
    ``null`` (looked for only where ``null`` was written: a None writes it too)."""
    data = orjson.dumps(content, default=_default, option=orjson.OPT_SERIALIZE_NUMPY)
    if b"null" in data and _non_finite(content):
        raise RequestError(("body",), "the answer overflows float64 (a value would be "
                           "infinite or NaN): ask with smaller values", "result_overflow")
    return data


class ArrayJSONResponse(JSONResponse):
    """``application/json`` rendered by orjson, numpy arrays included."""

    def render(self, content: Any) -> bytes:
        return dumps(content)
