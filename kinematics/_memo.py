"""Data precomputed once per chain (the kernel's plan, IK's sampling box, …), kept beside the
chains rather than in them: a chain stays an immutable value, and what algorithms derive from
it lives here, keyed by the chain's identity and dropped when the chain is collected."""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import Any, TypeVar

_T = TypeVar("_T")
_CACHE: dict[int, dict[str, Any]] = {}


def memo(chain: object, key: str, build: Callable[[Any], _T]) -> _T:
    """``build(chain)``, computed once per chain and ``key``."""
    entry = _CACHE.get(id(chain))
    if entry is None:
        entry = _CACHE[id(chain)] = {}
        weakref.finalize(chain, _CACHE.pop, id(chain), None)
    try:
        value: _T = entry[key]
    except KeyError:
        value = entry[key] = build(chain)
    return value
