"""The build's one step beyond pyproject.toml: the kernels compiled into numba's cache while the
wheel is built (``kinematics/__pycache__/*.nbi, *.nbc``, keyed by each function's source and
bytecode, the numba version and this machine's CPU), so that the installed package loads
them at its first start instead of compiling them for a minute. Where the key differs (a
wheel built on another CPU, another numba), the package compiles at first use as before."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

WARM_UP = "import kinematics; kinematics.warm_up()"


class BuildPyWithKernels(build_py):
    """build_py, then the kernels compiled into the built package's own cache."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):  # the source tree caches for itself
            return
        cache = Path(self.build_lib, "kinematics", "__pycache__")
        for stale in [*cache.glob("*.nbi"), *cache.glob("*.nbc")]:  # of an earlier build
            stale.unlink()
        env = {key: value for key, value in os.environ.items() if key != "NUMBA_CACHE_DIR"}
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [self.build_lib,
                                                          os.environ.get("PYTHONPATH")]))
        env["PYTHONDONTWRITEBYTECODE"] = "1"  # numba's cache only; pip compiles the rest
        print("compiling the kinematics kernels into numba's cache (about a minute)",
              file=sys.stderr, flush=True)
        done = subprocess.run([sys.executable, "-c", WARM_UP], env=env, cwd=self.build_lib,
                              check=False)
        if done.returncode:
            print("warning: the kernels could not be compiled now; they will be at first use",
                  file=sys.stderr, flush=True)


setup(cmdclass={"build_py": BuildPyWithKernels})
