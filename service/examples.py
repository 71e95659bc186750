"""Examples for the OpenAPI document, built from the library's assignment arm."""

from __future__ import annotations

from typing import Any

import numpy as np

import kinematics as K
from kinematics import assignment_arm
from kinematics.formats import chain_to_dict

_ROBOT = assignment_arm()
ASSIGNMENT_CHAIN: dict[str, Any] = chain_to_dict(_ROBOT.chain)
ASSIGNMENT_Q: list[Any] = [round(value, 10) for value in _ROBOT.q.tolist()]

_KIN = K.forward_kinematics(_ROBOT.chain, _ROBOT.q, jacobian_of="e")
_INFO: dict[str, Any] = {"robot": _ROBOT.name, "batch": False, "configurations": 1,
         "frames": list(_ROBOT.chain.frame_names), "joints": list(_ROBOT.chain.joint_names),
         "joint_types": [joint.value for joint in _ROBOT.chain.moving_joint_types],
         "limits": _ROBOT.chain.limits_by_joint()}


def _rounded(array: np.ndarray) -> list[Any]:
    """A matrix for the documentation: 4 decimals, as in the assignment, without -0.0."""
    rounded: list[Any] = (np.round(array, 4) + 0.0).tolist()
    return rounded


JACOBIAN_RESULT_EXAMPLE: dict[str, Any] = {
    "frame": "7", "reference": "base", "rows": list(K.row_labels()),
    "columns": list(_ROBOT.chain.joint_names), "matrix": _rounded(_KIN.jacobian()),
}
GEOMETRY_EXAMPLE: dict[str, Any] = {
    **_INFO, "base_frames": ["7"], "base_transforms": [_rounded(_KIN.pose("e"))],
    "jacobian": JACOBIAN_RESULT_EXAMPLE,
}
TRANSFORM_EXAMPLE: dict[str, Any] = {**_INFO, "frame": "3", "wrt": "5",
                     "transform": _rounded(_KIN.transform("3", wrt="5"))}
JACOBIAN_EXAMPLE: dict[str, Any] = {**_INFO, "jacobian": JACOBIAN_RESULT_EXAMPLE}
ERROR_EXAMPLE: dict[str, Any] = {"detail": [{
    "loc": ["body", "chain", "links", 3, "transform"],
    "msg": "link 4: rotation block is not orthonormal (max |R Rᵀ - I| = 0.1, tolerance 1e-06)",
    "type": "improper_rotation"}]}
