"""Names that moved to other modules: each old module's ``__getattr__`` finds them in their
new home and warns (:class:`DeprecationWarning`) once per use."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from typing import Any


def forwarder(old: str, moved: dict[str, str]) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``kinematics.<old>``, whose names ``moved`` (name ->
    new module) now live elsewhere."""
    def __getattr__(name: str) -> Any:  # noqa: N807 (a module's __getattr__)
        home = moved.get(name)
        if home is None:
            raise AttributeError(f"module 'kinematics.{old}' has no attribute {name!r}")
        warnings.warn(f"kinematics.{old}.{name} moved to kinematics.{home}.{name} (also "
                      f"kinematics.{name})", DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(f"kinematics.{home}"), name)
    return __getattr__
