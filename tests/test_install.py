"""``pip install .`` carries the kernels compiled: the wheel it builds holds numba's cache of
every kernel (setup.py), and the package installed from it, in another folder than the one
it was built in, loads each of them instead of compiling it."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
KERNELS = {"_kernel._one", "_kernel._fused_one", "_kernel._batch", "_kernel._derivatives",
           "_kernel.max_abs", "_ik_kernel._batch", "_workspace_kernel.accumulate",
           "validation._check_stack"}
"""The compiled functions a call reaches (their helpers are inlined into them)."""


@pytest.mark.timeout(1500)
def test_the_wheel_carries_the_kernels_compiled_and_the_installed_package_loads_them(
        tmp_path: Path) -> None:
    dist, site = tmp_path / "dist", tmp_path / "site"
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check"]
    subprocess.run([*pip, "wheel", "-q", "--no-deps", "-w", str(dist), str(ROOT)], check=True,
                   timeout=1200)
    (wheel,) = dist.glob("*.whl")
    indexes = {Path(name).name.split("-")[0] for name in zipfile.ZipFile(wheel).namelist()
               if name.startswith("kinematics/__pycache__/") and name.endswith(".nbi")}
    assert indexes >= KERNELS, KERNELS - indexes
    subprocess.run([*pip, "install", "-q", "--no-deps", "--target", str(site), str(wheel)],
                   check=True, timeout=300)
    env = {**os.environ, "PYTHONPATH": str(site), "NUMBA_DEBUG_CACHE": "1"}
    env.pop("NUMBA_CACHE_DIR", None)
    run = subprocess.run(
        [sys.executable, "-P", "-c", "import kinematics as K; print(K.__file__); K.warm_up()"],
        env=env, cwd=tmp_path, capture_output=True, text=True, check=True, timeout=600)
    assert run.stdout.startswith(str(site / "kinematics")), run.stdout[:200]
    assert "[cache] data saved" not in run.stdout  # nothing compiled
    assert run.stdout.count("[cache] data loaded") >= len(KERNELS)
