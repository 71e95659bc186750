"""The formulas written the plain numpy way, one configuration at a time: a test oracle for
the compiled kernel (it shares no code with it)."""

from __future__ import annotations

import numpy as np

import kinematics as K


def joint_motion(joint: K.JointType, value: float) -> np.ndarray:
    """``Rz(q)`` for a revolute joint, ``Tz(q)`` for a prismatic one, I for a fixed one."""
    M = np.eye(4)
    if joint is K.JointType.REVOLUTE:
        c, s = np.cos(value), np.sin(value)
        M[:2, :2] = [[c, -s], [s, c]]
    elif joint is K.JointType.PRISMATIC:
        M[2, 3] = value
    return M


def reference(chain: K.Chain, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Link transforms ``(n, 4, 4)``, base poses ``(n + 1, 4, 4)`` and the Jacobian of every
    frame (base axes, angular first) for one configuration."""
    links, poses = [], [np.eye(4)]
    values = iter(q)
    for link in chain.links:
        value = next(values) if link.joint.is_moving else 0.0
        links.append(link.transform @ joint_motion(link.joint, value))
        poses.append(poses[-1] @ links[-1])
    jacobians = []
    for k in range(chain.n_links + 1):
        J = np.zeros((6, chain.dof))
        for col, j in enumerate(chain.moving_links):
            if j > k:
                break
            z, p = poses[j][:3, 2], poses[j][:3, 3]
            if chain.joint_types[j - 1] is K.JointType.REVOLUTE:
                J[:3, col], J[3:, col] = z, np.cross(z, poses[k][:3, 3] - p)
            else:
                J[3:, col] = z
        jacobians.append(J)
    return np.array(links), np.array(poses), jacobians
