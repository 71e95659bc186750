"""The API's operations: each a plain function from its validated request and its resolved
chain (:class:`service.api.chains.Resolved`) to an :class:`Answer`, computing only what it
returns; and :data:`OPERATIONS`, each with its request model and its cost
(:mod:`service.api.costs`), which :mod:`service.api.pipeline` checks before the chain is built.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import BaseModel

import kinematics as K
from service.api import budget, costs
from service.api.answer import Answer
from service.api.budget import Cost
from service.api.chains import ChainSize, Resolved
from service.api.check import answer_from, verdict_json
from service.api.convert import (
    Problem,
    frame_name,
    goal_chain,
    goal_poses,
    joint_rates,
    position_limits,
    problem_of,
    velocity_limits,
)
from service.api.errors import RequestError, at
from service.api.responses import dumps
from service.api.schemas import (
    AnalysisRequest,
    ChainQuery,
    CheckRequest,
    GeometryRequest,
    IKRequest,
    JacobianRequest,
    ReportRequest,
    SimulateRequest,
    TrajectoryRequest,
    TransformRequest,
    VelocityRequest,
    WorkspaceRequest,
)
from service.api.trajectory import trajectory
from service.reports.context import ReportInput, UnprintableCharacterError, build_context, user_text
from service.reports.engines import EngineMissingError, MissingCharacterError, PdfEngine, PdfError
from service.reports.pdf import report_pdf
from service.reports.render import render

MEDIA_TYPES = {"markdown": "text/markdown; charset=utf-8", "latex": "application/x-latex",
               "pdf": "application/pdf"}


def _count(problem: Problem) -> int:
    return int(problem.q.shape[0]) if problem.batch else 1


def describe(request: ChainQuery, resolved: Resolved) -> Answer:
    """The chain in course form (from any form it was given in: course, DH or URDF), its
    frames, moving joints with their types and limits, and a default q: the robot's, else
    zeros. What a client needs before it asks for any configuration."""
    chain = resolved.chain
    q = resolved.default_q if resolved.default_q is not None else np.zeros(chain.dof)
    info = Problem(chain=chain, q=np.asarray(q, dtype=np.float64), robot=resolved.robot).info()
    return Answer(dumps({**info, "chain": K.chain_to_dict(chain), "q": q}), configurations=1)


def geometry(request: GeometryRequest, resolved: Resolved) -> Answer:
    """Link transforms `iTj(q)` and base transforms `bTk(q)` of every frame (or of `frames`),
    plus, with `jacobian`, a Jacobian computed in the same pass. Batch q gives arrays with the
    configuration axis first."""
    problem = problem_of(request, resolved)
    chain, N = problem.chain, _count(problem)
    if request.jacobian is not None:
        jacobian_frame = frame_name(chain, request.jacobian.frame, "body", "jacobian", "frame")
    if request.frames is None:
        frames = list(chain.frame_names)
    else:
        frames = [frame_name(chain, f, "body", "frames", i) for i, f in enumerate(request.frames)]
    if len(set(frames)) != len(frames):  # 'e' and the last frame's own name, say
        raise RequestError(("body", "frames"), "frames name the same frame twice",
                           "duplicate_frames")
    links, poses = "link_transforms" in request.include, "base_transforms" in request.include
    body: dict[str, Any] = problem.info()
    if links:
        body["link_transforms"] = K.link_transforms(chain, problem.q)
    if poses:
        body["base_frames"] = frames
        body["base_transforms"] = K.frame_poses(chain, problem.q, frames)
    if request.jacobian is not None:
        body["jacobian"] = _jacobian_block(problem, request.jacobian, jacobian_frame,
                                           include_pose=False)
    return Answer(dumps(body), configurations=N)


def transform(request: TransformRequest, resolved: Resolved) -> Answer:
    """`aTc = inv(bTa) · bTc`: the pose of `frame` (c) expressed in `wrt` (a). The assignment's
    `5T3` is `{"frame": "3", "wrt": "5"}`. Only the frames up to the later of the two are
    computed."""
    problem = problem_of(request, resolved)
    target = frame_name(problem.chain, request.frame, "body", "frame")
    wrt = frame_name(problem.chain, 0 if request.wrt is None else request.wrt, "body", "wrt")
    N = _count(problem)
    result = K.transform(problem.chain, problem.q, target, wrt=wrt)
    return Answer(dumps({**problem.info(), "frame": target, "wrt": wrt, "transform": result}),
                  configurations=N)


def jacobian(request: JacobianRequest, resolved: Resolved) -> Answer:
    """The 6 x dof geometric Jacobian of `frame` (default: the last frame) for the velocity of
    its origin, or of `point` fixed to it, with row and column labels; columns of joints after
    `frame` are zero. `representation` gives an analytic Jacobian instead (angle rates first,
    base axes); `qdot` adds J-dot and the drift J-dot qdot."""
    problem = problem_of(request, resolved)
    frame = frame_name(problem.chain, request.frame, "body", "frame")
    analytic = request.representation != "geometric"
    if analytic and (request.reference != "base" or request.rows != "angular_first"):
        raise RequestError(("body", "representation"), "an analytic Jacobian is angle rates "
                           "first, then vx vy vz, on the base axes: leave `reference` and "
                           "`rows` at their defaults", "representation_layout")
    if analytic and request.qdot is not None:
        raise RequestError(("body", "qdot"), "qdot (J-dot) goes with the geometric "
                           "representation", "representation_layout")
    qdot = None if request.qdot is None else joint_rates(problem, request.qdot,
                                                         request.degrees)
    block = _jacobian_block(problem, request, frame, include_pose=request.include_pose)
    if qdot is not None:
        with at("body"):
            block["derivative"], block["drift"] = K.jacobian_derivative(
                problem.chain, problem.q, qdot, block["frame"], request.point,
                reference=request.reference, rows=request.rows)
    return Answer(dumps({**problem.info(), "jacobian": block}), configurations=_count(problem))


def _jacobian_block(problem: Problem, options: Any, frame: str, *,
                    include_pose: bool) -> dict[str, Any]:
    """The labelled Jacobian of ``frame`` (``options.frame``'s name; of its ``point``, in its
    ``representation`` where the options have them), computing only the frames up to it."""
    point = getattr(options, "point", None)
    representation = getattr(options, "representation", "geometric")
    block: dict[str, Any] = {"frame": frame, "reference": options.reference,
                             "columns": problem.chain.joint_names}
    if representation != "geometric":
        block["matrix"], rows = K.analytic_jacobian(problem.chain, problem.q, frame,
                                                    representation, point=point)
        block["rows"], block["representation"] = rows, representation
    elif point is not None:
        block["rows"] = K.row_labels(options.rows)
        block["matrix"] = K.point_jacobian(problem.chain, problem.q, frame, point,
                                           reference=options.reference, rows=options.rows)
    else:
        block["rows"] = K.row_labels(options.rows)
        block["matrix"] = K.jacobian(problem.chain, problem.q, frame,
                                     reference=options.reference, rows=options.rows)
    if point is not None:
        block["point"] = point
    if include_pose:
        block["pose"] = K.transform_wrt_base(problem.chain, problem.q, frame)
    return block


def velocity(request: VelocityRequest, resolved: Resolved) -> Answer:
    """The twist `[w; v] = J qdot` of `frame` (default: the last) — of its origin, or of
    `point` fixed to it — for the joint velocities `qdot`: rad/s and m/s, on the base axes
    (or the frame's own with `reference: frame`)."""
    problem = problem_of(request, resolved)
    frame = frame_name(problem.chain, request.frame, "body", "frame")
    qdot = joint_rates(problem, request.qdot, request.degrees)
    N = _count(problem)
    with at("body"):
        result = K.twist(problem.chain, problem.q, qdot, frame, request.point,
                         reference=request.reference, rows=request.rows)
    body = {**problem.info(), "frame": frame, "point": request.point,
            "reference": request.reference, "rows": list(K.row_labels(request.rows)),
            "twist": result}
    return Answer(dumps(body), configurations=N)


def analysis(request: AnalysisRequest, resolved: Resolved) -> Answer:
    """Singular values, rank (with its tolerance), condition number, Yoshikawa manipulability
    (all rows, translation, rotation), the task-space directions lost, and the joints whose
    columns coincide or whose axes are parallel, for the Jacobian of `frame` (or `point`) at
    each configuration."""
    problem = problem_of(request, resolved)
    frame = frame_name(problem.chain, request.frame, "body", "frame")
    N = _count(problem)
    with at("body"):
        found = K.analyze(problem.chain, problem.q, frame, point=request.point,
                          rows=request.rows)
    results = [_analysis(r) for r in found] if isinstance(found, list) else _analysis(found)
    body = {**problem.info(), "frame": frame, "analysis": results}
    return Answer(dumps(body), configurations=N)


def _analysis(result: K.Analysis) -> dict[str, Any]:
    finite = np.isfinite(result.condition_number)
    return {"rows": list(result.rows), "singular_values": result.singular_values,
            "tolerance": result.tolerance, "rank": result.rank, "singular": result.singular,
            "condition_number": result.condition_number if finite else None,
            "manipulability": result.manipulability, "lost_directions": result.lost_directions,
            "coincident": [list(g) for g in result.coincident],
            "parallel": [list(g) for g in result.parallel]}


def report(request: ReportRequest, resolved: Resolved) -> Answer:
    """The chain, its zero-configuration and updated transforms, bTe and a frame-to-frame
    transform, the end-effector Jacobian with a finite-difference check, and a figure."""
    problem = problem_of(request, resolved)
    if problem.batch:
        raise RequestError(("body", "q"), "a report takes one configuration, not a batch",
                           "batch_not_supported")
    frame = wrt = None
    if request.frame is not None:
        frame = frame_name(problem.chain, request.frame, "body", "frame")
    if request.wrt is not None:
        wrt = frame_name(problem.chain, request.wrt, "body", "wrt")
    report_input = ReportInput(
        chain=problem.chain, q=problem.q, frame=frame, wrt=wrt, title=request.title,
        author=request.author, group=request.group, date=request.date, paper=request.paper)
    try:
        with at("body"):
            context_ = build_context(report_input)
    except UnprintableCharacterError as exc:
        raise RequestError(("body", _text_field(exc.field)), str(exc),
                           "unsupported_character") from exc
    if request.format != "pdf":
        text = render(request.format, context_)
        return Answer(text.encode(), media_type=MEDIA_TYPES[request.format], configurations=1)
    return Answer(_pdf(context_, report_input, request.pdf_engine),
                  media_type=MEDIA_TYPES["pdf"], configurations=1)


def _pdf(context_: dict[str, Any], report_input: ReportInput, engine: PdfEngine) -> bytes:
    """The report as a PDF by ``engine``; 501 when this server lacks that engine."""
    try:
        return report_pdf(context_, fields=user_text(report_input), engine=engine)
    except EngineMissingError as exc:
        raise RequestError(("body", "pdf_engine"), f"this server cannot make PDFs with "
                           f"{engine}: {exc}", "pdf_unavailable", status=501) from exc
    except MissingCharacterError as exc:
        raise RequestError(("body", _text_field(exc.field)), str(exc),
                           "unsupported_character") from exc
    except PdfError as exc:  # the engine ran and failed on this document
        raise RequestError(("body", "pdf_engine"), f"the PDF could not be made: {exc}",
                           "pdf_failed") from exc


def _text_field(field: str | None) -> str:
    """The request field that holds a text of the report: a cover field, else the chain (a
    name in it)."""
    return field if field in ("title", "author", "group", "date") else "chain"


def check(request: CheckRequest, resolved: Resolved) -> Answer:
    """Each answer's verdict (correct within its printed precision, or wrong), the largest
    difference and the entries that differ, and for a wrong one the first of the listed
    mistakes that explains it (transposed rotation, inverse, degrees for radians, ...)."""
    problem = problem_of(request, resolved)
    if problem.batch:
        raise RequestError(("body", "q"), "answers are checked at one configuration, not a "
                           "batch", "batch_not_supported")
    answers = [answer_from(spec, i) for i, spec in enumerate(request.answers)]
    with at("body"):
        verdicts = K.check_answers(problem.chain, problem.q, answers)
    return Answer(dumps({**problem.info(), "answers": [
        verdict_json(verdict, spec.kind)
        for verdict, spec in zip(verdicts, request.answers, strict=True)]}), configurations=1)


def workspace(request: WorkspaceRequest, resolved: Resolved) -> Answer:
    """A workspace and manipulability map of `frame`: the voxels it reaches, with their
    counts, largest manipulability (all rows, translational rows), inverse condition number
    and orientation reachability; larger maps: `kinematics-workspace` on a Dask cluster."""
    chain, name = resolved.chain, resolved.robot
    frame = frame_name(chain, request.frame, "body", "frame")
    with at("body"):
        _, shape = K.workspace_grid(chain, request.voxel, frame)
    voxels = int(np.prod(shape))
    budget.check(resolved.settings, costs.workspace_grid(request.samples, voxels), 0)
    with at("body"):
        result = K.workspace(chain, request.samples, request.voxel, frame=frame,
                             seed=request.seed)
    cells = tuple(np.argwhere(result.counts > 0).T)
    body = {"robot": name, "frames": list(chain.frame_names), "frame": result.frame,
            "samples": result.samples, "seed": result.seed, "voxel": result.voxel,
            "origin": result.origin, "shape": list(result.counts.shape),
            "reached": len(cells[0]), "voxels": {
                "centers": result.centers, "counts": result.counts[cells],
                "manipulability_max": result.manipulability_max[cells],
                "translational_max": result.translational_max[cells],
                "inverse_condition_max": result.inverse_condition_max[cells],
                "reachability": result.reachability[cells]}}
    return Answer(dumps(body), configurations=result.samples)


def ik(request: IKRequest, resolved: Resolved) -> Answer:
    """Joint values that put `frame` (default: the last, or the tool) at each goal pose, by
    Levenberg-Marquardt (damping ½ rᵀWr + 1e-9) within the joint limits, with a mask for
    partial goals and seeded random restarts; checked by the forward kinematics."""
    chain, name = goal_chain(request, resolved), resolved.robot
    targets = goal_poses(request)
    goals, batch = targets.poses, targets.batch
    frame = frame_name(chain, request.frame, "body", "frame")
    N = len(goals)
    if request.solutions > 1 and batch:
        raise RequestError(("body", "solutions"), "several solutions are for one goal, not a "
                           "batch", "solutions_batch")
    q0 = None
    if request.q0 is not None:
        with at("body", "q0"):
            q0 = K.check_chain_configuration(chain, request.q0)
            if request.degrees:
                q0 = K.radians(chain, q0)
        if q0.ndim == 2 and q0.shape[0] != N:
            raise RequestError(("body", "q0"), f"q0 has {q0.shape[0]} configurations for {N} "
                               "goals", "q0_shape")
    with at("body"):
        result = K.inverse_kinematics(
            chain, goals if batch else goals[0], frame=frame, q0=q0, mask=request.mask,
            position_tolerance=request.position_tolerance,
            angle_tolerance=request.angle_tolerance, max_iterations=request.max_iterations,
            restarts=request.restarts, seed=request.seed, limits=position_limits(chain, request),
            solutions=request.solutions)
    body = {"robot": name, "batch": batch, "configurations": N,
            "frames": list(chain.frame_names), "joints": list(chain.joint_names),
            "frame": frame, "q": result.q, "success": result.success,
            "iterations": result.iterations, "position_error": result.position_error,
            "angle_error": result.angle_error, "reachable": result.reachable,
            "reason": result.reason, "goal_rotation_change": targets.rotation_change}
    if result.solutions is not None:
        body["solutions"] = result.solutions
    return Answer(dumps(body), configurations=N)


def simulate(request: SimulateRequest, resolved: Resolved) -> Answer:
    """Drive `frame` (default: the last, or the tool) to the goal(s) with the cartesian law
    `q̇ = J⁺ [k_a ρ; k_l e]` and Euler steps of `dt`, joint limits clamped (and reported):
    the time series of q, q̇, the frame's position and both error norms."""
    chain, name, default_q = goal_chain(request, resolved), resolved.robot, resolved.default_q
    targets = goal_poses(request)
    goals, batch = targets.poses, targets.batch
    frame = frame_name(chain, request.frame, "body", "frame")
    given = request.q0 if request.q0 is not None else default_q
    if given is None:
        raise RequestError(("body", "q0"), "q0 is required with an inline chain", "missing")
    with at("body", "q0"):
        q0 = K.check_chain_configuration(chain, given)
        if request.degrees and request.q0 is not None:
            q0 = K.radians(chain, q0)
    if batch:
        q0 = np.broadcast_to(q0, (len(goals), chain.dof)) if q0.ndim == 1 else q0
        if q0.shape[0] != len(goals):
            raise RequestError(("body", "q0"), f"q0 has {q0.shape[0]} configurations for "
                               f"{len(goals)} goals", "q0_shape")
    elif q0.ndim != 1:
        raise RequestError(("body", "q0"), "one goal takes one q0", "q0_shape")
    with at("body"):
        run = K.simulate(chain, q0, goals if batch else goals[0], frame=frame, dt=request.dt,
                         duration=request.duration, k_a=request.k_a, k_l=request.k_l,
                         damping=request.damping,
                         tolerance=(request.tolerance[0], request.tolerance[1]),
                         limits=position_limits(chain, request),
                         velocity_limits=velocity_limits(chain, request),
                         max_angular=request.max_angular, max_linear=request.max_linear)
    N, names = len(goals), chain.joint_names
    clamped = [[names[j] for j in np.flatnonzero(row)] for row in np.atleast_2d(run.clamped)]
    body = {"robot": name, "batch": batch, "configurations": N,
            "frames": list(chain.frame_names), "joints": list(names), "frame": frame,
            "t": run.t, "q": run.q, "qdot": run.qdot,
            "position": np.ascontiguousarray(run.poses[..., :3, 3]),
            "angular_error": run.angular_error, "linear_error": run.linear_error,
            "converged": run.converged.tolist(), "steps": run.steps.tolist(),
            "clamped": clamped if batch else clamped[0],
            "goal_rotation_change": targets.rotation_change}
    return Answer(dumps(body), configurations=N)


@dataclass(frozen=True)
class Operation:
    """An operation: the request model its body must match, its cost before the chain is
    built, the function that answers it from its resolved chain, and whether it may ever run
    on the event loop (rendering a report, checking answers, mapping a workspace: never)."""

    model: type[BaseModel]
    cost: Callable[[Any, ChainSize], Cost]
    function: Callable[[Any, Resolved], Answer]
    loop: bool = True



OPERATIONS: dict[str, Operation] = {
    "describe": Operation(ChainQuery, costs.small, describe),
    "geometry": Operation(GeometryRequest, costs.geometry, geometry),
    "transform": Operation(TransformRequest, costs.transform, transform),
    "jacobian": Operation(JacobianRequest, costs.jacobian, jacobian),
    "report": Operation(ReportRequest, costs.small, report, loop=False),  # milliseconds
    "velocity": Operation(VelocityRequest, costs.velocity, velocity),
    "analysis": Operation(AnalysisRequest, costs.analysis, analysis),
    "ik": Operation(IKRequest, costs.ik, ik),
    "simulate": Operation(SimulateRequest, costs.simulate, simulate),
    "check": Operation(CheckRequest, costs.small, check, loop=False),  # ~3 x dof variants
    "workspace": Operation(WorkspaceRequest, costs.workspace, workspace, loop=False),
    "trajectory": Operation(TrajectoryRequest, costs.trajectory, trajectory),
}
"""The operations by name; each one's model is the body its path documents."""
