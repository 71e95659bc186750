"""``POST /v1/trajectory``: a joint or Cartesian trajectory, its samples bounded before they
are made (:func:`service.api.costs.trajectory`), checked against the joint limits."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

import kinematics as K
from service.api import budget, costs
from service.api.answer import Answer
from service.api.chains import ChainSize, Resolved
from service.api.convert import (
    frame_name,
    goal_chain,
    pose_matrix,
    position_limits,
    velocity_limits,
)
from service.api.errors import RequestError, at
from service.api.responses import dumps
from service.api.schemas import TrajectoryRequest


def trajectory(request: TrajectoryRequest, resolved: Resolved) -> Answer:
    """Samples of q, q̇ and q̈ from q0 to q1 (quintic or trapezoidal), through via points,
    or along a straight Cartesian line by inverse kinematics on one branch (stopped where it
    fails); the first sample past a joint limit located."""
    _check_fields(request)
    chain = goal_chain(request, resolved)
    limits = position_limits(chain, request)
    speeds = velocity_limits(chain, request)
    accelerations = _accelerations(chain, request)
    body: dict[str, Any] = {"robot": resolved.robot, "frames": list(chain.frame_names),
                            "joints": list(chain.joint_names), "space": request.space,
                            "law": request.law}
    if request.space == "cartesian":
        path = _cartesian(request, resolved, chain, limits)
        plan = path.trajectory
        failure = path.failure
        body.update(frame=frame_name(chain, request.frame, "body", "frame"), s=path.s,
                    failure=None if failure is None else {
                        "index": failure.index, "t": failure.t, "reason": failure.reason,
                        "message": failure.message},
                    duration=request.duration)
    else:
        plan = _joint(request, resolved, chain, speeds, accelerations)
        body["duration"] = plan.duration
    with at("body"):
        found = K.check_limits(chain, plan, limits=limits, velocity_limits=speeds,
                               acceleration_limits=accelerations)
    body.update(t=plan.t, q=plan.q, qd=plan.qd, qdd=plan.qdd,
                violation=None if found is None else {
                    "index": found.index, "t": found.t, "joint": found.joint_name,
                    "quantity": found.quantity, "value": found.value, "limit": found.limit,
                    "message": found.message()})
    return Answer(dumps(body), configurations=len(plan.t))


SPACE_FIELDS = {"joint": ("q1", "via", "qd0", "qd1", "qdd0", "qdd1", "durations", "blend"),
                "cartesian": ("start", "end", "frame", "tool", "jump_threshold")}
"""The fields that go with one space only."""


def _check_fields(request: TrajectoryRequest) -> None:
    """The fields a request gives go together: each error at the field."""
    given = {name for name in request.model_fields_set if getattr(request, name) is not None}
    other = "cartesian" if request.space == "joint" else "joint"
    stray = [name for name in SPACE_FIELDS[other] if name in given]
    if stray:
        raise RequestError(("body", stray[0]), f"{stray[0]} goes with space '{other}', not "
                           f"'{request.space}'", "space_fields")
    if request.space == "cartesian":
        for name in ("start", "end", "duration"):
            if name not in given:
                raise RequestError(("body", name), f"a cartesian line needs {name}",
                                   "missing")
    elif "q1" not in given and "via" not in given:
        raise RequestError(("body", "q1"), "give q1 (from q0, or a robot's q) or via",
                           "missing")
    elif "q1" in given and "via" in given:
        raise RequestError(("body", "via"), "give q1 or via, not both", "q1_or_via")
    if "via" in given and "q0" in given:
        raise RequestError(("body", "q0"), "via holds the start: leave out q0", "q1_or_via")
    if "samples" in given and "rate" in given:
        raise RequestError(("body", "rate"), "give samples or rate, not both",
                           "samples_or_rate")


def _rates(chain: K.Chain, values: list[float] | None, degrees: bool, name: str
           ) -> np.ndarray | None:
    """Per-joint values (dof,) of a request, radians for revolute joints."""
    if values is None:
        return None
    arr = np.array(values, dtype=np.float64)
    if arr.shape != (chain.dof,):
        raise RequestError(("body", name), f"{name}: expected {chain.dof} values, one per "
                           "joint", "limits_shape")
    return np.where(chain.revolute_mask, np.deg2rad(arr), arr) if degrees else arr


def _accelerations(chain: K.Chain, request: TrajectoryRequest) -> np.ndarray | None:
    return _rates(chain, request.acceleration_limits, request.degrees, "acceleration_limits")


def _configuration(chain: K.Chain, value: Any, degrees: bool, *loc: str | int) -> np.ndarray:
    """A configuration (or rates, or rows of them) of the request, checked, in radians."""
    with at(*loc):
        q = K.check_chain_configuration(chain, value)
        return K.radians(chain, q) if degrees else q


def _joint(request: TrajectoryRequest, resolved: Resolved, chain: K.Chain,
           speeds: np.ndarray | None, accelerations: np.ndarray | None) -> K.Trajectory:
    degrees = request.degrees
    own = K.joint_velocity_limits(chain) if speeds is None else speeds  # None: the chain has none
    if request.via is not None:
        points = _configuration(chain, request.via, degrees, "body", "via")
        timing: dict[str, Any] = (
            {"durations": _durations(request, len(points))}
            if request.durations is not None or request.duration is not None
            else {"velocity_limits": _needed(own, "durations")})
        timing.update({"blend": request.blend} if request.blend is not None
                      else {"acceleration_limits": _needed(accelerations, "blend")})

        def through(**sampling: Any) -> K.Trajectory:
            return K.via_points(points, **timing, **sampling)
        with at("body"):
            return _sampled(through, request, resolved)
    if request.q0 is not None:
        q0 = _configuration(chain, request.q0, degrees, "body", "q0")
    elif resolved.default_q is not None:
        q0 = resolved.default_q
    else:
        raise RequestError(("body", "q0"), "q0 is required with an inline chain", "missing")
    q1 = _configuration(chain, request.q1, degrees, "body", "q1")
    timing = {"duration": request.duration} if request.duration is not None else {
        "velocity_limits": np.full(chain.dof, np.inf) if own is None else own,
        "acceleration_limits": _needed(accelerations, "duration")}
    boundary = [name for name in ("qd0", "qd1", "qdd0", "qdd1")
                if getattr(request, name) is not None]
    if boundary and request.law != "quintic":
        raise RequestError(("body", boundary[0]), "a trapezoidal profile is at rest at both "
                           "ends: boundary velocities and accelerations go with the quintic",
                           "law_fields")
    for name in boundary:
        timing[name] = _configuration(chain, getattr(request, name), degrees, "body", name)
    law = K.quintic if request.law == "quintic" else K.trapezoidal

    def made(**sampling: Any) -> K.Trajectory:
        return law(q0, q1, **timing, **sampling)
    with at("body"):
        return _sampled(made, request, resolved)


def _needed(values: np.ndarray | None, instead: str) -> np.ndarray:
    """Limits a trajectory is timed by, where the request gives no time ``instead``."""
    if values is None:
        raise RequestError(("body", instead), f"give {instead}, or the limits to time the "
                           "trajectory by (chains carry no acceleration limits)", "missing")
    return values


def _durations(request: TrajectoryRequest, points: int) -> list[float]:
    """Each segment's seconds: ``durations``, or ``duration`` shared in proportion to none
    (equal parts)."""
    if request.durations is not None:
        if len(request.durations) != points - 1:
            raise RequestError(("body", "durations"), f"durations: one per segment, "
                               f"{points - 1} for {points} points", "durations_shape")
        return request.durations
    assert request.duration is not None
    return [request.duration / (points - 1)] * (points - 1)


def _sampled(make: Callable[..., K.Trajectory], request: TrajectoryRequest,
             resolved: Resolved) -> K.Trajectory:
    """``make(samples=…)`` or ``make(rate=…)``; at a rate its duration first (two samples), so
    that the samples are counted, and bounded, before they are made."""
    if request.rate is None:
        return make(samples=request.samples)
    duration = make(samples=2).duration
    _bound_samples(request, resolved, costs.samples_at(duration, request.rate))
    return make(rate=request.rate)


def _bound_samples(request: TrajectoryRequest, resolved: Resolved, samples: int) -> None:
    settings = resolved.settings
    if samples > settings.max_configurations:
        raise RequestError(("body", "rate"), f"{samples:,} samples, over the limit of "
                           f"{settings.max_configurations:,} (setting "
                           "KINEMATICS_MAX_CONFIGURATIONS): lower the rate", "too_many_samples")
    size = ChainSize(resolved.chain.n_links, resolved.chain.dof)
    budget.check(settings, costs.trajectory_of(samples, size, request.space == "cartesian"), 0)


def _cartesian(request: TrajectoryRequest, resolved: Resolved, chain: K.Chain,
               limits: Any) -> K.CartesianPath:
    assert request.start is not None and request.end is not None
    assert request.duration is not None
    start = pose_matrix(request.start, "body", "start")
    end = pose_matrix(request.end, "body", "end")
    q0 = resolved.default_q if request.q0 is None else _configuration(
        chain, request.q0, request.degrees, "body", "q0")
    frame = frame_name(chain, request.frame, "body", "frame")
    if request.rate is not None:
        _bound_samples(request, resolved, costs.samples_at(request.duration, request.rate))
    with at("body"):
        return K.cartesian_line(chain, start, end, duration=request.duration, law=request.law,
                                q0=q0, frame=frame, samples=request.samples, rate=request.rate,
                                jump_threshold=request.jump_threshold, limits=limits)

