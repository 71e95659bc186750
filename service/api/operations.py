"""The API's operations, each a plain function from a validated request to an :class:`Answer`,
and :func:`answer`, which takes a request body (bytes) all the way to the answer's bytes.

The same code runs on the event loop (small requests) and in the compute processes (the
rest), so both give byte-identical answers. Every operation states the size of its answer
before computing it (:func:`check_budget`) and computes only what it returns.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Annotated, Any

import jiter
import numpy as np
import orjson
from fastapi import Depends, Request
from pydantic import BaseModel, ValidationError

import kinematics as K
from service.api import budget
from service.api.budget import Cost, Offload
from service.api.check import answer_from, verdict_json
from service.api.convert import (
    ChainCache,
    Problem,
    chain_key,
    frame_name,
    joint_rates,
    pose_matrix,
    problem_from,
    resolve_chain,
)
from service.api.errors import (
    RequestError,
    at,
    check_sizes,
    error_body,
    json_error,
    validation_details,
)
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
    TransformRequest,
    VelocityRequest,
    WorkspaceRequest,
)
from service.reports.context import ReportInput, UnprintableCharacterError, build_context, user_text
from service.reports.engines import EngineMissingError, MissingCharacterError, PdfEngine, PdfError
from service.reports.pdf import report_pdf
from service.reports.render import render
from service.settings import Settings

log = logging.getLogger("kinematics.service")

IK_STEP_SHARE = 4
"""An IK iteration costs about ``n_links + dof²/2`` link steps (its pose, Jacobian and
damped solve: 0.76 µs for the Panda); an IK request counts a quarter of its worst case
(every attempt running all its iterations) against :data:`INLINE_LINK_STEPS`, since its
attempts stop at the first success or after 8 iterations without progress. So one goal with
the default 100 restarts stays on the loop (measured worst: an unreachable goal, 2 ms), and
anything larger goes to a compute process."""
PAIR_STEPS = 75
"""What the analysis of one pair of joints (coincident or parallel axes, a Python step of
about 1.5 µs) costs in link steps (about 20 ns each): 256 joints × 9 configurations, 294,000
pairs, took 455 ms on the event loop before they were counted."""

JSON = "application/json"
MEDIA_TYPES = {"markdown": "text/markdown; charset=utf-8", "latex": "application/x-latex",
               "pdf": "application/pdf"}


@dataclass
class Answer:
    """What an operation returns: status, media type, body, and figures for the logs."""

    body: bytes | memoryview
    status: int = 200
    media_type: str = JSON
    headers: dict[str, str] = field(default_factory=dict)
    configurations: int = 0
    refusal: str | None = None  # why a request was refused (for the metrics), if it was
    work_bytes: int = 0  # the working-memory estimate (bytes), once the request was costed


@dataclass
class Context:
    """What an operation may use besides its request: the settings, this process's chain
    cache, and whether it runs on the event loop (then it must stay small)."""

    settings: Settings
    cache: ChainCache
    chain_key: bytes | None = None
    inline: bool = False
    body_bytes: int = 0
    work_bytes: int = 0


async def _context(request: Request) -> Context:  # pragma: no cover (documentation only)
    raise NotImplementedError


ContextDep = Annotated[Context, Depends(_context)]
"""How the operations' signatures name their context (FastAPI reads the signatures to write
the OpenAPI document; the route class calls the operations itself)."""


def check_budget(context: Context, cost: Cost) -> None:
    """Refuse a request beyond its budgets before any work (:func:`budget.check`); on the
    event loop, hand large work to a compute process."""
    context.work_bytes = budget.check(context.settings, cost, context.body_bytes,
                                      inline=context.inline)


def _count(problem: Problem) -> int:
    return int(problem.q.shape[0]) if problem.batch else 1


def _problem(request: Any, context: Context) -> Problem:
    return problem_from(request, context.settings, context.cache, context.chain_key)


def describe(request: ChainQuery, context: ContextDep) -> Answer:
    """The chain in course form (from any form it was given in: course, DH or URDF), its
    frames, moving joints with their types and limits, and a default q: the robot's, else
    zeros. What a client needs before it asks for any configuration."""
    chain, name, default_q = resolve_chain(request, context.settings, context.cache,
                                           context.chain_key)
    q = default_q if default_q is not None else np.zeros(chain.dof)
    info = Problem(chain=chain, q=np.asarray(q, dtype=np.float64), robot=name).info()
    return Answer(dumps({**info, "chain": K.chain_to_dict(chain), "q": q}), configurations=1)


def geometry(request: GeometryRequest, context: ContextDep) -> Answer:
    """Link transforms `iTj(q)` and base transforms `bTk(q)` of every frame (or of `frames`),
    plus, with `jacobian`, a Jacobian computed in the same pass. Batch q gives arrays with the
    configuration axis first."""
    problem = _problem(request, context)
    chain, N = problem.chain, _count(problem)
    jacobian_frame = None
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
    numbers = N * (16 * chain.n_links * links + 16 * len(frames) * poses
                   + (6 * chain.dof if jacobian_frame is not None else 0))
    check_budget(context, Cost(numbers, N * chain.n_links, inputs=problem.q.size,
                               floats=numbers))  # each output computed, then copied out
    body: dict[str, Any] = problem.info()
    if links:
        body["link_transforms"] = K.link_transforms(chain, problem.q)
    if poses:
        body["base_frames"] = frames
        body["base_transforms"] = K.frame_poses(chain, problem.q, frames)
    if request.jacobian is not None:
        body["jacobian"] = _jacobian_block(problem, request.jacobian, include_pose=False)
    return Answer(dumps(body), configurations=N)


def transform(request: TransformRequest, context: ContextDep) -> Answer:
    """`aTc = inv(bTa) · bTc`: the pose of `frame` (c) expressed in `wrt` (a). The assignment's
    `5T3` is `{"frame": "3", "wrt": "5"}`. Only the frames up to the later of the two are
    computed."""
    problem = _problem(request, context)
    target = frame_name(problem.chain, request.frame, "body", "frame")
    wrt = frame_name(problem.chain, 0 if request.wrt is None else request.wrt, "body", "wrt")
    N = _count(problem)
    check_budget(context, Cost(16 * N, N * problem.chain.n_links, inputs=problem.q.size,
                               floats=64 * N))  # two poses, an inverse, the product
    result = K.transform(problem.chain, problem.q, target, wrt=wrt)
    return Answer(dumps({**problem.info(), "frame": target, "wrt": wrt, "transform": result}),
                  configurations=N)


def jacobian(request: JacobianRequest, context: ContextDep) -> Answer:
    """The 6 x dof geometric Jacobian of `frame` (default: the last frame) for the velocity of
    its origin, or of `point` fixed to it, with row and column labels; columns of joints after
    `frame` are zero. `representation` gives an analytic Jacobian instead (angle rates first,
    base axes); `qdot` adds J-dot and the drift J-dot qdot."""
    problem = _problem(request, context)
    frame_name(problem.chain, request.frame, "body", "frame")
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
    N, dof = _count(problem), problem.chain.dof
    relaid = (request.point is not None or analytic or request.reference != "base"
              or request.rows != "angular_first")
    check_budget(context, Cost(
        N * (7 * dof + 16 * request.include_pose + (6 * dof + 6 if qdot is not None else 0)),
        N * problem.chain.n_links * (1 + 3 * (qdot is not None)),
        inputs=problem.q.size * (1 + (qdot is not None)),
        floats=N * (6 * dof + 16) * (relaid + 4 * (qdot is not None))))  # J moved, J-dot
    block = _jacobian_block(problem, request, include_pose=request.include_pose)
    if qdot is not None:
        with at("body"):
            block["derivative"], block["drift"] = K.jacobian_derivative(
                problem.chain, problem.q, qdot, block["frame"], request.point,
                reference=request.reference, rows=request.rows)
    return Answer(dumps({**problem.info(), "jacobian": block}), configurations=N)


def _jacobian_block(problem: Problem, options: Any, *, include_pose: bool) -> dict[str, Any]:
    """The labelled Jacobian of ``options.frame`` (of its ``point``, in its
    ``representation`` where the options have them), computing only the frames up to it."""
    frame = frame_name(problem.chain, options.frame)
    point = getattr(options, "point", None)
    representation = getattr(options, "representation", "geometric")
    block: dict[str, Any] = {"frame": frame, "reference": options.reference,
                             "columns": list(problem.chain.joint_names)}
    with at("body"):
        if representation != "geometric":
            block["matrix"], rows = K.analytic_jacobian(problem.chain, problem.q, frame,
                                                        representation, point=point)
            block["rows"], block["representation"] = list(rows), representation
        elif point is not None:
            block["rows"] = list(K.row_labels(options.rows))
            block["matrix"] = K.point_jacobian(problem.chain, problem.q, frame, point,
                                               reference=options.reference, rows=options.rows)
        else:
            block["rows"] = list(K.row_labels(options.rows))
            block["matrix"] = K.jacobian(problem.chain, problem.q, frame,
                                         reference=options.reference, rows=options.rows)
    if point is not None:
        block["point"] = point
    if include_pose:
        block["pose"] = K.transform_wrt_base(problem.chain, problem.q, frame)
    return block


def velocity(request: VelocityRequest, context: ContextDep) -> Answer:
    """The twist `[w; v] = J qdot` of `frame` (default: the last) — of its origin, or of
    `point` fixed to it — for the joint velocities `qdot`: rad/s and m/s, on the base axes
    (or the frame's own with `reference: frame`)."""
    problem = _problem(request, context)
    frame = frame_name(problem.chain, request.frame, "body", "frame")
    qdot = joint_rates(problem, request.qdot, request.degrees)
    N = _count(problem)
    check_budget(context, Cost(6 * N, N * problem.chain.n_links, inputs=2 * problem.q.size,
                               floats=N * (6 * problem.chain.dof + 16) * 3))  # J, moved
    with at("body"):
        result = K.twist(problem.chain, problem.q, qdot, frame, request.point,
                         reference=request.reference, rows=request.rows)
    body = {**problem.info(), "frame": frame, "point": request.point,
            "reference": request.reference, "rows": list(K.row_labels(request.rows)),
            "twist": result}
    return Answer(dumps(body), configurations=N)


def analysis(request: AnalysisRequest, context: ContextDep) -> Answer:
    """Singular values, rank (with its tolerance), condition number, Yoshikawa manipulability
    (all rows, translation, rotation), the task-space directions lost, and the joints whose
    columns coincide or whose axes are parallel, for the Jacobian of `frame` (or `point`) at
    each configuration."""
    problem = _problem(request, context)
    frame = frame_name(problem.chain, request.frame, "body", "frame")
    N = _count(problem)
    dof = problem.chain.dof
    check_budget(context, Cost(
        N * (6 + 36 + 2 * dof + 8),
        20 * N * problem.chain.n_links + PAIR_STEPS * N * dof * (dof - 1) // 2,
        inputs=problem.q.size, floats=N * (6 * dof + 16) * 4 + N * dof * dof))  # J, SVD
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


def report(request: ReportRequest, context: ContextDep) -> Answer:
    """The chain, its zero-configuration and updated transforms, bTe and a frame-to-frame
    transform, the end-effector Jacobian with a finite-difference check, and a figure."""
    if context.inline:
        raise Offload  # rendering takes milliseconds: never on the event loop
    problem = _problem(request, context)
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


def check(request: CheckRequest, context: ContextDep) -> Answer:
    """Each answer's verdict (correct within its printed precision, or wrong), the largest
    difference and the entries that differ, and for a wrong one the first of the listed
    mistakes that explains it (transposed rotation, inverse, degrees for radians, ...)."""
    if context.inline:
        raise Offload  # a wrong answer is held against up to about 3 x dof variants
    problem = _problem(request, context)
    if problem.batch:
        raise RequestError(("body", "q"), "answers are checked at one configuration, not a "
                           "batch", "batch_not_supported")
    answers = [answer_from(spec, i) for i, spec in enumerate(request.answers)]
    with at("body"):
        verdicts = K.check_answers(problem.chain, problem.q, answers)
    return Answer(dumps({**problem.info(), "answers": [
        verdict_json(verdict, spec.kind)
        for verdict, spec in zip(verdicts, request.answers, strict=True)]}), configurations=1)


WORKSPACE_STEP_SHARE = 15
"""A workspace sample costs its frame's pose and J (about 1 link step a link) and two Gram
matrices with their Cholesky and Jacobi eigenvalues: about 15 link steps a link (measured
2.9 µs a sample for the 7-joint arm)."""
GRID_FLOATS = 18
"""Floats a voxel holds while a map is made: the grid (8: counts, sums, maxima, bins) and the
result's arrays (10)."""


def workspace(request: WorkspaceRequest, context: ContextDep) -> Answer:
    """A workspace and manipulability map of `frame`: the voxels it reaches, with their
    counts, largest manipulability (all rows, translational rows), inverse condition number
    and orientation reachability; larger maps: `kinematics-workspace` on a Dask cluster."""
    chain, name, _ = resolve_chain(request, context.settings, context.cache,
                                   context.chain_key)
    frame = frame_name(chain, request.frame, "body", "frame")
    with at("body"):
        _, shape = K.workspace_grid(chain, request.voxel, frame)
    voxels = int(np.prod(shape))
    reached = min(request.samples, voxels)
    check_budget(context, Cost(reached * 8, request.samples * chain.n_links
                               * WORKSPACE_STEP_SHARE, floats=voxels * GRID_FLOATS))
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


def _goal_problem(request: Any, context: Context) -> tuple[K.Chain, str | None, Any]:
    """The chain of an IK or simulation request (with its tool), its name, its default q."""
    chain, name, default_q = resolve_chain(request, context.settings, context.cache,
                                           context.chain_key)
    if request.tool is not None:
        with at("body", "tool"):
            chain = K.with_tool(chain, ypr=request.tool.ypr, origin=request.tool.origin)
    return chain, name, default_q


def _goal_poses(request: Any) -> tuple[np.ndarray, bool]:
    """The goal(s) as ``(N, 4, 4)`` and whether a batch was given."""
    given = request.goals if request.goals is not None else [request.goal]
    poses = np.empty((len(given), 4, 4))
    for i, goal in enumerate(given):
        loc = ("body", "goals", i) if request.goals is not None else ("body", "goal")
        poses[i] = pose_matrix(goal, *loc)
    return poses, request.goals is not None


def _limits(chain: K.Chain, request: Any) -> Any:
    if request.limits is None:
        return None
    bounds = np.array(request.limits, dtype=np.float64)
    if bounds.shape != (2, chain.dof):
        raise RequestError(("body", "limits"), f"limits: expected [lower, upper] with "
                           f"{chain.dof} values each", "limits_shape")
    if request.degrees:
        bounds = np.stack([K.radians(chain, b) for b in bounds])
    own_lower, own_upper = K.joint_limits(chain)
    outside = (bounds[0] < own_lower - 1e-12) | (bounds[1] > own_upper + 1e-12)
    if outside.any():
        col = int(np.flatnonzero(outside)[0])
        raise RequestError(("body", "limits"), f"limits of joint {chain.joint_names[col]} "
                           f"({bounds[0, col]:.6g}, {bounds[1, col]:.6g}) lie outside the "
                           f"robot's own ({own_lower[col]:.6g}, {own_upper[col]:.6g})",
                           "limits_outside")
    return bounds


def _velocity_limits(chain: K.Chain, request: Any) -> Any:
    """The request's joint velocity limits in rad/s and m/s (given in deg/s for revolute
    joints when ``degrees``), or None for the chain's own."""
    if request.velocity_limits is None:
        return None
    speeds = np.array(request.velocity_limits, dtype=np.float64)
    if speeds.shape != (chain.dof,):
        raise RequestError(("body", "velocity_limits"), f"velocity_limits: expected "
                           f"{chain.dof} values, one per joint", "limits_shape")
    if request.degrees:
        speeds = np.where(chain.revolute_mask, np.deg2rad(speeds), speeds)
    return speeds


def ik(request: IKRequest, context: ContextDep) -> Answer:
    """Joint values that put `frame` (default: the last, or the tool) at each goal pose, by
    Levenberg-Marquardt (damping ½ rᵀWr + 1e-9) within the joint limits, with a mask for
    partial goals and seeded random restarts; checked by the forward kinematics."""
    chain, name, _ = _goal_problem(request, context)
    goals, batch = _goal_poses(request)
    frame = frame_name(chain, request.frame, "body", "frame")
    N = len(goals)
    if request.solutions > 1 and batch:
        raise RequestError(("body", "solutions"), "several solutions are for one goal, not a "
                           "batch", "solutions_batch")
    iterations = N * request.max_iterations * (1 + request.restarts)  # at the most
    check_budget(context, Cost(
        N * (chain.dof + 4) + request.solutions * chain.dof,
        iterations * (chain.n_links + chain.dof * chain.dof // 2) // IK_STEP_SHARE,
        inputs=N * 16 + (0 if request.q0 is None else N * chain.dof),
        floats=N * (2 * chain.dof + 32)))  # q0, random starts, goals, errors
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
            restarts=request.restarts, seed=request.seed, limits=_limits(chain, request),
            solutions=request.solutions)
    body = {"robot": name, "batch": batch, "configurations": N,
            "frames": list(chain.frame_names), "joints": list(chain.joint_names),
            "frame": frame, "q": result.q, "success": result.success,
            "iterations": result.iterations, "position_error": result.position_error,
            "angle_error": result.angle_error, "reachable": result.reachable,
            "reason": result.reason}
    if result.solutions is not None:
        body["solutions"] = result.solutions
    return Answer(dumps(body), configurations=N)


def simulate(request: SimulateRequest, context: ContextDep) -> Answer:
    """Drive `frame` (default: the last, or the tool) to the goal(s) with the cartesian law
    `q̇ = J⁺ [k_a ρ; k_l e]` and Euler steps of `dt`, joint limits clamped (and reported):
    the time series of q, q̇, the frame's position and both error norms."""
    chain, name, default_q = _goal_problem(request, context)
    goals, batch = _goal_poses(request)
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
    steps = int(np.ceil(request.duration / request.dt)) + 1
    N = len(goals)
    check_budget(context, Cost(
        steps * N * (2 * chain.dof + 5), steps * N * chain.n_links * 3,
        inputs=N * 16 + q0.size,
        # each step: the pose, J, the solve; kept, then stacked: q, q-dot, the pose, two errors
        floats=N * (6 * chain.dof + 16) * 2 + 2 * steps * N * (2 * chain.dof + 18)))
    with at("body"):
        run = K.simulate(chain, q0, goals if batch else goals[0], frame=frame, dt=request.dt,
                         duration=request.duration, k_a=request.k_a, k_l=request.k_l,
                         damping=request.damping,
                         tolerance=(request.tolerance[0], request.tolerance[1]),
                         limits=_limits(chain, request),
                         velocity_limits=_velocity_limits(chain, request),
                         max_angular=request.max_angular, max_linear=request.max_linear)
    names = chain.joint_names
    clamped = [[names[j] for j in np.flatnonzero(row)] for row in np.atleast_2d(run.clamped)]
    body = {"robot": name, "batch": batch, "configurations": N,
            "frames": list(chain.frame_names), "joints": list(names), "frame": frame,
            "t": run.t, "q": run.q, "qdot": run.qdot,
            "position": np.ascontiguousarray(run.poses[..., :3, 3]),
            "angular_error": run.angular_error, "linear_error": run.linear_error,
            "converged": run.converged.tolist(), "steps": run.steps.tolist(),
            "clamped": clamped if batch else clamped[0]}
    return Answer(dumps(body), configurations=N)


@dataclass(frozen=True)
class Operation:
    """An operation and the request model its body must match."""

    function: Callable[[Any, Context], Answer]
    model: type[BaseModel]


OPERATIONS: dict[str, Operation] = {
    "describe": Operation(describe, ChainQuery),
    "geometry": Operation(geometry, GeometryRequest),
    "transform": Operation(transform, TransformRequest),
    "jacobian": Operation(jacobian, JacobianRequest),
    "report": Operation(report, ReportRequest),
    "velocity": Operation(velocity, VelocityRequest),
    "analysis": Operation(analysis, AnalysisRequest),
    "ik": Operation(ik, IKRequest),
    "simulate": Operation(simulate, SimulateRequest),
    "check": Operation(check, CheckRequest),
    "workspace": Operation(workspace, WorkspaceRequest),
}


def internal_error() -> Answer:
    """The answer to a request that met a defect of ours (logged where it happened)."""
    return Answer(error_body((), "internal error; it has been logged", "internal_error"),
                  status=500, refusal="internal_error")


def error_answer(exc: RequestError) -> Answer:
    return Answer(error_body(exc.loc, exc.msg, exc.type), status=exc.status,
                  headers=exc.headers, refusal=exc.type)


def answer(name: str, body: bytes, context: Context) -> Answer:
    """The answer to operation ``name`` for request ``body``: parse (duplicate keys, NaN and
    Infinity refused), validate strictly, compute, encode; every client error as its 4xx.
    On the event loop (``context.inline``) raises :class:`Offload` for large work."""
    operation = OPERATIONS[name]
    context.body_bytes, context.work_bytes = len(body), 0
    try:
        budget.check_links(context.settings, body)
        budget.check_parse(context.settings, body)
        try:
            data = jiter.from_json(body, catch_duplicate_keys=True, allow_inf_nan=False,
                                   cache_mode="keys")
        except ValueError as exc:
            loc, msg = json_error(body, exc)
            raise RequestError(loc, msg, "json_invalid") from None
        settings = context.settings
        check_sizes(data, {("chain", "links"): settings.max_links,
                           ("chain", "dh", "rows"): settings.max_links,
                           ("q",): settings.max_configurations})
        chain = data.get("chain") if isinstance(data, dict) else None
        context.chain_key = chain_key(chain) if isinstance(chain, dict) else None
        kept = context.cache.find(context.chain_key)
        if kept is not None:  # validated before, from the very same text
            data = {**data, "chain": kept.spec}
        try:
            request = operation.model.model_validate(data)
        except ValidationError as exc:
            return Answer(orjson.dumps({"detail": validation_details(exc, ("body",))}),
                          status=422, refusal="validation")
        with at("body"):  # any library error not located more precisely
            result = operation.function(request, context)
        result.work_bytes = context.work_bytes
        return result
    except RequestError as exc:
        return error_answer(exc)
    except MemoryError:
        log.error("out of memory answering %s", name)
        return Answer(error_body((), "the server ran out of memory for this request; ask for "
                                 "less", "out_of_memory"), status=503, refusal="out_of_memory",
                      headers={"retry-after": "10"})
