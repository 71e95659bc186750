"""npm packages for a test, installed into a scratch folder (skipped locally without npm, a
failure in CI, where .ci/system-packages installs it)."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest


def npm_install(work: Path, *packages: str) -> Path:
    """``npm install packages`` in ``work``; returns ``work``."""
    npm = shutil.which("npm")
    if npm is None:
        if os.environ.get("CI") == "true":
            pytest.fail("npm is missing: .ci/system-packages installs it")
        pytest.skip("npm not installed")
    subprocess.run([npm, "install", "--no-audit", "--no-fund", "--silent", *packages],
                   cwd=work, check=True, timeout=600, capture_output=True)
    return work
