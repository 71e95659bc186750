"""Geometry and direct kinematics of serial manipulators, in numpy.

Conventions: metres and radians; ``T_a_b`` / ``aTb`` is the pose of frame b in frame a; joint
j moves frame j about (revolute) or along (prismatic) its own z axis; Jacobian rows are
angular first ``[wx wy wz vx vy vz]`` unless :attr:`RowOrder.LINEAR_FIRST` is asked for.
"""

from .chain import END_EFFECTOR_ALIAS, Chain, JointLimits, JointType, Link
from .conventions import Reference, RowOrder, express_jacobian, row_labels
from .dh import DHConvention, DHFormatError, DHRow, chain_from_dh, dh_transform
from .exceptions import (
    BottomRowError,
    ChainError,
    ConfigurationError,
    EmptyChainError,
    FrameNameError,
    ImproperRotationError,
    InvalidTransformError,
    JointCountError,
    JointLimitsError,
    JointTypeError,
    KinematicsError,
    NonFiniteConfigurationError,
    NonFiniteTransformError,
    TransformShapeError,
    TranslationRangeError,
    UnknownFrameError,
)
from .formats import chain_from_dict, chain_to_dict
from .forward import (
    Kinematics,
    base_transforms,
    check_chain_configuration,
    forward_kinematics,
    frame_poses,
    jacobian,
    link_transforms,
    transform,
    transform_wrt_base,
)
from .numerical import numerical_jacobian
from .robots import ROBOTS, Robot, UnknownRobotError, assignment_arm, get_robot
from .transforms import (
    invert_transform,
    rotation_from_ypr,
    rotation_x,
    rotation_y,
    rotation_z,
    transform_from,
    ypr_from_rotation,
)
from .urdf import UnsupportedJointError, URDFError, chain_from_urdf, chain_to_urdf
from .validation import ROTATION_TOLERANCE, check_configuration, check_transform

__all__ = [
    "END_EFFECTOR_ALIAS",
    "ROBOTS",
    "ROTATION_TOLERANCE",
    "BottomRowError",
    "Chain",
    "ChainError",
    "ConfigurationError",
    "DHConvention",
    "DHFormatError",
    "DHRow",
    "EmptyChainError",
    "FrameNameError",
    "ImproperRotationError",
    "InvalidTransformError",
    "JointCountError",
    "JointLimits",
    "JointLimitsError",
    "JointType",
    "JointTypeError",
    "Kinematics",
    "KinematicsError",
    "Link",
    "NonFiniteConfigurationError",
    "NonFiniteTransformError",
    "Reference",
    "Robot",
    "RowOrder",
    "TransformShapeError",
    "TranslationRangeError",
    "URDFError",
    "UnknownFrameError",
    "UnknownRobotError",
    "UnsupportedJointError",
    "assignment_arm",
    "base_transforms",
    "chain_from_dh",
    "chain_from_dict",
    "chain_from_urdf",
    "chain_to_dict",
    "chain_to_urdf",
    "check_chain_configuration",
    "check_configuration",
    "check_transform",
    "dh_transform",
    "express_jacobian",
    "forward_kinematics",
    "frame_poses",
    "get_robot",
    "invert_transform",
    "jacobian",
    "link_transforms",
    "numerical_jacobian",
    "rotation_from_ypr",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "row_labels",
    "transform",
    "transform_from",
    "transform_wrt_base",
    "ypr_from_rotation",
]
