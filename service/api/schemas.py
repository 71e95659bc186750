"""Request and response models of the HTTP API (pydantic v2; no numpy, no maths).

Units: metres and radians. Matrices are row-major nested lists, ``T[row][col]``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    ModelWrapValidatorHandler,
    Tag,
    ValidationError,
    ValidationInfo,
    ValidatorFunctionWrapHandler,
    WrapValidator,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from kinematics import (
    IK_ITERATIONS,
    IK_RESTARTS,
    JUMP_THRESHOLD,
    MAX_MJCF_BYTES,
    MAX_URDF_BYTES,
    PRINTED_ROTATION_TOLERANCE,
    ROBOTS,
    KinematicsError,
    get_robot,
    parse_dh_text,
    shown,
)
from service.api.examples import (
    ANALYSIS_EXAMPLE,
    ASSIGNMENT_BUILD_TREE,
    ASSIGNMENT_CHAIN,
    ASSIGNMENT_Q,
    ERROR_EXAMPLE,
    GEOMETRY_EXAMPLE,
    JACOBIAN_RESULT_EXAMPLE,
    TRANSFORM_EXAMPLE,
)
from service.api.limits import Limit, settings_of
from service.reports.engines import DEFAULT_ENGINE, PdfEngine
from service.settings import Settings

MAX_LINKS, MAX_NAME = Limit("max_links", "value"), Limit("max_name_length", "length")
"""The size limits the schema states (``maxItems``, ``maxLength``, ``maximum``) are the
running app's settings (:mod:`service.api.limits`), so that a request too large is refused
by size, before anything is built, and the OpenAPI document says where the limits are."""
MAX_TEXT = 200
"""Longest free text: a chain's name, a report's title."""

FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
Row4 = Annotated[list[FiniteFloat], Field(min_length=4, max_length=4)]
Vector3 = Annotated[list[FiniteFloat], Field(min_length=3, max_length=3)]
Matrix4 = Annotated[
    list[Row4],
    Field(min_length=4, max_length=4, description="4x4 homogeneous transform, row-major, metres"),
]
Matrix = list[list[float]]
Name = Annotated[str, Field(min_length=1), MAX_NAME]


def _not_boolean(value: object) -> object:
    if isinstance(value, bool):  # True == 1 in Python: refuse it before the literal check
        raise ValueError("a course code is the number 0 or 1, not a boolean")
    return value


def _unique(values: list[Any]) -> list[Any]:
    if len(set(map(repr, values))) != len(values):
        raise ValueError("entries must be unique")
    return values


def one_error(kind: str, message: str | Callable[[Settings | None], str]) -> WrapValidator:
    """Report a union's failure as one error of ``kind`` at the field itself (pydantic would
    give one error per member, each located under the member's name). ``message`` (or what
    it returns for the validation's settings, when the message names a limit of them) may
    name the value given as ``{given}``."""
    def validate(value: Any, handler: ValidatorFunctionWrapHandler,
                 info: ValidationInfo) -> Any:
        try:
            return handler(value)
        except ValidationError:
            text = message if isinstance(message, str) else message(settings_of(info))
            raise PydanticCustomError(kind, text, {"given": shown(value)}) from None
    return WrapValidator(validate)


JointName = Literal["revolute", "prismatic", "fixed"]
CourseCode = Annotated[Literal[0, 1], BeforeValidator(_not_boolean)]
BuildTreeCode = Annotated[
    Literal[0, 1, 2], BeforeValidator(_not_boolean),
    one_error("joint_type", "unknown joint type {given}; jointType holds 0 (revolute), "
              "1 (prismatic) or 2 (fixed)")]
BUILD_TREE_JOINTS: dict[int, JointName] = {0: "revolute", 1: "prismatic", 2: "fixed"}
"""The course template's jointType codes (BuildTree)."""
LinkTransforms = Annotated[list[Matrix4], Field(min_length=1), Limit("max_links")]
JointCodes = Annotated[list[BuildTreeCode], Limit("max_links")]
RowsName = Literal["angular_first", "linear_first"]
ReferenceName = Literal["base", "frame"]
_JOINT_MESSAGE = "unknown joint type {given}; expected 'revolute' (0), 'prismatic' (1)"

FrameRef = Annotated[
    Name | Annotated[int, Field(ge=0), MAX_LINKS],
    one_error("frame_ref", lambda settings: f"a frame is a name of 1 to "
              f"{MAX_NAME.bound(settings)} characters or an index from 0 to "
              f"{MAX_LINKS.bound(settings)}, got {{given}}"),
    Field(description="A frame name (e.g. 'b', '3', 'e') or index (0 = base … n)."),
]


def _q_kind(value: Any) -> str | None:
    if isinstance(value, list) and value:
        return "batch" if isinstance(value[0], list) else "one"
    if isinstance(value, list):
        return "one"  # [] : a chain of fixed links only
    return None


MAX_DOF = Limit("max_links", floor=max(get_robot(name).chain.dof for name in ROBOTS))
"""Longest q: a chain's links bound it, and so does the largest built-in robot."""

Configuration = Annotated[
    list[FiniteFloat],
    MAX_DOF,
    Field(description="One configuration: one value per moving joint, in chain order; radians "
          "(revolute) and metres (prismatic)."),
]
Batch = Annotated[
    list[Configuration],
    Field(min_length=1, description="A batch: a list of configurations, answered in order."),
    Limit("max_configurations"),
]
Q = Annotated[
    Annotated[Configuration, Tag("one")] | Annotated[Batch, Tag("batch")],
    Discriminator(_q_kind, custom_error_type="q_shape",
                  custom_error_message="q must be a list of numbers or a list of such lists"),
]


class Model(BaseModel):
    """Base of every request model: unknown fields are an error, not silently dropped, and
    no value is coerced (``"1"`` is not a number, ``1`` is not ``true``)."""

    model_config = ConfigDict(extra="forbid", strict=True)


def documented(*examples: dict[str, Any]) -> Callable[[dict[str, Any]], None]:
    """The JSON schema's ``examples``, and the rule every request follows: a built-in
    ``robot`` (q optional) or an inline ``chain`` with its ``q``, never both — stated as
    ``dependentRequired`` / ``dependentSchemas`` (JSON Schema 2020-12, which OpenAPI 3.1
    uses), a form client generators keep their models for (a top-level ``oneOf`` makes
    openapi-python-client drop the request model). That one of the two is given at all is in
    the description: JSON Schema would need an ``anyOf`` for it."""
    def extra(schema: dict[str, Any]) -> None:
        schema["examples"] = list(examples)
        schema["dependentRequired"] = {"chain": ["q"]}
        schema["dependentSchemas"] = {"chain": {"not": {"required": ["robot"]}}}
        schema["description"] = (schema.get("description", "").rstrip(".") + ". Give "
                                  "`robot` (q then optional) or `chain` with its `q`, not both.")
    return extra


class LimitsSpec(Model):
    """Joint limits as a robot description gives them (rad or m, rad/s or m/s, N·m or N)."""

    lower: FiniteFloat | None = None
    upper: FiniteFloat | None = None
    velocity: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None = None
    effort: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None = None


class LinkSpec(Model):
    """One link: frame j relative to frame j-1 at q = 0, and the type of joint j."""

    transform: Matrix4 = Field(description="iTj_0: pose of frame j in frame j-1 when q = 0.")
    joint: Annotated[JointName | CourseCode,
                     one_error("joint_type", _JOINT_MESSAGE + " or 'fixed'")] = Field(
        "revolute",
        description="Joint type by name, or by the course's code: 0 (rotational) or 1 "
        "(prismatic). Joint j turns about, or slides along, the z axis of frame j.",
    )
    name: Name | None = Field(None, description="Name of frame j (default: 'j').")
    limits: LimitsSpec | None = Field(None, description="Joint limits: kept and reported; "
                                      "inverse kinematics and simulation stay within them, "
                                      "the forward kinematics and Jacobians take any q.")


class DHRowSpec(Model):
    """One DH row (metres, radians). The joint variable adds to `theta` (revolute) or `d`
    (prismatic)."""

    a: FiniteFloat
    alpha: FiniteFloat
    d: FiniteFloat
    theta: FiniteFloat
    joint: Annotated[Literal["revolute", "prismatic"] | CourseCode,
                     one_error("joint_type", _JOINT_MESSAGE)] = Field(
        "revolute", description="Joint type by name, or by the course's code 0 or 1.")


MAX_DH_TEXT = 64 * 1024
"""Longest DH table given as text (characters)."""


class DHTable(Model):
    """A Denavit-Hartenberg table."""

    convention: Literal["standard", "modified"] = Field(
        "standard", description="standard: Rz(θ) Tz(d) Tx(a) Rx(α); modified (Craig): "
        "Rx(α) Tx(a) Rz(θ) Tz(d), a and α of the previous axis.")
    # Not nullable: given (and then a value) or left out, as a chain's `chain` and `robot`.
    rows: Annotated[list[DHRowSpec], Field(min_length=1), Limit("max_links")] = Field(
        None, description="One row per joint, base first (or `text`).")  # type: ignore[arg-type]
    text: Annotated[str, Field(min_length=1, max_length=MAX_DH_TEXT)] = Field(  # type: ignore[assignment]
        None, description="Instead of `rows`: the rows as the web page takes them, one row a "
        "line, \"a alpha d theta joint\" (numbers separated by spaces or commas, the joint "
        "r, p, 0 or 1; # starts a comment).")

    @model_validator(mode="after")
    def _rows_or_text(self, info: ValidationInfo) -> DHTable:
        if self.rows is not None and self.text is not None:
            raise ValueError("a DH table has 'rows' or 'text', not both")
        if self.text is None:
            if self.rows is None:  # as when 'rows' was the only way
                raise _field_errors(DHTable, [("rows", "missing", "Field required (or the "
                                               "rows as 'text')", None)])
            return self
        try:
            rows = parse_dh_text(self.text)
        except KinematicsError as exc:
            raise _field_errors(DHTable, [("text", exc.code, str(exc), self.text)]) from None
        most = MAX_LINKS.bound(settings_of(info))
        if not rows:
            raise _field_errors(DHTable, [("text", "dh_format", "a DH table has at least one "
                                           "row; this text holds none", self.text)])
        if len(rows) > most:  # as a list of rows too long is refused
            raise _field_errors(DHTable, [("text", "too_many_links", f"a DH table may have at "
                                           f"most {most} rows, got {len(rows)} (setting "
                                           "KINEMATICS_MAX_LINKS)", self.text)])
        self.rows = [DHRowSpec.model_validate(row) for row in rows]  # valid as parsed
        return self

    @property
    def row_specs(self) -> list[DHRowSpec]:
        """The rows (given as text, they were parsed when the table was validated)."""
        assert self.rows is not None
        return self.rows


class PoseSpec(Model):
    """A pose by its parts: position (m, base axes) and either a unit quaternion
    (w, x, y, z) or yaw-pitch-roll angles Rz(ψ) Ry(θ) Rx(φ) (rad); neither: the base's axes."""

    position: Vector3
    quaternion: Annotated[list[FiniteFloat], Field(min_length=4, max_length=4)] | None = None
    ypr: Vector3 | None = None


GOAL_ROTATION_CHANGE = (
    "How far each goal's rotation block was moved to the nearest rotation before use: the "
    "Frobenius norm of the change, dimensionless (as the entries are). 0 for a rotation (to "
    "1e-6) and for {position, quaternion | ypr}; a rotation printed at 4 decimals moves by at "
    f"most 1.5e-4; a 4x4 goal beyond {PRINTED_ROTATION_TOLERANCE:g} is refused.")
Goal = Annotated[Matrix4 | PoseSpec, Field(description="A pose: a 4x4 transform (base frame), "
                                           "or {position, quaternion | ypr}.")]
GoalPose = Annotated[Matrix4 | PoseSpec, Field(
    description="A goal pose: a 4x4 transform (base frame; a rotation block copied from a "
    "printout is taken as its nearest rotation, within "
    f"{PRINTED_ROTATION_TOLERANCE:g} in the Frobenius norm), or {{position, quaternion | "
    "ypr}}.")]


RobotBasePose = Annotated[Goal | None, Field(
    description="With `robot`: the pose of the robot's base in the world (a 4x4, or "
    "{position, quaternion | ypr}); every base-frame answer is then in world axes. An inline "
    "chain takes it as `chain.base_pose`.")]


def _one_source(request: ChainRequest | ChainQuery | _GoalRequest | TrajectoryRequest
                ) -> None:
    """A request names a built-in ``robot`` or an inline ``chain``, never both, and places a
    robot by its own ``base_pose`` (an inline chain by the chain's)."""
    if (request.chain is None) == (request.robot is None):
        raise ValueError("give exactly one of 'chain' or 'robot'")
    if request.chain is not None and request.base_pose is not None:
        raise ValueError("'base_pose' beside 'robot' places a built-in robot; an inline "
                         "chain takes it inside: chain.base_pose")


_FORM_FIELDS = {"links": {"base_name"}, "iTj_0": {"jointType", "base_name"}, "dh": {"tool"},
                "urdf": {"base", "tip"}, "mjcf": {"base", "tip"}}
_OWN_FIELDS = {form: {form, "name", "base_pose", *fields} for form, fields in _FORM_FIELDS.items()}
"""The fields a chain of each form may set."""
_FORMS = "'links', 'iTj_0', 'dh', 'urdf' or 'mjcf'"
_FORMS_STATED = (
    "a chain is one of: 'links' (course form: [{transform, joint, name, limits}]), 'iTj_0' "
    "with 'jointType' (the course template's BuildTree form), 'dh' (a DH table, with "
    "'tool'), 'urdf' or 'mjcf' (with 'base', 'tip'); any of them with 'name' and "
    "'base_pose', 'links' and 'iTj_0' with 'base_name'")
"""The forms a chain may take and their fields, for the error that meets an unknown one."""


def _field_errors(model: type[BaseModel], errors: list[tuple[str, str, str, Any]]
                  ) -> ValidationError:
    """Errors of a model's validator located at its fields: (field, type, message, input)."""
    return ValidationError.from_exception_data(model.__name__, [InitErrorDetails(
        type=PydanticCustomError(kind, message),  # no context: the message as it is
        loc=(field,), input=given) for field, kind, message, given in errors])


class ChainSpec(Model):
    """A serial chain in one of five forms: course form (`links`), the course template's
    BuildTree form (`iTj_0` with `jointType`), a DH table (`dh`), a URDF document (`urdf`) or
    an MJCF model (`mjcf`); any of them placed in the world by `base_pose`. DH frames are
    numbered as in the textbook (base '0'); URDF frames are named after its links, MJCF frames
    after its bodies (base 'world')."""

    name: Annotated[str, Field(max_length=MAX_TEXT)] | None = Field(
        None, description="The robot's name.")
    links: Annotated[list[LinkSpec], Field(min_length=1), Limit("max_links")] | None = Field(
        None, description="Course form: links 1..n, base "
        "first.")
    iTj_0: LinkTransforms | None = Field(  # noqa: N815 (the course's name)
        None, description="BuildTree form, instead of `links`: iTj_0 of links 1..n (frame j "
        "in frame j-1 at q = 0), base first; frames named 0..n.")
    jointType: JointCodes | None = Field(  # noqa: N815 (the course's name)
        None, description="With `iTj_0`: the type of each joint, one per matrix: 0 revolute, "
        "1 prismatic, 2 fixed.")
    base_name: Name = Field("b", description="Course and BuildTree forms: name of frame 0.")
    dh: DHTable | None = Field(None, description="A DH table instead of `links`.")
    tool: Matrix4 | None = Field(None, description="With `dh`: a fixed tool transform, frame 't'.")
    urdf: Annotated[str, Field(min_length=1, max_length=MAX_URDF_BYTES)] | None = Field(
        None, description="A URDF document instead of `links` (no DTD).")
    mjcf: Annotated[str, Field(min_length=1, max_length=MAX_MJCF_BYTES)] | None = Field(
        None, description="An MJCF model (MuJoCo's XML) instead of `links` (no <include>, no "
        "DTD; hinge and slide joints, one per body).")
    base: Name | None = Field(None, description="With `urdf`: base link (default: the root); "
                              "with `mjcf`: base body (default: the world).")
    tip: Name | None = Field(None, description="With `urdf`: tip link; with `mjcf`: tip body "
                             "(default: the only leaf).")
    base_pose: Goal | None = Field(
        None, description="Any form: the pose of the chain's base in the world (a 4x4, or "
        "{position, quaternion | ypr}); every base-frame answer is then in world axes.")

    model_config = ConfigDict(json_schema_extra={"examples": [
        ASSIGNMENT_CHAIN,
        ASSIGNMENT_BUILD_TREE,
        {"name": "planar 2R", "dh": {"convention": "standard", "rows": [
            {"a": 0.7, "alpha": 0, "d": 0, "theta": 0},
            {"a": 0.4, "alpha": 0, "d": 0, "theta": 0}]}},
        {"name": "planar 2R, its rows as text", "dh": {"text": "# a alpha d theta joint\n"
                                                       "0.7 0 0 0 r\n0.4 0 0 0 r"}},
        {"urdf": '<robot name="one"><link name="base"/><link name="arm"/><joint name="j" '
                 'type="continuous"><parent link="base"/><child link="arm"/><origin '
                 'xyz="0 0 0.1"/><axis xyz="0 1 0"/></joint></robot>'},
    ]})

    @model_validator(mode="wrap")
    @classmethod
    def _one_form(cls, value: Any, handler: ModelWrapValidatorHandler[ChainSpec]) -> ChainSpec:
        if isinstance(value, ChainSpec):  # checked when it was validated (a kept chain's)
            return value
        if isinstance(value, dict) and not value.keys() <= cls.model_fields.keys():
            raise _field_errors(cls, [(key, "extra_forbidden", "unknown chain field "
                                       f"{shown(key)}; {_FORMS_STATED}", value[key])
                                      for key in value if key not in cls.model_fields])
        spec = handler(value)
        given = [form for form in _FORM_FIELDS if getattr(spec, form) is not None]
        if len(given) != 1:
            raise ValueError(f"a chain has exactly one of {_FORMS}"
                             + (f", got {' and '.join(given)}" if given else ""))
        if given == ["iTj_0"] and spec.jointType is None:
            raise ValueError("'iTj_0' goes with 'jointType': the type of each joint, 0 "
                             "(revolute), 1 (prismatic) or 2 (fixed)")
        if spec.iTj_0 is not None and spec.jointType is not None \
                and len(spec.jointType) != len(spec.iTj_0):
            raise _field_errors(cls, [("jointType", "joint_type", f"jointType has "
                                       f"{len(spec.jointType)} codes for {len(spec.iTj_0)} "
                                       "matrices in iTj_0: give one per matrix",
                                       spec.jointType)])
        if spec.model_fields_set <= _OWN_FIELDS[given[0]]:
            return spec  # nothing of another form
        for form, fields in _FORM_FIELDS.items():
            stray = [] if form == given[0] else sorted(
                f for f in (fields - _FORM_FIELDS[given[0]]) & spec.model_fields_set
                if getattr(spec, f) is not None and getattr(spec, f) != "b")
            if stray:
                owners = " or ".join(f"'{f}'" for f, own in _FORM_FIELDS.items()
                                     if stray[0] in own)
                raise ValueError(f"{', '.join(stray)} only go with {owners}")
        return spec


class ChainRequest(Model):
    """A chain (inline, or a built-in robot by name) and q."""

    # Not nullable: a field is given (and then holds a value) or left out.
    chain: ChainSpec = Field(  # type: ignore[assignment]
        None, description="The chain, in course form ({links}), in the course template's "
        "names ({iTj_0, jointType}), as a DH table ({dh}), URDF ({urdf}) or MJCF ({mjcf}); "
        "give this or `robot`.")
    robot: Name = Field(  # type: ignore[assignment]
        None, description="Name of a built-in robot (see GET /v1/robots).")
    base_pose: RobotBasePose = None
    q: Q = Field(  # type: ignore[assignment]
        None,
        description="One configuration or a list of them. Required with `chain`; optional with "
        "`robot` (its default q).",
    )
    degrees: bool = Field(False, description="q (and qdot) of revolute joints in degrees "
                          "(and degrees per second); answers stay in radians.")

    @model_validator(mode="after")
    def _chain_or_robot(self) -> ChainRequest:
        _one_source(self)
        if self.chain is not None and self.q is None:
            raise ValueError("'q' is required with an inline 'chain'")
        return self


class JacobianOptions(Model):
    """Which Jacobian, and how it is laid out."""

    frame: FrameRef | None = Field(
        None, description="Frame whose origin velocity the Jacobian gives (default: last frame)."
    )
    rows: RowsName = Field(
        "angular_first",
        description="angular_first: wx wy wz vx vy vz (course); linear_first: vx vy vz wx wy wz.",
    )
    reference: ReferenceName = Field(
        "base",
        description="base: projected on the base axes; frame: on the chosen frame's own axes.",
    )


class ChainQuery(Model):
    """A chain to describe: inline, in any accepted form, or built-in."""

    chain: ChainSpec = Field(None, description="The chain; give this or `robot`.")  # type: ignore[assignment]
    robot: Name = Field(None, description="A built-in robot.")  # type: ignore[assignment]
    base_pose: RobotBasePose = None

    @model_validator(mode="after")
    def _one_chain(self) -> ChainQuery:
        _one_source(self)
        return self

    model_config = ConfigDict(json_schema_extra={"examples": [
        {"robot": "assignment2"},
        {"chain": {"dh": {"convention": "standard", "rows": [
            {"a": 0.0, "alpha": 1.5708, "d": 0.3, "theta": 0.0, "joint": "revolute"},
            {"a": 0.4, "alpha": 0.0, "d": 0.0, "theta": 0.0, "joint": "revolute"}]}}},
    ]})


class WorkspaceRequest(ChainQuery):
    """A workspace and manipulability map of `frame`: q sampled uniformly within the joint
    limits (the chain's, else ±π rad and ±1 m), reduced into voxels."""

    frame: FrameRef | None = Field(None, description="The frame mapped (default: the last).")
    samples: Annotated[int, Field(ge=1), Limit("max_workspace_samples", "value")] = Field(
        100_000, description="Configurations sampled (at most the server's "
        "KINEMATICS_MAX_WORKSPACE_SAMPLES).")
    voxel: Annotated[float, Field(gt=0, le=10, allow_inf_nan=False)] = Field(
        0.05, description="The voxel's side, metres.")
    seed: Annotated[int, Field(ge=0, le=2**63 - 1)] = Field(
        0, description="Sample i depends only on (seed, i).")

    model_config = ConfigDict(json_schema_extra={"examples": [
        {"robot": "panda", "samples": 100000, "voxel": 0.05}]})


class GeometryRequest(ChainRequest):
    """Direct geometry: link transforms iTj(q) and base transforms bTk(q)."""

    include: Annotated[list[Literal["link_transforms", "base_transforms"]],
                       AfterValidator(_unique)] = Field(
        ["link_transforms", "base_transforms"], max_length=2, description="What to return.",
        json_schema_extra={"uniqueItems": True})
    frames: Annotated[list[FrameRef], Field(min_length=1), Limit("max_links", extra=1),
                      AfterValidator(_unique)] | None = Field(
        None, json_schema_extra={"uniqueItems": True},
        description="Frames whose base transforms to return (default: every frame), each once.",
    )
    jacobian: JacobianOptions | None = Field(
        None, description="Also return this Jacobian, computed in the same pass."
    )

    model_config = ConfigDict(json_schema_extra=documented(
        {"robot": "assignment2"},
        {"chain": ASSIGNMENT_CHAIN, "q": ASSIGNMENT_Q, "jacobian": {"frame": "e"}},
        {"robot": "assignment2", "q": [ASSIGNMENT_Q, [0.0] * 7], "include": [],
         "frames": ["e"], "jacobian": {}},
    ))


class TransformRequest(ChainRequest):
    """Frame-to-frame transform aTc: frame c (`frame`) with respect to frame a (`wrt`)."""

    frame: FrameRef | None = Field(
        None, description="Frame c, the frame whose pose is returned (default: the last frame).")
    wrt: FrameRef | None = Field(
        None, description="Frame a, in which the pose is expressed (default: the base frame).")

    model_config = ConfigDict(json_schema_extra=documented(
        {"chain": ASSIGNMENT_CHAIN, "q": ASSIGNMENT_Q, "frame": "3", "wrt": "5"},
        {"robot": "assignment2", "frame": "e", "wrt": "b"},
        {"chain": ASSIGNMENT_BUILD_TREE, "q": ASSIGNMENT_Q},
    ))


Point = Annotated[list[FiniteFloat], Field(
    min_length=3, max_length=3, description="A point fixed to the frame: its offset from the "
    "frame's origin on the frame's own axes, metres.")]
Representation = Literal["geometric", "zyx", "rpy", "quaternion"]


class JacobianRequest(ChainRequest, JacobianOptions):
    """Geometric Jacobian of a frame (or of a point fixed to it), or an analytic Jacobian;
    with `qdot`, also its time derivative and the drift term."""

    include_pose: bool = Field(False, description="Also return bTk of the Jacobian's frame.")
    point: Point | None = Field(None, description="The Jacobian of this point fixed to the "
                                "frame (default: its origin).")
    representation: Representation = Field(
        "geometric", description="geometric: angular velocity rows; zyx: yaw, pitch, roll "
        "rates (R = Rz Ry Rx); rpy: URDF's roll, pitch, yaw rates (the same angles); "
        "quaternion: rates of (w, x, y, z). Analytic ones are angle rates first, then vx vy "
        "vz, on the base axes.")
    qdot: Q | None = Field(None, description="Joint velocities (rad/s, m/s), shaped like q: "
                           "the answer then holds J-dot and the drift J-dot qdot.")

    model_config = ConfigDict(json_schema_extra=documented(
        {"chain": ASSIGNMENT_CHAIN, "q": ASSIGNMENT_Q, "frame": "e"},
        {"robot": "assignment2", "rows": "linear_first", "reference": "frame",
         "include_pose": True},
        {"robot": "assignment2", "point": [0.2, 0.0, 0.0], "representation": "zyx"},
        {"robot": "assignment2", "qdot": [0.1, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0]},
    ))


class VelocityRequest(ChainRequest, JacobianOptions):
    """The twist of a frame's origin (or of a point fixed to it) for joint velocities."""

    qdot: Q = Field(description="Joint velocities (rad/s, m/s), shaped like q.")
    point: Point | None = Field(None, description="The velocity of this point fixed to the "
                                "frame (default: its origin).")

    model_config = ConfigDict(json_schema_extra=documented(
        {"robot": "assignment2", "qdot": [0.1, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0]},
        {"chain": ASSIGNMENT_CHAIN, "q": ASSIGNMENT_Q, "qdot": [0.1] * 7, "frame": "e",
         "point": [0.2, 0.0, 0.0], "reference": "frame"},
    ))


TwistRow = Literal["wx", "wy", "wz", "vx", "vy", "vz"]


class ToolSpec(Model):
    """A tool frame rigidly attached to the last frame (the course's eTt), named 't'."""

    ypr: Vector3 = Field([0.0, 0.0, 0.0], description="Yaw, pitch, roll (rad): Rz Ry Rx.")
    origin: Vector3 = Field([0.0, 0.0, 0.0], description="Origin in the last frame (m).")


class _GoalRequest(Model):
    """The chain (inline or built-in, with an optional tool) and the goal(s)."""

    chain: ChainSpec = Field(None, description="The chain; give this or `robot`.")  # type: ignore[assignment]
    robot: Name = Field(None, description="A built-in robot.")  # type: ignore[assignment]
    base_pose: RobotBasePose = None
    tool: ToolSpec | None = Field(None, description="Attach a tool frame 't' (the default "
                                  "frame then).")
    frame: FrameRef | None = Field(None, description="Frame to place (default: the last, or "
                                   "the tool).")
    goal: GoalPose = Field(None, description="One goal pose.")  # type: ignore[assignment]
    goals: Annotated[list[GoalPose], Field(min_length=1), Limit("max_configurations")] = \
        Field(None, description="A batch of goal poses.")  # type: ignore[arg-type]
    limits: Annotated[list[Configuration], Field(min_length=2, max_length=2)] | None = Field(
        None, description="[lower, upper] joint positions (default: the chain's limits).")
    degrees: bool = Field(False, description="q of revolute joints in degrees.")

    @model_validator(mode="after")
    def _one_chain_one_goal(self) -> _GoalRequest:
        _one_source(self)
        if (self.goal is None) == (self.goals is None):
            raise ValueError("give exactly one of 'goal' or 'goals'")
        return self


MAX_RESTARTS, MAX_SOLUTIONS = 200, 16
"""IK's bounds: restarts per goal, and distinct solutions of one goal."""


class IKRequest(_GoalRequest):
    """Inverse kinematics: q that puts `frame` at the goal(s), by Levenberg-Marquardt."""

    q0: Q | None = Field(None, description="Start (default: 0 within the limits), one, or one "
                         "per goal.")
    mask: Annotated[list[Annotated[float, Field(ge=0, allow_inf_nan=False)]],
                    Field(min_length=6, max_length=6)] | None = Field(
        None, description="Weights of wx wy wz vx vy vz (e.g. [0,0,0,1,1,1]: position only).")
    position_tolerance: Annotated[float, Field(gt=0, le=1)] = 1e-6
    angle_tolerance: Annotated[float, Field(gt=0, le=1)] = 1e-5
    max_iterations: Annotated[int, Field(ge=1, le=500)] = Field(
        IK_ITERATIONS, description="Iterations per attempt (an attempt also ends after 8 "
        "without progress).")
    restarts: Annotated[int, Field(ge=0, le=MAX_RESTARTS)] = Field(
        IK_RESTARTS, description="Random restarts within the limits, seeded by `seed`, after "
        "the first attempt (from q0).")
    seed: Annotated[int, Field(ge=0, le=2**32 - 1)] = 0
    solutions: Annotated[int, Field(ge=1, le=MAX_SOLUTIONS)] = Field(
        1, description=f"Up to this many distinct solutions (one goal only; at most "
        f"{MAX_SOLUTIONS}), each verified, the nearest to q0 first.")

    model_config = ConfigDict(json_schema_extra={"examples": [
        {"robot": "panda", "goal": {"position": [0.4, 0.1, 0.5], "quaternion": [0, 1, 0, 0]}},
        {"robot": "assignment2", "tool": {"ypr": [0, 0, 0.3141592654], "origin": [0.2, 0, 0]},
         "goal": {"position": [0.5, 0.3, 0.4]}, "mask": [0, 0, 0, 1, 1, 1]},
    ]})


class SimulateRequest(_GoalRequest):
    """Cartesian control of `frame` towards the goal, integrated with Euler steps."""

    q0: Q = Field(None, description="Start: one configuration, or one per goal (default with "  # type: ignore[assignment]
                  "a robot: its q).")
    dt: Annotated[float, Field(ge=1e-6, le=1)] = Field(
        0.01, description="Euler step (s), 1 µs to 1 s.")
    duration: Annotated[float, Field(gt=0, le=3600)] = 10.0
    k_a: Annotated[float, Field(ge=0, le=1e3)] = 1.0
    k_l: Annotated[float, Field(ge=0, le=1e3)] = 1.0
    damping: Annotated[float, Field(ge=0, le=10)] = 0.0
    tolerance: Annotated[list[Annotated[float, Field(gt=0)]], Field(
        min_length=2, max_length=2)] = Field([1e-4, 1e-3], description="[m, rad] to stop at.")
    velocity_limits: Configuration | None = Field(
        None, description="|q̇| bounds per joint: rad/s (deg/s with `degrees`) for revolute "
        "joints, m/s for prismatic ones; default: the chain's own, if it has any.")
    max_linear: Annotated[float, Field(gt=0)] | None = None
    max_angular: Annotated[float, Field(gt=0)] | None = None

    model_config = ConfigDict(json_schema_extra={"examples": [
        {"robot": "assignment2", "tool": {"ypr": [0, 0, 0.3141592654], "origin": [0.2, 0, 0]},
         "goal": {"position": [-0.6, -0.7, 0.6], "ypr": [0, 0, 0]}, "k_a": 2, "k_l": 2},
    ]})


MAX_VIA_POINTS, MAX_DURATION, MAX_RATE = 1000, 3600.0, 10_000.0
"""A trajectory's bounds: via points, seconds and samples per second; its samples in all
are at most the server's KINEMATICS_MAX_CONFIGURATIONS."""
Seconds = Annotated[float, Field(gt=0, le=MAX_DURATION, allow_inf_nan=False)]
Rates = Annotated[list[Annotated[float, Field(gt=0, allow_inf_nan=False)]], MAX_DOF]
Space = Literal["joint", "cartesian"]


class TrajectoryRequest(Model):
    """A trajectory sampled in time: in joint space from `q0` to `q1` (a quintic or a
    trapezoidal velocity profile) or through `via` points (straight segments with quintic
    blends), over `duration` or within velocity and acceleration limits; or a straight
    Cartesian line from `start` to `end` in `duration`, followed by inverse kinematics on one
    branch. Seconds, radians and metres."""

    chain: ChainSpec = Field(None, description="The chain; give this or `robot`.")  # type: ignore[assignment]
    robot: Name = Field(None, description="A built-in robot.")  # type: ignore[assignment]
    base_pose: RobotBasePose = None
    space: Space = Field("joint", description="joint: q0 to q1 or via points; cartesian: a "
                         "straight line from `start` to `end`.")
    law: Literal["quintic", "trapezoidal"] = Field(
        "quintic", description="The time law: a quintic polynomial or a trapezoidal velocity "
        "profile (blends of a third of the duration, or time-optimal within the limits); "
        "cartesian: of the path parameter.")
    q0: Configuration | None = Field(None, description="joint: the start (default with a "
                                     "robot: its q); cartesian: where the first IK starts, "
                                     "choosing the branch.")
    q1: Configuration | None = Field(None, description="joint: the end.")
    qd0: Configuration | None = Field(None, description="quintic: velocity at the start.")
    qd1: Configuration | None = Field(None, description="quintic: velocity at the end.")
    qdd0: Configuration | None = Field(None, description="quintic: acceleration at the start.")
    qdd1: Configuration | None = Field(None, description="quintic: acceleration at the end.")
    via: Annotated[list[Configuration], Field(min_length=2, max_length=MAX_VIA_POINTS)] | None \
        = Field(None, description=f"joint: the start, the via points and the goal (2 to "
                f"{MAX_VIA_POINTS}), instead of q0 and q1.")
    durations: Annotated[list[Seconds], Field(min_length=1,
                                              max_length=MAX_VIA_POINTS - 1)] | None = Field(
        None, description="via: seconds of each segment (default: `duration` in equal parts, "
        "else as the velocity limits allow).")
    blend: Seconds | None = Field(None, description="via: seconds of each blend (default: as "
                                  "the acceleration limits allow).")
    start: Goal | None = Field(None, description="cartesian: the first pose.")
    end: Goal | None = Field(None, description="cartesian: the last pose.")
    tool: ToolSpec | None = Field(None, description="cartesian: attach a tool frame 't'.")
    frame: FrameRef | None = Field(None, description="cartesian: the frame on the line "
                                   "(default: the last, or the tool).")
    jump_threshold: Annotated[float, Field(gt=0, le=10)] = Field(
        JUMP_THRESHOLD, description="cartesian: the largest change of any joint between "
        "samples (rad or m); beyond it the path stops (a jump or a singularity).")
    duration: Seconds | None = Field(None, description="Seconds; without it a joint "
                                     "trajectory is timed by the limits (a line needs it).")
    velocity_limits: Rates | None = Field(
        None, description="Per joint, rad/s (deg/s with `degrees`) or m/s: time the "
        "trajectory within them (default: the chain's own) and check it against them.")
    acceleration_limits: Rates | None = Field(
        None, description="Per joint, rad/s² (deg/s² with `degrees`) or m/s²: time the "
        "trajectory within them (needed without `duration`; chains carry none) and check it.")
    limits: Annotated[list[Configuration], Field(min_length=2, max_length=2)] | None = Field(
        None, description="[lower, upper] joint positions (default: the chain's): checked; "
        "cartesian: the IK stays within them.")
    samples: Annotated[int, Field(ge=2), Limit("max_configurations", "value")] | None = Field(
        None, description="Samples in all, equally spaced (default 100).")
    rate: Annotated[float, Field(gt=0, le=MAX_RATE)] | None = Field(
        None, description="Samples per second instead (Hz), the end itself last.")
    degrees: bool = Field(False, description="Joint values of revolute joints in degrees "
                          "(rates in deg/s, deg/s²); answers stay in radians.")

    model_config = ConfigDict(json_schema_extra={"examples": [
        {"robot": "panda", "q1": [0.5, -0.3, 0.2, -2.0, 0.1, 1.8, 0.5], "duration": 2.0,
         "samples": 50},
        {"robot": "panda", "law": "trapezoidal", "q1": [0.5, -0.3, 0.2, -2.0, 0.1, 1.8, 0.5],
         "acceleration_limits": [5.0] * 7, "rate": 100},
        {"robot": "puma560", "via": [[0, 0.8, -2.4, 0, 0.8, 0], [0.5, 0.6, -2.0, 0.2, 0.6, 0],
                                     [1.0, 0.8, -2.4, 0, 0.8, 0]],
         "durations": [1.0, 1.0], "blend": 0.3, "samples": 60},
        {"robot": "panda", "space": "cartesian",
         "start": {"position": [0.307, 0.0, 0.59], "quaternion": [0, 1, 0, 0]},
         "end": {"position": [0.4, 0.2, 0.4], "quaternion": [0, 1, 0, 0]}, "duration": 2.0,
         "samples": 200},
    ]})

    @model_validator(mode="after")
    def _chain_or_robot(self) -> TrajectoryRequest:
        _one_source(self)
        return self


class AnalysisRequest(ChainRequest):
    """How well the arm moves at q: the Jacobian's singular values, rank, manipulability."""

    frame: FrameRef | None = Field(None, description="Frame analysed (default: the last).")
    point: Point | None = Field(None, description="Analyse this point fixed to the frame.")
    rows: Annotated[list[TwistRow], Field(min_length=1, max_length=6),
                    AfterValidator(_unique)] | None = Field(
        None, json_schema_extra={"uniqueItems": True},
        description="Task-space rows analysed (default all six; e.g. [\"vx\", \"vy\"] "
        "for a planar arm's position).")

    model_config = ConfigDict(json_schema_extra=documented(
        {"robot": "assignment2"},
        {"robot": "assignment2", "q": [0.0] * 7},
        {"chain": ASSIGNMENT_CHAIN, "q": ASSIGNMENT_Q, "rows": ["vx", "vy", "vz"]},
    ))


MAX_ANSWERS = 64
"""Most answers one check request holds."""
MAX_PASTED = 64 * 1024
"""Longest pasted MATLAB text of one answer (characters)."""
AnswerKindName = Literal["transform", "link_transform", "jacobian"]


class AnswerSpec(Model):
    """One of a student's answers: a matrix (JSON rows), or MATLAB/Octave console text pasted
    as it printed (``bTe =`` and rows, ``ans =``, ``Columns 1 through 4`` blocks, a
    ``1.0e+03 *`` scale, format short, long or long g)."""

    name: Annotated[str, Field(min_length=1, max_length=MAX_TEXT)] = Field(
        description="The answer's name as the student writes it, e.g. bTe, 5T3, J.")
    kind: AnswerKindName = Field(description="transform: aTc (frame, wrt); link_transform: "
                                 "iTj of one link (link, at); jacobian: of frame, base axes, "
                                 "angular rows first.")
    value: Annotated[list[Annotated[list[FiniteFloat], MAX_DOF]],
                     Field(min_length=1, max_length=6)] \
        | Annotated[str, Field(min_length=1, max_length=MAX_PASTED)] = Field(
        description="The matrix: rows of numbers, or MATLAB/Octave text.")
    frame: FrameRef | None = Field(None, description="transform: frame c (default: the last "
                                   "frame); jacobian: its frame (default: the last).")
    wrt: FrameRef | None = Field(None, description="transform: frame a (default: the base).")
    link: Annotated[int, Field(ge=1), MAX_LINKS] | None = Field(
        None, description="link_transform: the link j of iTj (1 to n).")
    at: Literal["zero", "q"] = Field("q", description="link_transform: iTj_0 (zero) or "
                                     "iTj(q) (q).")

    @model_validator(mode="after")
    def _fields_of_kind(self) -> AnswerSpec:
        if self.kind == "link_transform":
            if self.link is None:
                raise ValueError("a link_transform names its 'link'")
            if self.frame is not None or self.wrt is not None:
                raise ValueError("a link_transform takes 'link' and 'at', not 'frame' or 'wrt'")
        elif self.link is not None or "at" in self.model_fields_set:
            raise ValueError(f"'link' and 'at' go with a link_transform, not a {self.kind}")
        if self.kind == "jacobian" and self.wrt is not None:
            raise ValueError("a jacobian is on the base axes: it takes no 'wrt'")
        return self


class CheckRequest(ChainRequest):
    """A student's answers at one configuration, to check against the model."""

    answers: list[AnswerSpec] = Field(min_length=1, max_length=MAX_ANSWERS)

    model_config = ConfigDict(json_schema_extra=documented(
        {"robot": "assignment2", "answers": [
            {"name": "bTe", "kind": "transform", "frame": "e",
             "value": "bTe =\n\n   -0.5000   -0.5000   -0.7071   -0.7039\n"
                      "    0.5000    0.5000   -0.7071   -0.7039\n"
                      "    0.7071   -0.7071         0    0.5155\n"
                      "         0         0         0    1.0000\n"},
            {"name": "5T3", "kind": "transform", "frame": "3", "wrt": "5",
             "value": [[0, -1, 0, 0.2298], [0.7071, 0, 0.7071, 0],
                       [-0.7071, 0, 0.7071, -0.3248], [0, 0, 0, 1]]},
            {"name": "1T2", "kind": "link_transform", "link": 2, "at": "zero",
             "value": [[0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, 0.11], [0, 0, 0, 1]]}]},
    ))


# --- responses -----------------------------------------------------------------------


class JacobianResult(BaseModel):
    """A 6 x dof Jacobian with its labels (batched: N x 6 x dof)."""

    frame: str = Field(description="Frame whose origin velocity this is.")
    reference: ReferenceName
    rows: list[str] = Field(description="Row labels: w angular (rad/s), v linear (m/s).")
    columns: list[str] = Field(description="Column labels: the moving joints, in q order.")
    matrix: Matrix | list[Matrix]
    representation: Representation = "geometric"
    point: list[float] | None = Field(None, description="The point, on the frame's axes (m).")
    pose: list[Matrix] | Matrix | None = Field(
        None, description="bTk of `frame` (with include_pose)."
    )
    derivative: Matrix | list[Matrix] | None = Field(
        None, description="J-dot along qdot (with qdot), same rows and columns.")
    drift: list[float] | list[list[float]] | None = Field(
        None, description="J-dot qdot (with qdot), on the rows.")

    model_config = ConfigDict(json_schema_extra={"examples": [JACOBIAN_RESULT_EXAMPLE]})


class ChainInfo(BaseModel):
    """Names that label the results."""

    robot: str | None = Field(description="Name of the chain or robot.")
    batch: bool = Field(description="True when q was a list of configurations.")
    configurations: int = Field(description="Number of configurations answered.")
    frames: list[str] = Field(description="Names of frames 0..n (0 is the base).")
    joints: list[str] = Field(description="Names of the moving joints, in q order.")
    joint_types: list[Literal["revolute", "prismatic"]] | None = Field(
        None, description="Type of each moving joint, in q order: which entries of q are "
        "radians (revolute) and which metres (prismatic).")
    limits: dict[str, LimitsSpec] | None = Field(
        None, description="Limits of the joints that have them (from URDF or the chain), by "
        "joint name; IK and simulation stay within them.")


class ChainDescription(ChainInfo):
    """A chain in course form with its labels and a default q."""

    chain: ChainSpec = Field(description="The chain in course form: links with iTj_0, joint "
                             "type, name and limits.")
    q: list[float] = Field(description="The robot's default q; zeros for an inline chain.")


class GeometryResponse(ChainInfo):
    """Link and base transforms, with their frame names."""

    link_transforms: list[Matrix] | list[list[Matrix]] | None = Field(
        None, description="iTj(q) for links 1..n: frames[j] relative to frames[j-1]."
    )
    base_frames: list[str] | None = Field(None, description="Frames of base_transforms.")
    base_transforms: list[Matrix] | list[list[Matrix]] | None = Field(
        None, description="bTk(q) for each of base_frames."
    )
    jacobian: JacobianResult | None = None

    model_config = ConfigDict(json_schema_extra={"examples": [GEOMETRY_EXAMPLE]})


class TransformResponse(ChainInfo):
    """aTc: pose of `frame` expressed in `wrt`."""

    frame: str
    wrt: str
    transform: Matrix | list[Matrix]

    model_config = ConfigDict(json_schema_extra={"examples": [TRANSFORM_EXAMPLE]})


class JacobianResponse(ChainInfo):
    """The Jacobian and its labels."""

    jacobian: JacobianResult


class VelocityResponse(ChainInfo):
    """A twist and its labels."""

    frame: str
    point: list[float] | None = Field(None, description="The point, on the frame's axes (m).")
    reference: ReferenceName
    rows: list[str] = Field(description="w: angular velocity (rad/s), v: linear (m/s).")
    twist: list[float] | list[list[float]]


class Manipulability(BaseModel):
    """Yoshikawa's √det(J Jᵀ): of the rows analysed, of vx vy vz, of wx wy wz."""

    all: float
    trans: float
    rot: float


class AnalysisResult(BaseModel):
    """The Jacobian at one configuration, analysed."""

    rows: list[str]
    singular_values: list[float] = Field(description="Decreasing.")
    tolerance: float = Field(description="Singular values above it count for the rank: "
                             "1e-9 x max(largest singular value, the chain's reach in m).")
    rank: int
    singular: bool = Field(description="The rank is below min(rows, joints).")
    condition_number: float | None = Field(description="Largest over smallest singular value; "
                                           "null when singular.")
    manipulability: Manipulability
    lost_directions: list[list[float]] = Field(
        description="Unit task-space directions (on `rows`) no joint velocity produces.")
    coincident: list[list[str]] = Field(description="Joints whose columns are equal.")
    parallel: list[list[str]] = Field(description="Revolute joints with parallel axes.")


class _MotionInfo(BaseModel):
    robot: str | None
    batch: bool = Field(description="True when `goals` (a list) was given.")
    configurations: int = Field(description="Number of goals answered.")
    frames: list[str]
    joints: list[str]
    frame: str = Field(description="The frame placed.")
    goal_rotation_change: float | list[float] = Field(description=GOAL_ROTATION_CHANGE)


class IKResponse(_MotionInfo):
    """Joint values per goal and how well they meet it."""

    q: list[float] | list[list[float]] = Field(description="rad / m, in joint order: the "
                                               "solution, or the closest pose found.")
    success: bool | list[bool] = Field(description="Both tolerances met, within the limits.")
    reachable: bool | list[bool] = Field(description="False where the goal lies beyond the "
                                         "chain's reach (then `reason` says by how much).")
    reason: str | list[str | None] | None = Field(description="Why a goal is unreachable.")
    solutions: list[list[float]] | None = Field(
        None, description="With `solutions` > 1: the distinct solutions found, nearest to q0 "
        "first.")
    iterations: int | list[int]
    position_error: float | list[float] = Field(description="m, of the masked rows.")
    angle_error: float | list[float] = Field(description="rad, of the masked rows.")


class SimulateResponse(_MotionInfo):
    """The time series of a kinematic simulation (time first, then the goal, if a batch)."""

    t: list[float] = Field(description="s")
    q: list[list[float]] | list[list[list[float]]]
    qdot: list[list[float]] | list[list[list[float]]] = Field(description="Commanded, per step.")
    position: list[list[float]] | list[list[list[float]]] = Field(
        description="Of the frame's origin, m, base axes.")
    angular_error: list[float] | list[list[float]] = Field(description="|ρ|, rad.")
    linear_error: list[float] | list[list[float]] = Field(description="|e|, m.")
    converged: bool | list[bool]
    steps: int | list[int] = Field(description="Step of arrival (or the number taken).")
    clamped: list[str] | list[list[str]] = Field(description="Joints held at a limit.")


class ViolationResult(BaseModel):
    """The first sample where a joint passes its limits."""

    index: int = Field(description="The sample (0-based).")
    t: float = Field(description="Its time, s.")
    joint: str
    quantity: Literal["position", "velocity", "acceleration"]
    value: float = Field(description="rad, rad/s, rad/s² (m, m/s, m/s² for prismatic).")
    limit: float = Field(description="The limit it passed (signed: a lower or upper bound).")
    message: str


class FailureResult(BaseModel):
    """Where a Cartesian line stops: the samples before it are answered."""

    index: int = Field(description="The first sample not answered (0-based).")
    t: float = Field(description="Its time, s.")
    reason: Literal["unreachable", "limit", "singularity", "jump"]
    message: str


class TrajectoryResponse(BaseModel):
    """Samples in time (time first): q, q̇ and q̈; the first limit violation; for a Cartesian
    line, its path parameter and where it stopped."""

    robot: str | None
    frames: list[str]
    joints: list[str]
    space: Space
    law: Literal["quintic", "trapezoidal"]
    duration: float = Field(description="s, as planned (cartesian: of the whole line).")
    t: list[float] = Field(description="s")
    q: list[list[float]] = Field(description="rad or m, per sample and joint.")
    qd: list[list[float]] = Field(description="rad/s or m/s.")
    qdd: list[list[float]] = Field(description="rad/s² or m/s².")
    violation: ViolationResult | None = Field(
        description="The first sample past a position, velocity or acceleration limit (the "
        "chain's or the request's; accelerations only when given), or null.")
    frame: str | None = Field(None, description="cartesian: the frame on the line.")
    s: list[float] | None = Field(None, description="cartesian: the path parameter of every "
                                  "planned sample, 0 to 1.")
    failure: FailureResult | None = Field(None, description="cartesian: where it stopped, "
                                          "or null.")


class WorkspaceVoxels(BaseModel):
    """The voxels reached, one entry each (same order in every list)."""

    centers: list[list[float]] = Field(description="Centres, metres, base frame.")
    counts: list[int] = Field(description="Samples that fell in each voxel.")
    manipulability_max: list[float] = Field(description="Largest Yoshikawa manipulability of "
                                            "all six rows.")
    translational_max: list[float] = Field(description="Largest manipulability of vx vy vz.")
    inverse_condition_max: list[float] = Field(description="Largest σ_min / σ_max.")
    reachability: list[float] = Field(description="Share of the 64 equal-area bins of the "
                                      "frame's z axis reached.")


class WorkspaceResponse(BaseModel):
    """A voxel map: its grid and the voxels reached."""

    robot: str | None
    frames: list[str]
    frame: str
    samples: int
    seed: int
    voxel: float = Field(description="Metres.")
    origin: list[float] = Field(description="The grid's corner, metres, base frame.")
    shape: list[int] = Field(description="Voxels along x, y, z.")
    reached: int = Field(description="Voxels reached.")
    voxels: WorkspaceVoxels


class AnalysisResponse(ChainInfo):
    """The analysis of the Jacobian of `frame` at each configuration."""

    frame: str
    analysis: AnalysisResult | list[AnalysisResult]

    model_config = ConfigDict(json_schema_extra={"examples": [ANALYSIS_EXAMPLE]})


class DiagnosisResult(BaseModel):
    """The listed mistake that explains a wrong answer."""

    code: Literal["transposed_rotation", "inverse", "degrees_as_radians", "radians_as_degrees",
                  "prismatic_along_parent_axis", "q_on_wrong_side", "joint_type", "joint_sign",
                  "reversed_product",
                  "rows_swapped", "wrong_projection", "column_sign", "columns_permuted",
                  "other_frame"]
    message: str
    joint: str | None = Field(None, description="The joint it concerns, if one.")
    link: int | None = Field(None, description="The link it concerns (1 to n), if one.")
    frame: str | None = Field(None, description="The frame it concerns, if one.")


class VerdictResult(BaseModel):
    """The verdict on one answer."""

    name: str
    kind: AnswerKindName
    verdict: Literal["correct", "wrong"]
    max_difference: float = Field(description="Largest difference from the model's matrix.")
    tolerance: float = Field(description="Half a unit in the answer's last printed decimal; "
                             "1e-9 of each entry is added to it.")
    expected: list[list[float]] = Field(description="The model's matrix.")
    differing: list[list[int]] = Field(description="[row, column] (0-based) of each entry "
                                       "beyond the tolerance.")
    diagnosis: DiagnosisResult | None = Field(description="When wrong: the first listed "
                                              "mistake that explains it; null if none does.")


class CheckResponse(ChainInfo):
    """The verdict on each answer, in order."""

    answers: list[VerdictResult]


class RobotSummary(BaseModel):
    """A built-in robot."""

    name: str
    description: str
    source: str = Field(description="Where its numbers come from.")
    dof: int
    links: int


class RobotDetail(RobotSummary):
    """A built-in robot with its definition and default q."""

    chain: ChainSpec
    q: list[float]


class ErrorItem(BaseModel):
    """One problem with the request."""

    loc: list[str | int] = Field(description="Where: e.g. ['body', 'chain', 'links', 2].")
    msg: str
    type: str


class ErrorResponse(BaseModel):
    """Body of every 4xx answer."""

    detail: list[ErrorItem] | str

    model_config = ConfigDict(json_schema_extra={"examples": [ERROR_EXAMPLE]})


class ReportRequest(ChainRequest):
    """The assignment-style report of a chain at one configuration."""

    format: Literal["markdown", "latex", "pdf"] = Field(
        "markdown", description="Output format. The LaTeX compiles with pdfLaTeX (Overleaf's "
        "default), XeLaTeX and LuaLaTeX.")
    pdf_engine: PdfEngine = Field(
        DEFAULT_ENGINE, description="PDF engine: typst (built in, always there) or lualatex "
        "(the LaTeX report compiled by the server's TeX Live; 501 where it has none).")
    frame: FrameRef | None = Field(
        None, description="Frame c of the frame-to-frame transform aTc (default '3').")
    wrt: FrameRef | None = Field(None, description="Frame a of aTc (default '5').")
    title: Annotated[str, Field(max_length=MAX_TEXT)] | None = Field(
        None, description="Title (default: chain name).")
    author: Annotated[str, Field(max_length=MAX_TEXT)] | None = Field(
        None, description="Author(s) on the title page.")
    group: Annotated[str, Field(max_length=MAX_TEXT)] | None = Field(
        None, description="Group on the title page.")
    date: Annotated[str, Field(max_length=MAX_TEXT)] | None = Field(
        None, description="Date on the title page (default: none).")
    paper: Literal["a4", "letter"] = Field("a4", description="Paper size of the LaTeX and PDF "
                                           "report.")

    model_config = ConfigDict(json_schema_extra=documented(
        {"robot": "assignment2"},
        {"chain": ASSIGNMENT_CHAIN, "q": ASSIGNMENT_Q, "format": "latex", "frame": "3",
         "wrt": "5"},
    ))


class GradeDiagnosis(BaseModel):
    """A named mistake of a graded method."""

    code: str = Field(description="Stable name: a /v1/check mistake, prismatic_along_parent_axis, "
                      "hard_coded_robot, not_implemented, runtime_error, wrong_signature or "
                      "not_explained.")
    message: str


class GradedMethod(BaseModel):
    """One method of the template's classes, judged on every robot."""

    method: Literal["updateDirectGeometry", "getTransformWrtBase", "updateJacobian"]
    verdict: Literal["correct", "wrong", "error", "missing"]
    diagnoses: list[GradeDiagnosis]
    shown_on: str = Field(description="The call, robot and q that show the difference (empty "
                          "when correct or missing).")


class GradeError(BaseModel):
    """Octave's error (or why the run was stopped): its message, file and line (0: none)."""

    message: str
    file: str
    line: int


class GradeResponse(BaseModel):
    """The verdict on a submission's classes, as ``kinematics-grade --json`` prints it."""

    submission: str
    verdict: Literal["correct", "wrong", "error"]
    methods: list[GradedMethod]
    error: GradeError | None
