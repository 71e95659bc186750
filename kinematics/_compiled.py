"""How the package compiles its loops with numba (one place for the options)."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.caching import CompileResultCacheImpl, FunctionCache, InTreeCacheLocator
from numba.extending import intrinsic

__all__ = ["CACHE", "READ_ONLY_CACHE", "compiled", "prefetch_row"]

_IN_TREE = Path(__file__).parent / "__pycache__"


def _cache_is_writable() -> bool:
    """numba caches next to the source (``__pycache__``), in ``NUMBA_CACHE_DIR`` or in the
    user's cache folder, and needs one of them writable even to read a cache."""
    candidates = [_IN_TREE if _IN_TREE.exists() else _IN_TREE.parent, Path.home() / ".cache"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        candidates.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    return any(os.access(path, os.W_OK) for path in candidates)


class _ReadableInTreeLocator(InTreeCacheLocator):
    """The in-tree cache, accepted when it can be read (numba asks for write access)."""

    def ensure_cache_path(self) -> None:
        path = self.get_cache_path()  # type: ignore[no-untyped-call]
        if not os.access(path, os.R_OK | os.X_OK):
            raise OSError(f"numba cache {path} cannot be read")


class _ReadOnlyCacheImpl(CompileResultCacheImpl):
    _locator_classes = [_ReadableInTreeLocator]  # noqa: RUF012 (numba's own attribute)


class _ReadOnlyCache(FunctionCache):
    """Loads the kernels compiled when the package was installed (an image with a read-only
    root filesystem); a kernel missing from it is compiled in memory and not saved."""

    _impl_class = _ReadOnlyCacheImpl

    def save_overload(self, sig: Any, data: Any) -> None:
        return None


CACHE = _cache_is_writable()
# Neither writable nor absent: read what installation left there.
READ_ONLY_CACHE = (not CACHE and os.access(_IN_TREE, os.R_OK | os.X_OK)
                   and any(_IN_TREE.glob("*.nbi")))
_F = TypeVar("_F", bound=Callable[..., Any])


def compiled(*, inline: bool = False, parallel: bool = False) -> Callable[[_F], _F]:
    """numba's ``njit`` as this package uses it: cached where it can be, GIL released,
    numpy's floating-point semantics (no ZeroDivisionError), no bounds checks.

    A ``parallel`` variant is never cached: numba's cache keys a function by its name and
    signature, not by its flags, so it would load the serial variant of the same function.
    """
    def wrap(function: _F) -> _F:
        dispatcher = numba.njit(function, cache=CACHE and not parallel, nogil=True,
                                error_model="numpy", boundscheck=False, parallel=parallel,
                                inline="always" if inline else "never")
        if READ_ONLY_CACHE and not parallel:
            dispatcher._cache = _ReadOnlyCache(function)  # type: ignore[no-untyped-call]
        return cast(_F, dispatcher)
    return wrap


@intrinsic
def _prefetch_row(typingctx: Any, array: Any, row: Any) -> Any:  # pragma: no cover (compiled)
    """In compiled code, ``prefetch_row(a, i)`` asks the processor to bring row i of the 2-D
    C-contiguous array ``a`` into its caches, to be written soon (LLVM's ``llvm.prefetch``):
    a hint that lets a random write into a large array wait for memory while other work goes
    on, instead of stalling when it comes."""
    signature = types.void(array, row)

    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        arrays = context.make_array(sig.args[0])(context, builder, args[0])
        start = cgutils.get_item_pointer(  # type: ignore[no-untyped-call]
            context, builder, sig.args[0], arrays, [args[1], context.get_constant(types.intp, 0)])
        byte, word = ir.IntType(8).as_pointer(), ir.IntType(32)
        function = cgutils.get_or_insert_function(  # type: ignore[no-untyped-call]
            builder.module, ir.FunctionType(ir.VoidType(), [byte, word, word, word]),
            "llvm.prefetch.p0")
        # write, high locality (keep it in every level), data cache
        builder.call(function, [builder.bitcast(start, byte), word(1), word(3), word(1)])
        return context.get_dummy_value()

    return signature, codegen


prefetch_row = cast(Callable[[Any, int], None], _prefetch_row)
"""(The intrinsic as compiled code calls it: without numba's typing context.)"""
