"""Trajectories against the Robotics Toolbox for Python (an oracle only, on the same inputs):
``jtraj`` and ``quintic`` (the quintic), ``trapezoidal`` (LSPB, its default and a given
velocity), ``mstraj`` (via points with quintic blends) and ``ctraj`` (a Cartesian line)."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K

rtb = pytest.importorskip("roboticstoolbox")
sm = pytest.importorskip("spatialmath")

Q0 = np.array([0.1, -0.5, 0.3, -2.0, 0.2, 1.5, 0.7])
Q1 = np.array([1.0, 0.2, -0.4, -1.0, 0.8, 2.5, -0.3])


def test_quintic_is_jtraj(rng):
    qd0, qd1 = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
    mine = K.quintic(Q0, Q1, duration=2.0, qd0=qd0, qd1=qd1, samples=50)
    theirs = rtb.jtraj(Q0, Q1, np.linspace(0, 2, 50), qd0=qd0, qd1=qd1)
    for got, want in [(mine.q, theirs.q), (mine.qd, theirs.qd), (mine.qdd, theirs.qdd)]:
        np.testing.assert_allclose(got, want, atol=1e-12)


def test_rest_to_rest_quintic_is_quintic():
    mine = K.quintic([0.3], [-1.2], duration=3.0, samples=41)
    theirs = rtb.quintic(0.3, -1.2, np.linspace(0, 3, 41))
    np.testing.assert_allclose(mine.q[:, 0], theirs.q, atol=1e-12)
    np.testing.assert_allclose(mine.qd[:, 0], theirs.qd, atol=1e-12)
    np.testing.assert_allclose(mine.qdd[:, 0], theirs.qdd, atol=1e-12)


def blend_instants(t: np.ndarray, blend: float, duration: float) -> np.ndarray:
    """Samples at the ends of the blends, where q̈ jumps: each side gives its own value."""
    return np.isclose(t, blend) | np.isclose(t, duration - blend)


@pytest.mark.parametrize(("q0", "q1", "duration"), [(0.0, 2.0, 3.0), (1.0, -0.5, 1.7)])
def test_trapezoid_over_a_duration_is_trapezoidal(q0, q1, duration):
    t = np.linspace(0, duration, 61)
    mine = K.trapezoidal([q0], [q1], duration=duration, samples=61)
    theirs = rtb.trapezoidal(q0, q1, t)
    assert theirs.tblend == pytest.approx(duration / 3)
    np.testing.assert_allclose(mine.q[:, 0], theirs.q, atol=1e-12)
    np.testing.assert_allclose(mine.qd[:, 0], theirs.qd, atol=1e-12)
    inner = ~blend_instants(t, duration / 3, duration)
    np.testing.assert_allclose(mine.qdd[inner, 0], theirs.qdd[inner], atol=1e-12)


def test_each_joint_of_a_trapezoid_within_limits_is_trapezoidal_at_its_peak_velocity():
    v, a = np.full(7, 1.2), np.full(7, 3.0)
    mine = K.trapezoidal(Q0, Q1, velocity_limits=v, acceleration_limits=a, samples=301)
    for j in range(7):
        peak = float(np.max(np.abs(mine.qd[:, j]))) * np.sign(Q1[j] - Q0[j])
        theirs = rtb.trapezoidal(Q0[j], Q1[j], mine.t, V=peak)
        np.testing.assert_allclose(mine.q[:, j], theirs.q, atol=1e-12)
        np.testing.assert_allclose(mine.qd[:, j], theirs.qd, atol=1e-12)


def test_via_points_are_mstraj_between_the_first_and_last_blends():
    """The Toolbox's first and last blends last half of ``tacc`` and start (end) on the line
    a whole blend's distance away, so their velocity overshoots the line's; ours last
    ``tacc`` and stay within it. Between them the two agree, ours ``tacc/2`` later (our first
    blend) and the Toolbox's time one step early (it drops each blend's first sample)."""
    via = np.array([[0.0, 0.0, 0.3], [1.0, 0.5, 0.3], [1.5, -0.5, 0.8], [0.5, 0.0, -0.2]])
    dt, tacc, segments = 0.01, 0.4, [2.0, 1.5, 2.5]
    theirs = rtb.mstraj(via[1:], dt, tacc, tsegment=segments, q0=via[0])
    mine = K.via_points(via, durations=segments, blend=tacc, rate=1 / dt)
    assert mine.duration == pytest.approx(sum(segments) + tacc)
    inner = (theirs.t >= tacc / 2 - 1e-9) & (theirs.t <= sum(segments) - tacc / 2 - dt - 1e-9)
    at = np.round((theirs.t[inner] + tacc / 2 + dt) / dt).astype(int)
    assert np.allclose(mine.t[at], theirs.t[inner] + tacc / 2 + dt)
    np.testing.assert_allclose(mine.q[at], theirs.q[inner], atol=1e-12)
    np.testing.assert_allclose(mine.qd[at], theirs.qd[inner], atol=1e-12)
    np.testing.assert_allclose(mine.qdd[at], theirs.qdd[inner], atol=1e-9)


def test_line_poses_are_ctraj(rng):
    """ctraj: the position interpolated, the orientation by unit-quaternion SLERP, the path
    parameter by the default trapezoid."""
    from ..conftest import random_rotation

    for _ in range(5):
        A = K.transform_from(random_rotation(rng), rng.uniform(-1, 1, 3))
        B = K.transform_from(random_rotation(rng), rng.uniform(-1, 1, 3))
        s = K.trapezoidal([0.0], [1.0], duration=1.0, samples=25).q[:, 0]
        theirs = rtb.ctraj(sm.SE3(A, check=False), sm.SE3(B, check=False), 25)
        np.testing.assert_allclose(K.line_poses(A, B, s), np.array(theirs.A), atol=1e-12)
