"""Geometry and kinematics of serial manipulators: numpy arrays in and out, compiled by numba.

Modules by topic: :mod:`~kinematics.chain` (the model; tool, limits, base), its readers
(:mod:`~kinematics.dh`, :mod:`~kinematics.urdf`, :mod:`~kinematics.mjcf`,
:mod:`~kinematics.formats`), :mod:`~kinematics.transforms` (SO(3) and SE(3)),
:mod:`~kinematics.forward` (poses and the geometric Jacobian), :mod:`~kinematics.jacobians`
(point, analytic, J-dot, twists), :mod:`~kinematics.analysis` (singularities),
:mod:`~kinematics.control`, :mod:`~kinematics.simulation`, :mod:`~kinematics.ik`, and
:mod:`~kinematics.answers` (checking a student's matrices), :mod:`~kinematics.grading`
(a student's MATLAB code run in a sandboxed Octave). Every public name is here.

Conventions: metres and radians; ``T_a_b`` / ``aTb`` is the pose of frame b in frame a; joint
j moves frame j about (revolute) or along (prismatic) its own z axis; Jacobian rows are
angular first ``[wx wy wz vx vy vz]`` unless :attr:`RowOrder.LINEAR_FIRST` is asked for.
"""

from . import _docs
from .analysis import Analysis, analyze, reach
from .answers import Answer, Diagnosis, Verdict, check_answer, check_answers, explanations
from .chain import (
    END_EFFECTOR_ALIAS,
    Chain,
    JointLimits,
    JointType,
    Link,
    joint_limits,
    joint_velocity_limits,
    with_tool,
)
from .control import joint_velocities, pose_error, reference_twist
from .conventions import Reference, RowOrder, express_jacobian, row_labels
from .dh import DHConvention, DHFormatError, DHRow, chain_from_dh, dh_transform
from .exceptions import (
    AnswerError,
    ArgumentError,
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
    MatrixTextError,
    MJCFError,
    NonFiniteConfigurationError,
    NonFiniteTransformError,
    RepresentationSingularityError,
    SubmissionError,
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
from .grading import (
    Grade,
    GradingUnavailableError,
    SandboxLimits,
    Submission,
    grade_submission,
    grade_submissions,
    grading_unavailable,
    submission_from_files,
    submission_from_path,
    submission_from_zip,
)
from .ik import IKResult, inverse_kinematics
from .jacobians import (
    AngleSet,
    analytic_jacobian,
    jacobian_derivative,
    point_jacobian,
    radians,
    twist,
)
from .mjcf import chain_from_mjcf, chain_to_mjcf
from .numerical import numerical_jacobian
from .printed import (
    PrintedMatrix,
    parse_matrix_text,
    parse_named_matrices,
    printed_matrix,
)
from .robots import ROBOTS, Robot, UnknownRobotError, assignment_arm, get_robot
from .runtime import set_threads, warm_up
from .simulation import Simulation, simulate
from .transforms import (
    invert_transform,
    quaternion_from_rotation,
    rotation_from_quaternion,
    rotation_from_rotation_vector,
    rotation_from_ypr,
    rotation_vector,
    rotation_x,
    rotation_y,
    rotation_z,
    skew,
    transform_from,
    vee,
    ypr_from_rotation,
)
from .urdf import UnsupportedJointError, URDFError, chain_from_urdf, chain_to_urdf
from .validation import ROTATION_TOLERANCE, check_configuration, check_transform
from .workspace import Workspace, workspace, workspace_grid

__all__ = [
    "END_EFFECTOR_ALIAS",
    "ROBOTS",
    "ROTATION_TOLERANCE",
    "Analysis",
    "AngleSet",
    "Answer",
    "AnswerError",
    "ArgumentError",
    "BottomRowError",
    "Chain",
    "ChainError",
    "ConfigurationError",
    "DHConvention",
    "DHFormatError",
    "DHRow",
    "Diagnosis",
    "EmptyChainError",
    "FrameNameError",
    "Grade",
    "GradingUnavailableError",
    "IKResult",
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
    "MJCFError",
    "MatrixTextError",
    "NonFiniteConfigurationError",
    "NonFiniteTransformError",
    "PrintedMatrix",
    "Reference",
    "RepresentationSingularityError",
    "Robot",
    "RowOrder",
    "SandboxLimits",
    "Simulation",
    "Submission",
    "SubmissionError",
    "TransformShapeError",
    "TranslationRangeError",
    "URDFError",
    "UnknownFrameError",
    "UnknownRobotError",
    "UnsupportedJointError",
    "Verdict",
    "Workspace",
    "analytic_jacobian",
    "analyze",
    "assignment_arm",
    "base_transforms",
    "chain_from_dh",
    "chain_from_dict",
    "chain_from_mjcf",
    "chain_from_urdf",
    "chain_to_dict",
    "chain_to_mjcf",
    "chain_to_urdf",
    "check_answer",
    "check_answers",
    "check_chain_configuration",
    "check_configuration",
    "check_transform",
    "dh_transform",
    "explanations",
    "express_jacobian",
    "forward_kinematics",
    "frame_poses",
    "get_robot",
    "grade_submission",
    "grade_submissions",
    "grading_unavailable",
    "inverse_kinematics",
    "invert_transform",
    "jacobian",
    "jacobian_derivative",
    "joint_limits",
    "joint_velocities",
    "joint_velocity_limits",
    "link_transforms",
    "numerical_jacobian",
    "parse_matrix_text",
    "parse_named_matrices",
    "point_jacobian",
    "pose_error",
    "printed_matrix",
    "quaternion_from_rotation",
    "radians",
    "reach",
    "reference_twist",
    "rotation_from_quaternion",
    "rotation_from_rotation_vector",
    "rotation_from_ypr",
    "rotation_vector",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "row_labels",
    "set_threads",
    "simulate",
    "skew",
    "submission_from_files",
    "submission_from_path",
    "submission_from_zip",
    "transform",
    "transform_from",
    "transform_wrt_base",
    "twist",
    "vee",
    "warm_up",
    "with_tool",
    "workspace",
    "workspace_grid",
    "ypr_from_rotation",
]

_docs.fill(value for name, value in list(globals().items()) if name in __all__ and callable(value))
