"""Octave and the sandbox for a test: skipped locally without them, a failure in CI, where
.ci/system-packages installs them."""

from __future__ import annotations

import os

import pytest

from kinematics.grading import grading_unavailable


def needs_grader(*, sandbox: bool = True) -> None:
    """Skip (fail in CI) unless Octave, and the sandbox if asked for, can run here."""
    problem = grading_unavailable(sandbox=sandbox)
    if problem is None:
        return
    if os.environ.get("CI") == "true":
        pytest.fail(f"{problem}: .ci/system-packages installs octave and bubblewrap")
    pytest.skip(problem)
