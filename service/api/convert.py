"""Request values to library values (poses, rates, limits, frames, goals) and the labels every
answer carries: translation only."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import orjson

import kinematics as K
from service.api.errors import RequestError, at, located
from service.api.schemas import ChainRequest, PoseSpec

if TYPE_CHECKING:
    from service.api.chains import Resolved


def _labels(chain: K.Chain) -> dict[str, orjson.Fragment]:
    """The chain's labels in every response, encoded once per chain (orjson writes a fragment
    as it is: the limits alone are 14 numbers to format)."""
    labels: dict[str, Any] = {
        "frames": list(chain.frame_names), "joints": list(chain.joint_names),
        "joint_types": [joint.value for joint in chain.moving_joint_types]}
    limits = chain.limits_by_joint()
    if limits:
        labels["limits"] = limits
    return {name: orjson.Fragment(orjson.dumps(value)) for name, value in labels.items()}


class Problem(NamedTuple):
    """What a request asks about: the chain, q (checked) and a display name."""

    chain: K.Chain
    q: np.ndarray
    robot: str | None

    @property
    def batch(self) -> bool:
        return self.q.ndim == 2

    def info(self) -> dict[str, Any]:
        """The labels every response carries (and the joint limits, where there are any)."""
        batch = self.q.ndim == 2
        return {"robot": self.robot, "batch": batch,
                "configurations": int(self.q.shape[0]) if batch else 1,
                **self.chain.memo("service labels", _labels)}


def pose_matrix(pose: list[list[float]] | PoseSpec, *loc: str | int) -> np.ndarray:
    """A pose given as a 4x4 transform or as {position, quaternion | ypr}, as a checked 4x4;
    errors at ``loc``."""
    if isinstance(pose, list):
        with at(*loc):
            return K.check_transform(pose)
    R = np.eye(3)
    if pose.quaternion is not None and pose.ypr is not None:
        raise RequestError(loc, "give quaternion or ypr, not both", "goal_orientation")
    if pose.quaternion is not None:
        try:
            R = K.rotation_from_quaternion(pose.quaternion)
        except K.KinematicsError as exc:
            raise RequestError((*loc, "quaternion"), str(exc), "quaternion_norm") from None
    elif pose.ypr is not None:
        R = K.rotation_from_ypr(*pose.ypr)
    with at(*loc, "position"):  # a position so far that results would overflow
        return K.check_transform(K.transform_from(R, pose.position))


def problem_of(request: ChainRequest, resolved: Resolved) -> Problem:
    """The request's configuration(s) checked against its resolved chain (a robot's default q
    when it gives none; degrees converted)."""
    if request.q is None and resolved.default_q is not None:  # radians, checked with its robot
        return Problem(chain=resolved.chain, q=resolved.default_q, robot=resolved.robot)
    try:
        q_arr = K.check_chain_configuration(resolved.chain, request.q)
        if request.degrees:
            q_arr = K.radians(resolved.chain, q_arr)
    except K.KinematicsError as exc:
        raise located(exc, ("body", "q")) from exc
    return Problem(chain=resolved.chain, q=q_arr, robot=resolved.robot)


def joint_rates(problem: Problem, qdot: Any, degrees: bool) -> np.ndarray:
    """qdot checked against the chain and shaped like q (rad/s and m/s)."""
    try:
        rates = K.check_joint_rates(problem.chain, qdot)
        if degrees:
            rates = K.radians(problem.chain, rates)
    except K.KinematicsError as exc:
        raise located(exc, ("body",)) from exc
    if rates.shape != problem.q.shape:
        raise RequestError(("body", "qdot"), f"qdot has shape {list(rates.shape)}, q has "
                           f"{list(problem.q.shape)}: give one rate per joint for each "
                           "configuration", "qdot_shape")
    return rates


def frame_name(chain: K.Chain, frame: str | int | None, *loc: str | int) -> str:
    """Canonical name of a frame reference (None: the last frame); errors located at ``loc``."""
    try:
        index = chain.n_links if frame is None else chain.frame_index(frame)
    except K.KinematicsError as exc:
        raise located(exc, loc) from exc
    return chain.frame_names[index]


def goal_chain(request: Any, resolved: Resolved) -> K.Chain:
    """The chain of an IK or simulation request, with its tool where it gives one."""
    if request.tool is None:
        return resolved.chain
    with at("body", "tool"):
        return K.with_tool(resolved.chain, ypr=request.tool.ypr, origin=request.tool.origin)


class Goals(NamedTuple):
    """The goal(s) of an IK or simulation request: ``(N, 4, 4)`` poses, how far each one's
    rotation block was moved to the nearest rotation (``(N,)``, Frobenius norm,
    dimensionless), and whether a batch was given."""

    poses: np.ndarray
    rotation_changes: np.ndarray
    batch: bool

    @property
    def rotation_change(self) -> Any:
        """The changes as the answer gives them: one per goal, or one number for one goal."""
        return self.rotation_changes if self.batch else float(self.rotation_changes[0])


def goal_poses(request: Any) -> Goals:
    """The goal(s) as 4x4 poses, the 4x4 ones checked at once, each copied from a printout
    taken as its nearest rotation (:func:`kinematics.check_printed_transforms`)."""
    batch = request.goals is not None
    given = request.goals if batch else [request.goal]
    poses, changes = np.empty((len(given), 4, 4)), np.zeros(len(given))
    matrices = [i for i, goal in enumerate(given) if isinstance(goal, list)]
    if matrices:
        try:
            poses[matrices], changes[matrices] = K.check_printed_transforms(
                [given[i] for i in matrices])
        except K.KinematicsError as exc:  # located at its index among the matrices
            index = matrices[int(exc.location[0]) if exc.location else 0]
            raise RequestError(("body", "goals", index) if batch else ("body", "goal"),
                               str(exc), exc.code) from exc
    for i, goal in enumerate(given):
        if not isinstance(goal, list):
            poses[i] = pose_matrix(goal, *(("body", "goals", i) if batch else ("body", "goal")))
    return Goals(poses, changes, batch)


def position_limits(chain: K.Chain, request: Any) -> Any:
    """The request's joint position limits, ``(2, dof)`` in rad and m (given in degrees for
    revolute joints when ``degrees``), within the chain's own; None for the chain's own."""
    if request.limits is None:
        return None
    bounds = np.array(request.limits, dtype=np.float64)
    if bounds.shape != (2, chain.dof):
        raise RequestError(("body", "limits"), f"limits: expected [lower, upper] with "
                           f"{chain.dof} values each", "limits_shape")
    if request.degrees:
        bounds = K.radians(chain, bounds)  # both rows at once, as a batch
    own_lower, own_upper = K.joint_limits(chain)
    outside = (bounds[0] < own_lower - 1e-12) | (bounds[1] > own_upper + 1e-12)
    if outside.any():
        col = int(np.flatnonzero(outside)[0])
        raise RequestError(("body", "limits"), f"limits of joint {chain.joint_names[col]} "
                           f"({bounds[0, col]:.6g}, {bounds[1, col]:.6g}) lie outside the "
                           f"robot's own ({own_lower[col]:.6g}, {own_upper[col]:.6g})",
                           "limits_outside")
    return bounds


def velocity_limits(chain: K.Chain, request: Any) -> Any:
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
