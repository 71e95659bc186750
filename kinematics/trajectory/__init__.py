"""Trajectories: joint space (:mod:`.joint`: quintic, trapezoidal, via points), checks
against the joint limits (:mod:`.limits`) and straight Cartesian lines followed by inverse
kinematics (:mod:`.cartesian`). Seconds, radians and metres; samples first, ``(N, dof)``."""

from .cartesian import (
    JUMP_THRESHOLD,
    SINGULAR_TOLERANCE,
    CartesianPath,
    PathFailure,
    cartesian_line,
    line_poses,
)
from .joint import Trajectory, quintic, sample_times, trapezoidal, via_points
from .limits import Violation, check_limits

__all__ = [
    "JUMP_THRESHOLD",
    "SINGULAR_TOLERANCE",
    "CartesianPath",
    "PathFailure",
    "Trajectory",
    "Violation",
    "cartesian_line",
    "check_limits",
    "line_poses",
    "quintic",
    "sample_times",
    "trapezoidal",
    "via_points",
]
