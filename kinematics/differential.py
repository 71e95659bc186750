"""Deprecated: split by topic into :mod:`kinematics.jacobians` and :mod:`kinematics.analysis`;
quaternions moved to :mod:`kinematics.transforms`. Import from ``kinematics`` (every name is
there) or from the new modules; names read from here still work, with a
:class:`DeprecationWarning`."""

from __future__ import annotations

from ._moved import forwarder

_MOVED = {
    "ANGLE_ROWS": "jacobians",
    "Analysis": "analysis",
    "AngleSet": "jacobians",
    "RANK_RTOL": "analysis",
    "RepresentationSingularityError": "exceptions",
    "SINGULAR_PITCH": "jacobians",
    "analytic_jacobian": "jacobians",
    "analyze": "analysis",
    "jacobian_derivative": "jacobians",
    "point_jacobian": "jacobians",
    "quaternion_from_rotation": "transforms",
    "radians": "jacobians",
    "rank_tolerance": "analysis",
    "reach": "analysis",
    "twist": "jacobians",
}

__getattr__ = forwarder("differential", _MOVED)
