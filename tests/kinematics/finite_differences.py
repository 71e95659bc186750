"""A finite-difference Jacobian built only from the forward kinematics: the test oracle."""

from __future__ import annotations

import numpy as np

import kinematics as K


def numerical_jacobian(chain: K.Chain, q: np.ndarray, frame: int, h: float = 1e-6) -> np.ndarray:
    """Central differences of ``bTk(q)``: linear rows from the origin, angular from Ṙ Rᵀ.

    Returns ``(6, dof)``, base projection, angular rows first.
    """
    T = K.transform_wrt_base(chain, q, frame)
    J = np.zeros((6, chain.dof))
    for j in range(chain.dof):
        dq = np.zeros(chain.dof)
        dq[j] = h
        T_plus = K.transform_wrt_base(chain, q + dq, frame)
        T_minus = K.transform_wrt_base(chain, q - dq, frame)
        dT = (T_plus - T_minus) / (2 * h)
        W = dT[:3, :3] @ T[:3, :3].T  # skew-symmetric: [ω]×
        J[:3, j] = [W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]
        J[:3, j] /= 2
        J[3:, j] = dT[:3, 3]
    return J
