"""Exceptions raised by the kinematics package.

Every error has one root, so callers can catch the package's errors without catching
unrelated ones, and the service can map the whole family to HTTP in one place::

    KinematicsError (ValueError)
    ├── ChainError                 the chain definition is wrong
    │   ├── InvalidTransformError  a zero-configuration transform is not a rigid transform
    │   │   ├── TransformShapeError      not a 4x4 matrix
    │   │   ├── NonFiniteTransformError  NaN or infinity in the matrix
    │   │   ├── BottomRowError           last row is not [0 0 0 1]
    │   │   ├── ImproperRotationError    rotation block not orthonormal or det != +1
    │   │   └── TranslationRangeError    translation so large that results would overflow
    │   ├── JointTypeError         unknown joint type
    │   ├── FrameNameError         empty, duplicated or reserved frame name
    │   └── EmptyChainError        a chain with no links
    ├── ConfigurationError         q is wrong
    │   ├── JointCountError        q has the wrong shape or number of joints
    │   └── NonFiniteConfigurationError  NaN or infinity in q
    └── UnknownFrameError          a frame name or index the chain does not have

Messages name the offending link, field or frame, so they can be shown to a user as they are.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = [
    "BottomRowError",
    "ChainError",
    "ConfigurationError",
    "EmptyChainError",
    "FrameNameError",
    "ImproperRotationError",
    "InvalidTransformError",
    "JointCountError",
    "JointTypeError",
    "KinematicsError",
    "NonFiniteConfigurationError",
    "NonFiniteTransformError",
    "TransformShapeError",
    "TranslationRangeError",
    "UnknownFrameError",
]


class KinematicsError(ValueError):
    """Root of every error the kinematics package raises on bad input."""


class ChainError(KinematicsError):
    """The chain definition is invalid."""


class InvalidTransformError(ChainError):
    """A link's zero-configuration transform is not a valid rigid transform.

    ``link`` is the 1-based index of the link (frame ``link`` relative to ``link - 1``).
    """

    def __init__(self, message: str, *, link: int | None = None) -> None:
        super().__init__(message)
        self.link = link


class TransformShapeError(InvalidTransformError):
    """The transform is not a 4x4 matrix."""


class NonFiniteTransformError(InvalidTransformError):
    """The transform holds NaN or infinity."""


class BottomRowError(InvalidTransformError):
    """The last row of the transform is not ``[0, 0, 0, 1]``."""


class ImproperRotationError(InvalidTransformError):
    """The rotation block is not orthonormal, or its determinant is not +1."""


class TranslationRangeError(InvalidTransformError):
    """The translation is so large that poses or Jacobians would overflow float64."""


class JointTypeError(ChainError):
    """The joint type is not one of revolute (0), prismatic (1) or fixed."""


class FrameNameError(ChainError):
    """A frame name is empty, duplicated or otherwise unusable."""


class EmptyChainError(ChainError):
    """The chain has no links."""


class ConfigurationError(KinematicsError):
    """The joint configuration q is invalid."""


class JointCountError(ConfigurationError):
    """q does not have shape ``(dof,)`` or ``(N, dof)``."""

    def __init__(self, message: str, *, expected: int, got: tuple[int, ...]) -> None:
        super().__init__(message)
        self.expected = expected
        self.got = got


class NonFiniteConfigurationError(ConfigurationError):
    """q holds NaN or infinity."""


class UnknownFrameError(KinematicsError):
    """The chain has no frame of that name or index."""

    def __init__(self, frame: object, valid: Sequence[str]) -> None:
        super().__init__(f"unknown frame {frame!r}; valid frames are: {', '.join(valid)}")
        self.frame = frame
        self.valid = tuple(valid)
