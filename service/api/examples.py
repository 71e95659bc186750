"""Examples for the OpenAPI document: the assignment arm, with the assignment's numbers."""

from __future__ import annotations

from typing import Any

import kinematics as K
from kinematics import assignment_arm, chain_to_dict

_ROBOT = assignment_arm()
ASSIGNMENT_CHAIN: dict[str, Any] = chain_to_dict(_ROBOT.chain)
ASSIGNMENT_Q: list[Any] = [round(value, 10) for value in _ROBOT.q.tolist()]
ASSIGNMENT_BUILD_TREE: dict[str, Any] = {  # the course template's names for the same chain
    "iTj_0": [link.transform.tolist() for link in _ROBOT.chain.links],
    "jointType": [joint.course_code for joint in _ROBOT.chain.joint_types]}

_INFO: dict[str, Any] = {"robot": _ROBOT.name, "batch": False, "configurations": 1,
         "frames": list(_ROBOT.chain.frame_names), "joints": list(_ROBOT.chain.joint_names),
         "joint_types": [joint.value for joint in _ROBOT.chain.moving_joint_types],
         "limits": _ROBOT.chain.limits_by_joint()}

# The numbers are the assignment's, not this library's: bTe and 5T3 as printed (section
# 2.2.2, q = [π/4, -π/4, 0, -π/4, 0, 0.15, π/4]); the Jacobian by the textbook formula
# [z_j; z_j × (p_e - p_j)] from the printed link transforms; its singular values by numpy's
# SVD of that Jacobian. 4 decimals.
S = 0.7071
PRINTED_bTe = [[-0.5, -0.5, -S, -0.7039], [0.5, 0.5, -S, -0.7039], [S, -S, 0.0, 0.5155],
               [0.0, 0.0, 0.0, 1.0]]
PRINTED_5T3 = [[0.0, S, -S, 0.2298], [-1.0, 0.0, 0.0, 0.0], [0.0, S, S, -0.3248],
               [0.0, 0.0, 0.0, 1.0]]
TEXTBOOK_J = [[0.0, -S, -0.5, -S, -S, 0.0, -S], [0.0, S, -0.5, S, -S, 0.0, -S],
              [1.0, 0.0, S, 0.0, 0.0, 0.0, 0.0], [0.7039, 0.2125, 0.3475, 0.0, 0.0, -S, 0.0],
              [-0.7039, 0.2125, -0.3475, 0.0, 0.0, -S, 0.0],
              [0.0, 0.9955, 0.0, 0.695, 0.0, 0.0, 0.0]]
SINGULAR_VALUES = [1.8765, 1.795, 1.4129, 1.0088, 0.1587, 0.1185]

JACOBIAN_RESULT_EXAMPLE: dict[str, Any] = {
    "frame": "7", "reference": "base", "rows": list(K.row_labels()),
    "columns": list(_ROBOT.chain.joint_names), "matrix": TEXTBOOK_J,
}
GEOMETRY_EXAMPLE: dict[str, Any] = {
    **_INFO, "base_frames": ["7"], "base_transforms": [PRINTED_bTe],
    "jacobian": JACOBIAN_RESULT_EXAMPLE,
}
TRANSFORM_EXAMPLE: dict[str, Any] = {**_INFO, "frame": "3", "wrt": "5",
                                     "transform": PRINTED_5T3}
JACOBIAN_EXAMPLE: dict[str, Any] = {**_INFO, "jacobian": JACOBIAN_RESULT_EXAMPLE}
ANALYSIS_EXAMPLE: dict[str, Any] = {**_INFO, "frame": "7", "analysis": {
    "rows": list(K.row_labels()), "singular_values": SINGULAR_VALUES, "tolerance": 1.8766e-09,
    "rank": 6, "singular": False, "condition_number": 15.8371,
    "manipulability": {"all": 0.0903, "trans": 1.3677, "rot": 2.6458},
    "lost_directions": [], "coincident": [["5", "7"]], "parallel": [["2", "4"], ["5", "7"]]}}
ERROR_EXAMPLE: dict[str, Any] = {"detail": [{
    "loc": ["body", "chain", "links", 3, "transform"],
    "msg": "link 4: rotation block is not orthonormal (max |R Rᵀ - I| = 0.1, tolerance 1e-06)",
    "type": "improper_rotation"}]}
