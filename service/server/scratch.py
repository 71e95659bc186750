"""Temporary folders that belong to a process: made with its pid in the name, and swept at
the next start once that process is gone (a server killed with SIGKILL removes nothing).

``/tmp/kinematics-compute-<pid>-<random>``: ``pid`` is the process that made the folder and
removes it when it is done with it; :func:`sweep` removes the folders of pids that no longer
run.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from pathlib import Path


def make(prefix: str) -> str:
    """A new folder ``<tmp>/<prefix>-<this pid>-<random>`` (``prefix`` without its dash)."""
    return tempfile.mkdtemp(prefix=f"{prefix}-{os.getpid()}-")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def sweep(prefix: str) -> list[str]:
    """Remove the folders :func:`make` made for ``prefix`` whose process no longer runs;
    returns their paths."""
    owned = re.compile(rf"^{re.escape(prefix)}-(\d+)-")
    swept = []
    for path in Path(tempfile.gettempdir()).glob(f"{prefix}-*"):
        found = owned.match(path.name)
        if found and path.is_dir() and not _alive(int(found.group(1))):
            shutil.rmtree(path, ignore_errors=True)
            swept.append(str(path))
    return swept
