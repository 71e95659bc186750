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
    │   ├── JointLimitsError       joint limits that are not finite numbers
    │   ├── FrameNameError         empty, duplicated or reserved frame name
    │   ├── EmptyChainError        a chain with no links
    │   ├── DHFormatError          a DH table is malformed
    │   ├── URDFError              a URDF is malformed or not a usable serial chain
    │   │   └── UnsupportedJointError  floating, planar, mimic, ball or free joints
    │   └── MJCFError              an MJCF model is malformed or not a usable serial chain
    ├── ConfigurationError         q is wrong
    │   ├── JointCountError        q has the wrong shape or number of joints
    │   ├── NonFiniteConfigurationError  NaN or infinity in q
    │   └── ArgumentError          another argument is wrong: point, rows, mask, goal, dt, ...
    ├── RepresentationSingularityError  an angle set singular at this orientation
    ├── UnknownFrameError          a frame name or index the chain does not have
    ├── UnknownRobotError          no built-in robot of that name
    ├── MatrixTextError            text that is not a printed matrix (names the line)
    ├── AnswerError                an answer to check of the wrong size, or an unknown link
    ├── SubmissionError            code to grade that cannot be: no class file, too large, a
    │                              broken zip
    └── GradingUnavailableError    no Octave or no sandbox on this machine (not bad input:
                                   also a RuntimeError)

Messages name the offending link, field or frame, so they can be shown to a user as they are.
Each error also says where it is, as data: ``location`` is the path of the offending field in
the chain's description (``("links", 3, "transform")``, ``("dh", "rows", 2, "a")``,
``("tool",)``, ``("urdf",)``; empty when it is the whole input), and ``code`` is a stable
snake-case name of the problem (``"improper_rotation"``).
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = [
    "AnswerError",
    "ArgumentError",
    "BottomRowError",
    "ChainError",
    "ConfigurationError",
    "DHFormatError",
    "EmptyChainError",
    "FrameNameError",
    "GradingUnavailableError",
    "ImproperRotationError",
    "InvalidTransformError",
    "JointCountError",
    "JointLimitsError",
    "JointTypeError",
    "KinematicsError",
    "MJCFError",
    "MatrixTextError",
    "NonFiniteConfigurationError",
    "NonFiniteTransformError",
    "RepresentationSingularityError",
    "SubmissionError",
    "TransformShapeError",
    "TranslationRangeError",
    "URDFError",
    "UnknownFrameError",
    "UnknownRobotError",
    "UnsupportedJointError",
    "listed",
    "shown",
]

Location = tuple[str | int, ...]

SHOWN_CHARACTERS = 64
"""How much of a user-given name an error message repeats."""


def shown(value: object) -> str:
    """``repr(value)``, cut to :data:`SHOWN_CHARACTERS` characters: names echoed in messages.

    Parameters
    ----------
    value : object
        What a message quotes (a name, a key).

    Returns
    -------
    str
        Its ``repr``, with ``…`` where it was cut.
    """
    text = repr(value)
    return text if len(text) <= SHOWN_CHARACTERS else text[:SHOWN_CHARACTERS - 1] + "…"


def listed(names: Sequence[str], most: int = 40) -> str:
    """``names`` joined by commas, the middle left out past ``most`` of them.

    Parameters
    ----------
    names : sequence of str
        What a message lists (frames, robots).
    most : int
        How many to show at most.

    Returns
    -------
    str
        The list, with ``… (k more)`` where names were left out.
    """
    if len(names) <= most:
        return ", ".join(names)
    return ", ".join([*names[:most - 10], f"… ({len(names) - most + 1} more)", *names[-9:]])


class KinematicsError(ValueError):
    """Root of every error the kinematics package raises on bad input."""

    code = "kinematics_error"

    def __init__(self, message: str, *, location: Location = ()) -> None:
        super().__init__(message)
        self.location = tuple(location)

    def at(self, *prefix: str | int) -> KinematicsError:
        """The same error placed under ``prefix`` (e.g. a DH row for a derived link)."""
        self.location = (*prefix, *self.location)
        return self


class ChainError(KinematicsError):
    """The chain definition is invalid."""

    code = "invalid_chain"


class InvalidTransformError(ChainError):
    """A link's zero-configuration transform is not a valid rigid transform.

    ``link`` is the 1-based index of the link (frame ``link`` relative to ``link - 1``).
    """

    code = "invalid_transform"

    def __init__(self, message: str, *, link: int | None = None) -> None:
        super().__init__(message, location=() if link is None else ("links", link - 1,
                                                                      "transform"))
        self.link = link


class TransformShapeError(InvalidTransformError):
    """The transform is not a 4x4 matrix."""

    code = "transform_shape"


class NonFiniteTransformError(InvalidTransformError):
    """The transform holds NaN or infinity."""

    code = "non_finite_transform"


class BottomRowError(InvalidTransformError):
    """The last row of the transform is not ``[0, 0, 0, 1]``."""

    code = "bottom_row"


class ImproperRotationError(InvalidTransformError):
    """The rotation block is not orthonormal, or its determinant is not +1."""

    code = "improper_rotation"


class TranslationRangeError(InvalidTransformError):
    """The translation is so large that poses or Jacobians would overflow float64."""

    code = "translation_range"


class _LinkFieldError(ChainError):
    """An error in one field of link ``link`` (1-based) of a course-form chain."""

    field = ""

    def __init__(self, message: str, *, link: int | None = None) -> None:
        super().__init__(message, location=() if link is None else ("links", link - 1,
                                                                      self.field))
        self.link = link


class JointTypeError(_LinkFieldError):
    """The joint type is not one of revolute (0), prismatic (1) or fixed."""

    code = "joint_type"
    field = "joint"


class JointLimitsError(_LinkFieldError):
    """Joint limits that are not finite numbers, or lower above upper."""

    code = "joint_limits"
    field = "limits"


class FrameNameError(_LinkFieldError):
    """A frame name is empty, duplicated or otherwise unusable."""

    code = "frame_name"
    field = "name"


class EmptyChainError(ChainError):
    """The chain has no links."""

    code = "empty_chain"


class DHFormatError(ChainError):
    """A DH table is malformed: a field is missing or not a finite number."""

    code = "dh_format"


class URDFError(ChainError):
    """The URDF is malformed, or does not describe a usable serial chain. ``line`` is the
    line of the URDF at fault, where known."""

    code = "urdf"

    def __init__(self, message: str, *, line: int | None = None) -> None:
        super().__init__(message if line is None else f"line {line}: {message}",
                         location=("urdf",))
        self.line = line


class UnsupportedJointError(URDFError):
    """A floating, planar or mimic joint (URDF), a ball or free joint or several joints in
    one body (MJCF): not a one-degree-of-freedom serial joint. Located at the document."""

    code = "unsupported_joint"

    def __init__(self, message: str, *, line: int | None = None,
                 location: tuple[str, ...] = ("urdf",)) -> None:
        super().__init__(message, line=line)
        self.location = location


class MJCFError(ChainError):
    """The MJCF model is malformed, or does not describe a usable serial chain. ``line`` is
    the line of the document at fault, where known."""

    code = "mjcf"

    def __init__(self, message: str, *, line: int | None = None) -> None:
        super().__init__(message if line is None else f"line {line}: {message}",
                         location=("mjcf",))
        self.line = line


class ConfigurationError(KinematicsError):
    """The joint configuration q is invalid."""

    code = "invalid_configuration"


class ArgumentError(ConfigurationError):
    """An argument other than q is invalid: a point, rows, a mask, a goal, dt, angles, limits.

    A subclass of :class:`ConfigurationError` so that code written when every argument error
    was one still catches it; its ``code`` (the service's error type) is unchanged too."""


class JointCountError(ConfigurationError):
    """q does not have shape ``(dof,)`` or ``(N, dof)``."""

    code = "joint_count"

    def __init__(self, message: str, *, expected: int, got: tuple[int, ...]) -> None:
        super().__init__(message)
        self.expected = expected
        self.got = got


class NonFiniteConfigurationError(ConfigurationError):
    """q holds NaN or infinity."""

    code = "non_finite_configuration"


class RepresentationSingularityError(KinematicsError):
    """The chosen angle set is singular at this orientation (e.g. pitch ±π/2 for ZYX)."""

    code = "representation_singularity"


class UnknownFrameError(KinematicsError):
    """The chain has no frame of that name or index."""

    code = "unknown_frame"

    def __init__(self, frame: object, valid: Sequence[str]) -> None:
        super().__init__(f"unknown frame {shown(frame)}; valid frames are: {listed(valid)}")
        self.frame = frame
        self.valid = tuple(valid)


class UnknownRobotError(KinematicsError):
    """No built-in robot has that name."""

    code = "unknown_robot"

    def __init__(self, name: str, valid: Sequence[str]) -> None:
        super().__init__(f"unknown robot {shown(name)}; built-in robots are: {', '.join(valid)}")
        self.name = name
        self.valid = tuple(valid)


class MatrixTextError(KinematicsError):
    """Text that is not a printed matrix; ``line`` is the line at fault (1-based), if any."""

    code = "matrix_text"

    def __init__(self, message: str, *, line: int | None = None) -> None:
        super().__init__(message if line is None else f"line {line}: {message}")
        self.line = line


class AnswerError(KinematicsError):
    """An answer that cannot be checked: wrong size for its kind, or an unknown link."""

    code = "answer"


class SubmissionError(KinematicsError):
    """A submission that cannot be graded: no class file, too many or too large files, a
    file name that is not MATLAB's, a broken zip."""

    code = "submission"


class GradingUnavailableError(KinematicsError, RuntimeError):
    """Octave or the sandbox is missing here; the message says which and why. Not the
    input's fault (so also a :class:`RuntimeError`): the same code grades where they are."""

    code = "grading_unavailable"
