"""How the package compiles its loops with numba (one place for the options)."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba

__all__ = ["CACHE", "compiled"]


def _cache_is_writable() -> bool:
    """numba caches next to the source (``__pycache__``), in ``NUMBA_CACHE_DIR`` or in the
    user's cache folder, and needs one of them writable even to read a cache; where none is,
    compile in memory (once per process) rather than warn at every function."""
    here = Path(__file__).parent / "__pycache__"
    candidates = [here if here.exists() else here.parent, Path.home() / ".cache"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        candidates.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    return any(os.access(path, os.W_OK) for path in candidates)


CACHE = _cache_is_writable()
_F = TypeVar("_F", bound=Callable[..., Any])


def compiled(*, inline: bool = False, parallel: bool = False) -> Callable[[_F], _F]:
    """numba's ``njit`` as this package uses it: cached where it can be, GIL released,
    numpy's floating-point semantics (no ZeroDivisionError), no bounds checks.

    A ``parallel`` variant is never cached: numba's cache keys a function by its name and
    signature, not by its flags, so it would load the serial variant of the same function.
    """
    def wrap(function: _F) -> _F:
        return cast(_F, numba.njit(function, cache=CACHE and not parallel, nogil=True,
                                   error_model="numpy",
                                   boundscheck=False, parallel=parallel,
                                   inline="always" if inline else "never"))
    return wrap


