"""Deprecated: split by topic into :mod:`kinematics.control`,
:mod:`kinematics.simulation` and :mod:`kinematics.ik`; the tool frame and the joint limits
moved beside the chain (:mod:`kinematics.chain`), the rotation vector to
:mod:`kinematics.transforms`. Import from ``kinematics`` (every name is there) or from the
new modules; names read from here still work, with a :class:`DeprecationWarning`."""

from __future__ import annotations

from ._moved import forwarder

_MOVED = {
    "DISTINCT": "ik",
    "IKResult": "ik",
    "IK_ITERATIONS": "ik",
    "IK_RESTARTS": "ik",
    "LM_BIAS": "ik",
    "Simulation": "simulation",
    "inverse_kinematics": "ik",
    "joint_limits": "chain",
    "joint_velocities": "control",
    "joint_velocity_limits": "chain",
    "pose_error": "control",
    "reference_twist": "control",
    "rotation_vector": "transforms",
    "simulate": "simulation",
    "with_tool": "chain",
}

__getattr__ = forwarder("motion", _MOVED)
