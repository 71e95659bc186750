"""Examples for the OpenAPI document, built from the library's assignment arm."""

from __future__ import annotations

from kinematics import assignment_arm
from kinematics.formats import chain_to_dict

_ROBOT = assignment_arm()
ASSIGNMENT_CHAIN = chain_to_dict(_ROBOT.chain)
ASSIGNMENT_Q = [round(value, 10) for value in _ROBOT.q.tolist()]
