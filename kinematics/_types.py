"""Array aliases shared by the package. Shapes are documented where each alias is used."""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray: TypeAlias = NDArray[np.float64]
Transform: TypeAlias = NDArray[np.float64]  # (..., 4, 4) homogeneous, metres
Rotation: TypeAlias = NDArray[np.float64]  # (..., 3, 3)
Jacobian: TypeAlias = NDArray[np.float64]  # (..., 6, dof)

__all__ = ["ArrayLike", "FloatArray", "Jacobian", "Rotation", "Transform"]
