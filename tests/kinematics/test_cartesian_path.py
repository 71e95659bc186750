"""Cartesian lines followed by inverse kinematics: the poses on the line (positions collinear,
the rotation about one fixed axis by an angle proportional to the path parameter), the
forward kinematics of every q returned at its pose, q̇ against the Jacobian's inverse of the
Cartesian twist, one branch, and each way a path fails, located."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kinematics as K

PANDA, PUMA = K.get_robot("panda"), K.get_robot("puma560")


def pose_of(robot: K.Robot, q: np.ndarray) -> np.ndarray:
    return K.transform_wrt_base(robot.chain, q, robot.chain.n_links)


def moved(T: np.ndarray, offset, axis=(0, 0, 1), angle: float = 0.0) -> np.ndarray:
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    out = np.array(T)
    out[:3, 3] += offset
    out[:3, :3] = K.rotation_from_rotation_vector(axis * angle) @ T[:3, :3]
    return out


def test_line_poses_by_hand():
    """From the identity to Rz(2.5) at (1, 2, 3): at s the rotation is Rz(2.5 s) and the
    position s (1, 2, 3); past π the shorter way: Rz(−π/2) for Rz(3π/2)."""
    end = K.transform_from(K.rotation_z(2.5), [1.0, 2.0, 3.0])
    poses = K.line_poses(np.eye(4), end, [0.0, 0.3, 1.0])
    np.testing.assert_allclose(poses[1][:3, :3], K.rotation_z(0.75), atol=1e-15)
    np.testing.assert_allclose(poses[1][:3, 3], [0.3, 0.6, 0.9], atol=1e-15)
    np.testing.assert_allclose(poses[2], end, atol=1e-15)
    back = K.line_poses(np.eye(4), K.transform_from(K.rotation_z(1.5 * math.pi), [0, 0, 0]),
                        [0.5])
    np.testing.assert_allclose(back[0][:3, :3], K.rotation_z(-math.pi / 4), atol=1e-15)


@pytest.mark.parametrize("law", ["quintic", "trapezoidal"])
def test_the_panda_follows_the_line(law):
    start = pose_of(PANDA, PANDA.q)
    end = moved(start, [0.1, 0.2, -0.1], axis=[1, 1, 0], angle=0.6)
    path = K.cartesian_line(PANDA.chain, start, end, duration=2.0, law=law, q0=PANDA.q,
                            samples=200)
    assert path.failure is None
    tr = path.trajectory
    assert tr.q.shape == (200, 7) and tr.t[-1] == 2.0
    reached = pose_of(PANDA, tr.q)
    # on the line: each position on the segment at s, each rotation Ra exp(s θh)
    s = path.s
    np.testing.assert_allclose(reached[:, :3, 3], start[:3, 3] + s[:, None] * [0.1, 0.2, -0.1],
                               atol=2e-6)
    turn = K.rotation_vector(np.swapaxes(start[:3, :3], 0, 1) @ reached[:, :3, :3])
    axis_local = start[:3, :3].T @ (np.array([1, 1, 0]) / math.sqrt(2))
    np.testing.assert_allclose(turn, s[:, None] * 0.6 * axis_local, atol=2e-5)
    # the time law: s of the profile asked for
    profile = (K.quintic if law == "quintic" else K.trapezoidal)([0.0], [1.0], duration=2.0,
                                                                  samples=200)
    np.testing.assert_allclose(s, profile.q[:, 0], atol=1e-15)
    # one branch: no step larger than the threshold, within the limits
    assert np.abs(np.diff(tr.q, axis=0)).max() < 0.1
    lower, upper = K.joint_limits(PANDA.chain)
    assert np.all((tr.q >= lower) & (tr.q <= upper))


def test_joint_velocities_and_accelerations_are_the_derivatives_of_q():
    """Puma (6 joints, away from singularities): q̇ by central differences of the q solved
    (to the noise of the solver's tolerance over the step), q̈ by those of q̇; the first q on
    the branch of q0."""
    q0 = np.array([0.2, 0.5, -2.0, 0.3, 0.8, 0.1])
    start = pose_of(PUMA, q0)
    end = moved(start, [-0.05, 0.1, -0.08], axis=[0, 1, 1], angle=0.4)  # away from the elbow
    path = K.cartesian_line(PUMA.chain, start, end, duration=1.0, q0=q0, rate=200)
    assert path.failure is None
    tr = path.trajectory
    np.testing.assert_allclose(np.gradient(tr.q, tr.t, axis=0)[1:-1], tr.qd[1:-1], atol=2e-3)
    np.testing.assert_allclose(np.gradient(tr.qd, tr.t, axis=0)[1:-1], tr.qdd[1:-1],
                               atol=5e-3)
    assert abs(tr.qd[0]).max() == 0 and abs(tr.qd[-1]).max() < 1e-12  # at rest at both ends
    np.testing.assert_allclose(tr.q[0], q0, atol=1e-5)


def test_beyond_reach_is_unreachable_and_returns_the_part_before():
    start = pose_of(PUMA, PUMA.q)
    end = moved(start, [3.0, 0.0, 0.0])
    path = K.cartesian_line(PUMA.chain, start, end, duration=2.0, q0=PUMA.q, samples=100,
                            jump_threshold=math.pi)
    failure = path.failure
    assert failure is not None and failure.reason == "unreachable"
    assert len(path.trajectory.q) == failure.index and 0 < failure.index < 100
    assert failure.t == pytest.approx(np.linspace(0, 2, 100)[failure.index])
    np.testing.assert_allclose(pose_of(PUMA, path.trajectory.q), path.poses[:failure.index],
                               atol=1e-5)


def test_an_unreachable_start_fails_at_sample_zero():
    start = moved(pose_of(PUMA, PUMA.q), [5.0, 0.0, 0.0])
    path = K.cartesian_line(PUMA.chain, start, start, duration=1.0, samples=10)
    assert (path.failure.index, path.failure.reason) == (0, "unreachable")
    assert "reaches at most" in path.failure.message
    assert path.trajectory.q.shape == (0, 6) and path.trajectory.t.shape == (0,)


def test_a_joint_limit_stops_the_line():
    """Joint 1 of the Puma (6 joints: no other way) held within ±0.05 rad of its start: a
    line sideways needs it to turn further."""
    limits = np.array(K.joint_limits(PUMA.chain))
    limits[:, 0] = [-0.05, 0.05]
    start = pose_of(PUMA, PUMA.q)
    end = moved(start, [0.0, 0.3, 0.0])
    path = K.cartesian_line(PUMA.chain, start, end, duration=1.0, q0=PUMA.q, samples=100,
                            limits=limits)
    assert path.failure is not None and path.failure.reason == "limit", path.failure
    assert np.all(np.abs(path.trajectory.q[:, 0]) <= 0.05)
    assert 0 < path.failure.index < 100 and len(path.trajectory.q) == path.failure.index


def test_a_line_past_the_wrist_singularity_is_located():
    """Puma: from q5 = −0.3 to q5 = 0.3 (q4 0.02 rad further) the line passes 1 mrad-ish
    from q5 = 0, where joints 4 and 6 align: there they must turn by about π at once."""
    q_mid = np.array([0.3, 0.4, -2.5, 0.2, 0.0, 0.1])
    a, b = q_mid + np.array([0, 0, 0, 0, -0.3, 0]), q_mid + np.array([0, 0, 0, 0.02, 0.3, 0])
    path = K.cartesian_line(PUMA.chain, pose_of(PUMA, a), pose_of(PUMA, b), duration=1.0,
                            samples=101, q0=a)
    assert path.failure is not None and path.failure.reason == "singularity", path.failure
    assert path.failure.index == 50 and len(path.trajectory.q) == 50
    other_side = a + np.array([0, 0, 0, 0, 0.6, 0])
    through = K.cartesian_line(PUMA.chain, pose_of(PUMA, a), pose_of(PUMA, other_side),
                               duration=1.0, samples=101, q0=a)
    assert through.failure is None  # straight through it, q5 alone turns: no flip


def test_a_jump_beyond_the_threshold_is_located():
    start = pose_of(PANDA, PANDA.q)
    end = moved(start, [0.0, 0.2, 0.0])
    path = K.cartesian_line(PANDA.chain, start, end, duration=1.0, q0=PANDA.q, samples=20,
                            jump_threshold=1e-3)
    failure = path.failure
    assert failure is not None and failure.reason == "jump" and failure.index >= 1
    assert "continuously" in failure.message and len(path.trajectory.q) == failure.index
    steps = np.abs(np.diff(path.trajectory.q, axis=0))
    assert np.all(steps <= 1e-3)


@pytest.mark.parametrize(("kwargs", "location"), [
    ({"law": "cubic"}, ("law",)),
    ({"jump_threshold": 0.0}, ("jump_threshold",)),
    ({"duration": -1.0}, ("duration",)),
    ({"samples": 1}, ("samples",)),
    ({"q0": [[0.0] * 7] * 2}, ("q0",)),
])
def test_bad_arguments_are_located(kwargs, location):
    start = pose_of(PANDA, PANDA.q)
    arguments = {"duration": 1.0, **kwargs}
    with pytest.raises(K.ArgumentError) as caught:
        K.cartesian_line(PANDA.chain, start, start, **arguments)
    assert caught.value.location == location


def test_a_pose_that_is_not_rigid_is_refused():
    with pytest.raises(K.InvalidTransformError):
        K.cartesian_line(PANDA.chain, np.eye(4) * 2, np.eye(4), duration=1.0)
