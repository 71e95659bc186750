"""Joint trajectories against hand-derived cases (boundary conditions, the trapezoid's peak
velocity and blend times, the quintic's peaks), finite differences and integrals between
q, q̇ and q̈, and the limit checks on hand-made samples. The Robotics Toolbox on the same
inputs: tests/kinematics/test_trajectory_toolbox.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kinematics as K


def integrated(trajectory: K.Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """q and q̇ rebuilt from q̇ and q̈ by the trapezoidal rule: an integral, not the formula."""
    t = trajectory.t[:, None]
    dt = np.diff(t, axis=0)
    q = trajectory.q[0] + np.vstack([[0.0] * trajectory.q.shape[1], np.cumsum(
        dt * (trajectory.qd[1:] + trajectory.qd[:-1]) / 2, axis=0)])
    qd = trajectory.qd[0] + np.vstack([[0.0] * trajectory.q.shape[1], np.cumsum(
        dt * (trajectory.qdd[1:] + trajectory.qdd[:-1]) / 2, axis=0)])
    return q, qd


def assert_consistent(trajectory: K.Trajectory, atol: float) -> None:
    """q̇ is q's derivative and q̈ is q̇'s: central differences at the inner samples, and
    the integrals of q̇ and q̈ from the start (through a jump of q̈ the trapezoidal rule is
    off by up to a step times the jump, near each jump, and so are central differences)."""
    t, q, qd, qdd = trajectory.t, trajectory.q, trajectory.qd, trajectory.qdd
    q_int, qd_int = integrated(trajectory)
    np.testing.assert_allclose(q_int, q, atol=atol)
    kinks = atol + 4 * np.diff(t).max() * np.abs(np.diff(qdd, axis=0)).max()
    np.testing.assert_allclose(qd_int, qd, atol=kinks)
    np.testing.assert_allclose(np.gradient(q, t, axis=0)[1:-1], qd[1:-1], atol=kinks)


Q0 = np.array([0.1, -0.5, 0.3, -2.0, 0.2, 1.5, 0.7])
Q1 = np.array([1.0, 0.2, -0.4, -1.0, 0.8, 2.5, -0.3])


def test_quintic_meets_its_six_boundary_conditions(rng):
    qd0, qd1, qdd0, qdd1 = (rng.uniform(-1, 1, 7) for _ in range(4))
    path = K.quintic(Q0, Q1, duration=2.5, qd0=qd0, qd1=qd1, qdd0=qdd0, qdd1=qdd1, samples=7)
    for got, want in [(path.q[0], Q0), (path.q[-1], Q1), (path.qd[0], qd0),
                      (path.qd[-1], qd1), (path.qdd[0], qdd0), (path.qdd[-1], qdd1)]:
        np.testing.assert_allclose(got, want, atol=1e-12)
    assert path.t[0] == 0 and path.t[-1] == 2.5 and path.duration == 2.5
    assert path.q.shape == path.qd.shape == path.qdd.shape == (7, 7)


def test_rest_to_rest_quintic_by_hand():
    """s = 10τ³ − 15τ⁴ + 6τ⁵: half way at T/2, where ṡ peaks at 15/8 / T; |s̈| peaks at
    10/√3 / T² at τ = (3 ± √3) / 6."""
    T = 2.0
    path = K.quintic([0.0, 1.0], [2.0, -1.0], duration=T, samples=3)
    np.testing.assert_allclose(path.q[1], [1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(path.qd[1], [15 / 8 * 2 / T, -15 / 8 * 2 / T], atol=1e-14)
    one = K.quintic([0.0], [1.0], duration=T, rate=1e5)
    assert abs(one.qdd[:, 0]).max() == pytest.approx(10 / math.sqrt(3) / T**2, rel=1e-8)
    assert one.t[np.argmax(one.qdd[:, 0])] == pytest.approx((3 - math.sqrt(3)) / 6 * T,
                                                            abs=1e-5)


def test_quintic_timed_by_limits_reaches_one_of_them():
    v, a = np.full(7, 1.0), np.full(7, 3.0)
    path = K.quintic(Q0, Q1, velocity_limits=v, acceleration_limits=a, rate=10_000)
    delta = np.abs(Q1 - Q0).max()  # 1.0 (joints 3, 5 and 6)
    T = max(15 / 8 * delta / 1.0, math.sqrt(10 / math.sqrt(3) * delta / 3.0))
    assert path.duration == pytest.approx(T, rel=1e-12)
    assert abs(path.qd).max() == pytest.approx(1.0, rel=1e-6)  # the velocity binds
    assert np.all(abs(path.qdd).max(axis=0) <= a)
    np.testing.assert_allclose(path.q[-1], Q1, atol=1e-12)


def test_trapezoid_over_a_duration_by_hand():
    """0 → 2 in 3 s: blends of 1 s, peak velocity 1.5 · 2 / 3 = 1, acceleration 1."""
    path = K.trapezoidal([0.0], [2.0], duration=3.0, samples=13)  # every 0.25 s
    by_hand = {0.5: (0.125, 0.5, 1.0), 1.5: (1.0, 1.0, 0.0), 2.75: (2 - 0.03125, 0.25, -1.0)}
    for t, (q, qd, qdd) in by_hand.items():
        i = round(t / 0.25)
        assert path.t[i] == t
        assert (path.q[i, 0], path.qd[i, 0], path.qdd[i, 0]) == pytest.approx((q, qd, qdd))
    assert path.q[-1, 0] == 2.0 and path.qd[-1, 0] == 0.0


def test_trapezoid_within_limits_is_phase_synchronised_and_time_optimal():
    """Δq = (2, −1), v = (1, 1), a = (2, 2): the path parameter may go at 1/2 and accelerate
    at 1, so the blends last 0.5 s and the whole 1/0.5 + 0.5 = 2.5 s; joint 0 reaches both
    its limits, joint 1 half of them; both arrive together, on the straight line."""
    path = K.trapezoidal([0.0, 1.0], [2.0, 0.0], velocity_limits=[1.0, 1.0],
                         acceleration_limits=[2.0, 2.0], rate=1000)
    assert path.duration == pytest.approx(2.5)
    np.testing.assert_allclose(abs(path.qd).max(axis=0), [1.0, 0.5])
    np.testing.assert_allclose(abs(path.qdd).max(axis=0), [2.0, 1.0])
    np.testing.assert_allclose(path.q[-1], [2.0, 0.0], atol=1e-15)
    np.testing.assert_allclose((path.q[:, 0] - 0.0) / 2, (path.q[:, 1] - 1.0) / -1, atol=1e-15)
    assert path.t[-1] == 2.5 and np.allclose(np.diff(path.t), 1e-3)


def test_trapezoid_becomes_a_triangle_when_the_top_speed_is_not_reached():
    path = K.trapezoidal([0.0], [1.0], velocity_limits=[10.0], acceleration_limits=[1.0],
                         samples=201)
    assert path.duration == pytest.approx(2.0)  # 2 √(Δq / a)
    assert abs(path.qd).max() == pytest.approx(1.0)
    assert path.q[100, 0] == pytest.approx(0.5)


@pytest.mark.parametrize("make", [
    lambda: K.quintic(Q0, Q1, duration=2.0, qd0=np.full(7, 0.3), rate=2000),
    lambda: K.trapezoidal(Q0, Q1, duration=2.0, rate=2000),
    lambda: K.trapezoidal(Q0, Q1, velocity_limits=np.full(7, 0.8),
                          acceleration_limits=np.full(7, 2.0), rate=2000),
    lambda: K.via_points([Q0, Q1, Q0 + 0.5, Q1], durations=[1.0, 1.5, 1.0], blend=0.3,
                         rate=2000),
    lambda: K.via_points([Q0, Q1, Q0], velocity_limits=np.full(7, 1.0),
                         acceleration_limits=np.full(7, 4.0), rate=2000),
], ids=["quintic", "trapezoid", "trapezoid-limits", "via", "via-limits"])
def test_velocities_and_accelerations_are_the_derivatives(make):
    assert_consistent(make(), atol=2e-5)


def test_via_points_by_hand():
    """Through 0 → 1 → 1 (1 s each) with blends of 0.4 s: the line 0 → 1 at 1 rad/s, a blend
    from 1 to 0 rad/s at the middle point whose q̈ peaks at 1.5 · 1 / 0.4 and passes
    3/32 · 0.4 · 1 rad inside the corner; at rest at both ends; 2 s plus half of each end's
    blend."""
    path = K.via_points([[0.0], [1.0], [1.0]], durations=[1.0, 1.0], blend=0.4, rate=1000)
    assert path.duration == pytest.approx(2.4)
    t = path.t
    line = (t > 0.4 + 1e-9) & (t < 1.0)  # the first line: from 0.4 s (the first blend) on
    np.testing.assert_allclose(path.qd[line, 0], 1.0)
    np.testing.assert_allclose(path.q[line, 0], t[line] - 0.2, atol=1e-12)
    corner = int(np.argmin(abs(t - 1.2)))  # the middle point, 0.2 s late (the first blend)
    assert path.q[corner, 0] == pytest.approx(1.0 - 3 / 32 * 0.4 * 1.0)
    assert abs(path.qdd[:, 0]).max() == pytest.approx(1.5 / 0.4, rel=1e-5)
    assert path.q[0, 0] == 0.0 and path.qd[0, 0] == 0.0 and path.qd[-1, 0] == 0.0
    assert path.q[-1, 0] == pytest.approx(1.0)


def test_via_points_within_limits():
    v, a = np.array([1.0, 0.5]), np.array([2.0, 2.0])
    points = [[0.0, 0.0], [1.0, 0.2], [0.5, 1.0], [1.5, 1.0]]
    path = K.via_points(points, velocity_limits=v, acceleration_limits=a, rate=5000)
    assert np.all(abs(path.qd).max(axis=0) <= v * (1 + 1e-12))
    assert np.all(abs(path.qdd).max(axis=0) <= a * (1 + 1e-9))
    assert abs(path.qd[:, 1]).max() == pytest.approx(0.5)  # segment 2's slowest joint
    np.testing.assert_allclose(path.q[-1], points[-1], atol=1e-12)


def test_sampling_at_a_rate_ends_at_the_duration():
    path = K.quintic([0.0], [1.0], duration=1.05, rate=10)
    np.testing.assert_allclose(path.t, [*np.arange(11) / 10, 1.05], atol=1e-15)
    assert K.sample_times(0.3, rate=10)[-1] == 0.3 and len(K.sample_times(0.3, rate=10)) == 4


def test_no_motion_is_one_sample():
    path = K.trapezoidal([0.5, 0.5], [0.5, 0.5], velocity_limits=[1, 1],
                         acceleration_limits=[1, 1])
    assert path.duration == 0 and path.q.tolist() == [[0.5, 0.5]] and path.t.tolist() == [0.0]


@pytest.mark.parametrize(("call", "location"), [
    (lambda: K.quintic([0.0], [1.0]), ("duration",)),
    (lambda: K.quintic([0.0], [1.0], duration=1.0, velocity_limits=[1.0]), ("duration",)),
    (lambda: K.quintic([0.0], [1.0], velocity_limits=[1.0]), ("acceleration_limits",)),
    (lambda: K.quintic([0.0], [1.0], duration=-1.0), ("duration",)),
    (lambda: K.quintic([0.0], [1.0], duration=math.nan), ("duration",)),
    (lambda: K.quintic([0.0], [1.0, 2.0], duration=1.0), ("q1",)),
    (lambda: K.quintic([0.0], [1.0], duration=1.0, qd0=[1.0, 2.0]), ("qd0",)),
    (lambda: K.quintic([0.0], [1.0], velocity_limits=[1.0], acceleration_limits=[1.0],
                       qd0=[0.5]), ("duration",)),
    (lambda: K.trapezoidal([0.0, 0.0], [1.0, 1.0], velocity_limits=[1.0, -1.0],
                           acceleration_limits=[1.0, 1.0]), ("velocity_limits", 1)),
    (lambda: K.trapezoidal([0.0], [1.0], velocity_limits=[1.0],
                           acceleration_limits=[math.inf]), ("acceleration_limits",)),
    (lambda: K.quintic([0.0], [1.0], velocity_limits=[math.inf],
                       acceleration_limits=[math.inf]), ("velocity_limits",)),
    (lambda: K.via_points([[0.0, 0.0], [1.0, 0.0]], velocity_limits=[math.inf, 1.0],
                          blend=0.1), ("velocity_limits",)),
    (lambda: K.trapezoidal([0.0], [1.0], duration=1.0, samples=1), ("samples",)),
    (lambda: K.trapezoidal([0.0], [1.0], duration=1.0, rate=0.0), ("rate",)),
    (lambda: K.trapezoidal([0.0], [1.0], duration=1.0, samples=5, rate=5.0), ("rate",)),
    (lambda: K.via_points([[0.0]], durations=[], blend=0.1), ("points",)),
    (lambda: K.via_points([[0.0], [math.nan]], durations=[1.0], blend=0.1), ("points", 1, 0)),
    (lambda: K.via_points([[0.0], [1.0]], blend=0.1), ("durations",)),
    (lambda: K.via_points([[0.0], [1.0]], durations=[1.0]), ("blend",)),
    (lambda: K.via_points([[0.0], [1.0], [0.0]], durations=[1.0, 0.2], blend=0.5),
     ("durations", 1)),
], ids=lambda value: "" if callable(value) else "-".join(map(str, value)))
def test_bad_arguments_are_located(call, location):
    with pytest.raises(K.ArgumentError) as caught:
        call()
    assert caught.value.location == location, str(caught.value)


# --- limit checks ---------------------------------------------------------------------


def hand_made(q, qd=None, qdd=None, dt=0.5) -> K.Trajectory:
    q = np.asarray(q, dtype=float)
    zero = np.zeros_like(q)
    return K.Trajectory(t=np.arange(len(q)) * dt, q=q, qd=zero if qd is None else np.asarray(qd),
                        qdd=zero if qdd is None else np.asarray(qdd), duration=dt * (len(q) - 1))


PANDA = K.get_robot("panda")


def test_the_first_violation_is_located():
    """Panda: joint 4's upper limit is −0.0698 rad; joint 1's velocity limit 2.175 rad/s."""
    q = np.tile(PANDA.q, (4, 1))
    qd = np.zeros((4, 7))
    q[3, 3] = -0.05  # sample 3: past joint 4's upper limit
    qd[2, 0] = -2.2  # sample 2: faster than 2.175 rad/s
    found = K.check_limits(PANDA.chain, hand_made(q, qd))
    assert found == K.Violation(index=2, t=1.0, joint=0, joint_name="1", quantity="velocity",
                                value=-2.2, limit=-2.175)
    qd[2, 0] = 0.0
    found = K.check_limits(PANDA.chain, hand_made(q, qd))
    assert (found.index, found.joint, found.quantity, found.value, found.limit) == (
        3, 3, "position", -0.05, -0.0698)
    assert "joint 4 position -0.05 passes its limit -0.0698 at sample 3" in found.message()


def test_within_one_sample_position_comes_first_then_the_first_joint():
    q = np.tile(PANDA.q, (2, 1))
    qd, qdd = np.zeros((2, 7)), np.zeros((2, 7))
    q[1, 6], qd[1, 0], qdd[1, 0] = 3.0, 3.0, 100.0
    found = K.check_limits(PANDA.chain, hand_made(q, qd, qdd), acceleration_limits=[10] * 7)
    assert (found.index, found.quantity, found.joint) == (1, "position", 6)
    q[1, 6] = 0.0
    found = K.check_limits(PANDA.chain, hand_made(q, qd, qdd), acceleration_limits=[10] * 7)
    assert (found.quantity, found.joint, found.limit) == ("velocity", 0, 2.175)
    found = K.check_limits(PANDA.chain, hand_made(q, qdd=qdd), acceleration_limits=[10] * 7)
    assert (found.quantity, found.value, found.limit) == ("acceleration", 100.0, 10.0)
    assert K.check_limits(PANDA.chain, hand_made(q, qdd=qdd)) is None  # no acceleration limits


def test_a_trapezoid_planned_within_the_panda_limits_passes_and_a_faster_one_fails_where_expected():
    v = K.joint_velocity_limits(PANDA.chain)
    goal = PANDA.q + np.array([1.0, 0.5, -1.0, 0.5, 1.0, 0.5, 1.0])
    a = np.full(7, 5.0)
    path = K.trapezoidal(PANDA.q, goal, velocity_limits=v, acceleration_limits=a, rate=1000)
    assert K.check_limits(PANDA.chain, path, acceleration_limits=a) is None
    fast = K.trapezoidal(PANDA.q, goal, duration=path.duration / 2, samples=1001)
    found = K.check_limits(PANDA.chain, fast)
    # joint 1, 3, 5 or 7 (1 rad) passes first, at ṡ |Δq| = a t > v: the first of them
    T = fast.duration
    accel = 4.5 / T**2  # the path parameter's (blends of T/3)
    first_time = min(v[j] / (accel * 1.0) for j in (0, 2, 4, 6))
    assert found.quantity == "velocity" and found.joint == 0  # 2.175 rad/s, the lowest of them
    assert fast.t[found.index - 1] <= first_time < fast.t[found.index]


def test_bad_limits_are_located():
    with pytest.raises(K.ArgumentError) as caught:
        K.check_limits(PANDA.chain, hand_made(np.tile(PANDA.q, (2, 1))),
                       acceleration_limits=[1.0] * 6)
    assert caught.value.location == ("acceleration_limits",)
    with pytest.raises(K.ArgumentError) as caught:
        K.check_limits(PANDA.chain, hand_made([[0.0, 1.0]]))
    assert caught.value.location == ("trajectory",)
