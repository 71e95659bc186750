"""JSON on the wire, by orjson: it writes numpy arrays directly (no nested Python lists)."""

from __future__ import annotations

from typing import Any

import numpy as np
import orjson
from fastapi.responses import JSONResponse


def _default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):  # non-contiguous views fall through to here
        return np.ascontiguousarray(obj)
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"cannot encode {type(obj).__name__} as JSON")


def dumps(content: Any) -> bytes:
    """``content`` as JSON bytes, numpy arrays included."""
    return orjson.dumps(content, default=_default, option=orjson.OPT_SERIALIZE_NUMPY)


class ArrayJSONResponse(JSONResponse):
    """``application/json`` rendered by orjson, numpy arrays included."""

    def render(self, content: Any) -> bytes:
        return dumps(content)
