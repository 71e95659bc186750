"""/v1/ik and /v1/simulate: answers checked by the forward kinematics, and their errors."""

from __future__ import annotations

import time
from types import SimpleNamespace

import numpy as np
import pytest

import kinematics as K
from service.api.convert import goal_poses
from service.settings import Settings

from ..kinematics.test_validation import polar_by_newton
from ..reference import PRINTED_bTe
from .test_errors import only_error

TOOL = {"ypr": [0, 0, np.pi / 10], "origin": [0.2, 0, 0]}


PANDA_LOWER = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]  # Franka's
PANDA_UPPER = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]  # datasheet


def test_ik_answers_are_checked_by_forward_kinematics(client, rng):
    panda = K.get_robot("panda").chain
    Q = rng.uniform(PANDA_LOWER, PANDA_UPPER, size=(20, 7))
    goals = K.transform_wrt_base(panda, Q, "t")
    body = client.post("/v1/ik", json={"robot": "panda", "goals": goals.tolist()}).json()
    assert body["batch"] and all(body["success"]) and body["frame"] == "t"
    rho, e = K.pose_error(K.transform_wrt_base(panda, np.array(body["q"]), "t"), goals)
    assert np.linalg.norm(e, axis=-1).max() <= 1e-6 and np.linalg.norm(rho, axis=-1).max() <= 1e-5
    q = np.array(body["q"])
    assert np.all(q >= PANDA_LOWER) and np.all(q <= PANDA_UPPER)  # the datasheet's limits
    assert all(body["reachable"]) and body["reason"] == [None] * 20


def test_a_goal_printed_at_4_decimals_is_reached_at_its_nearest_rotation(client):
    """The assignment's bTe as printed (format short) is no rotation to 1e-6 (|R Rᵀ - I| is
    1.9e-5): taken as its nearest rotation (the polar factor, by Newton's iteration here),
    reached within the tolerances, and the answer says how far the goal moved."""
    printed = np.array(PRINTED_bTe)
    nearest = polar_by_newton(printed[:3, :3])
    moved = np.linalg.norm(printed[:3, :3] - nearest)
    assert 1e-6 < moved < 1.5e-4
    r = client.post("/v1/ik", json={"robot": "assignment2", "goal": PRINTED_bTe})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["success"] and body["goal_rotation_change"] == pytest.approx(moved, abs=1e-12)
    reached = K.transform_wrt_base(K.assignment_arm().chain, body["q"], "e")
    rho, e = K.pose_error(reached, K.transform_from(nearest, printed[:3, 3]))
    assert np.linalg.norm(e) <= 1e-6 and np.linalg.norm(rho) <= 1e-5
    exact = K.transform_wrt_base(K.assignment_arm().chain, K.assignment_arm().q, "e")
    batch = client.post("/v1/ik", json={"robot": "assignment2",
                                        "goals": [PRINTED_bTe, exact.tolist()]}).json()
    assert batch["goal_rotation_change"] == [pytest.approx(moved, abs=1e-12), 0.0]
    run = client.post("/v1/simulate", json={"robot": "assignment2", "goal": PRINTED_bTe,
                                            "duration": 1}).json()
    assert run["converged"] and run["goal_rotation_change"] == pytest.approx(moved, abs=1e-12)
    quaternion = client.post("/v1/ik", json={"robot": "assignment2", "goal": {
        "position": [0.3, 0.2, 0.5], "quaternion": [1, 0, 0, 0]}}).json()
    assert quaternion["goal_rotation_change"] == 0.0


def test_the_most_goals_a_request_may_give_printed_are_checked_at_once():
    """max_configurations goals, each as printed: one vectorised check (measured 2.2-4.7 s
    under a load of 12 on 2 cores, where judging them one by one took 32-35 s)."""
    request = SimpleNamespace(goals=[PRINTED_bTe] * Settings().max_configurations, goal=None)
    start = time.perf_counter()
    goals = goal_poses(request)
    seconds = time.perf_counter() - start
    assert goals.batch and goals.poses.shape == (Settings().max_configurations, 4, 4)
    assert np.ptp(goals.rotation_changes) == 0 and goals.rotation_changes[0] > 1e-6
    assert seconds < 10, f"{seconds:.2f} s"


def test_a_goal_beyond_printings_rounding_is_refused_at_the_goal(client):
    off = [row[:] for row in PRINTED_bTe]
    off[0][0] += 0.01  # a typo, not rounding
    for body, loc in (({"goal": off}, ["body", "goal"]),
                      ({"goals": [PRINTED_bTe, off]}, ["body", "goals", 1])):
        for path in ("/v1/ik", "/v1/simulate"):
            error = only_error(client.post(path, json={"robot": "assignment2", **body}))
            assert error["loc"] == loc and error["type"] == "improper_rotation", error
            assert "from the nearest rotation" in error["msg"]
            assert "beyond the 0.001 that printed decimals explain" in error["msg"]


def test_an_unreachable_goal_is_reported_as_such(client):
    body = client.post("/v1/ik", json={"robot": "panda",
                                       "goal": {"position": [5, 5, 5]}}).json()
    assert body["success"] is False and body["reachable"] is False
    assert "reaches at most" in body["reason"]
    assert body["position_error"] > 7  # the closest pose found is still 7+ m short


def test_several_solutions_are_distinct_and_verified(client):
    robot = K.get_robot("ur5")
    goal = K.transform_wrt_base(robot.chain, robot.q, "e")
    body = client.post("/v1/ik", json={"robot": "ur5", "goal": goal.tolist(),
                                       "q0": robot.q.tolist(), "solutions": 3}).json()
    solutions = np.array(body["solutions"])
    assert body["success"] and solutions.shape == (3, 6)
    for q in solutions:
        rho, e = K.pose_error(K.transform_wrt_base(robot.chain, q, "e"), goal)
        assert np.linalg.norm(e) <= 1e-6 and np.linalg.norm(rho) <= 1e-5
    assert min(np.abs(a - b).max() for i, a in enumerate(solutions)
               for b in solutions[:i]) > 1e-3
    np.testing.assert_allclose(body["q"], robot.q, atol=1e-3)  # q0 itself is nearest


def test_ik_bad_input_is_named(client):
    goal = K.transform_wrt_base(K.get_robot("panda").chain, K.get_robot("panda").q, "e")
    cases = [
        ({"limits": [PANDA_UPPER, PANDA_LOWER]}, ["body", "limits"], "lower ≤ upper"),
        ({"limits": [[-4.0] * 7, PANDA_UPPER]}, ["body", "limits"], "outside the robot's own"),
        ({"mask": [0] * 6}, ["body", "mask"], "not all zero"),
        ({"solutions": 17}, ["body", "solutions"], "less than or equal to 16"),
        ({"goals": [goal.tolist()] * 2, "goal": None, "solutions": 2}, ["body", "solutions"],
         "one goal"),
    ]
    for extra, loc, words in cases:
        body = {"robot": "panda", "goal": goal.tolist(), **extra}
        body = {k: v for k, v in body.items() if v is not None}
        r = client.post("/v1/ik", json=body)
        assert r.status_code == 422, (extra, r.text)
        detail = r.json()["detail"][0]
        assert detail["loc"][:2] == loc and words in detail["msg"], (extra, detail)
    bent = goal.copy()
    bent[0, 0] = 2.0
    r = client.post("/v1/ik", json={"robot": "panda", "goal": bent.tolist()})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:2] == ["body", "goal"]


def test_ik_with_the_course_tool_and_a_position_only_goal(client):
    arm = K.with_tool(K.assignment_arm().chain, ypr=TOOL["ypr"], origin=TOOL["origin"])
    body = client.post("/v1/ik", json={"robot": "assignment2", "tool": TOOL,
                                       "goal": {"position": [0.5, 0.3, 0.4]},
                                       "mask": [0, 0, 0, 1, 1, 1]}).json()
    assert body["success"] is True and body["frame"] == "t"
    np.testing.assert_allclose(K.transform_wrt_base(arm, body["q"], "t")[:3, 3],
                               [0.5, 0.3, 0.4], atol=1e-6)


def test_simulation_reaches_a_reachable_goal(client):
    robot = K.assignment_arm()
    arm = K.with_tool(robot.chain, ypr=TOOL["ypr"], origin=TOOL["origin"])
    goal = K.transform_wrt_base(arm, robot.q + np.array([0.3, -0.2, 0.1, 0.2, 0.3, 0.02, -0.2]),
                                "t")
    body = client.post("/v1/simulate", json={"robot": "assignment2", "tool": TOOL,
                                             "goal": goal.tolist(), "k_a": 2, "k_l": 2,
                                             "duration": 20}).json()
    assert body["converged"] is True and body["clamped"] == []
    final = K.transform_wrt_base(arm, body["q"][-1], "t")
    rho, e = K.pose_error(final, goal)
    assert np.linalg.norm(e) <= 1e-4 and np.linalg.norm(rho) <= 1e-3
    assert len(body["t"]) == len(body["q"]) == len(body["linear_error"]) == body["steps"] + 1
    np.testing.assert_allclose(body["position"][-1], final[:3, 3], atol=1e-12)


def test_motion_errors_are_located(client):
    error = only_error(client.post("/v1/ik", json={"robot": "panda", "goal": {
        "position": [0.4, 0.1, 0.5], "quaternion": [1, 1, 0, 0]}}))
    assert error["loc"] == ["body", "goal", "quaternion"] and error["type"] == "quaternion_norm"
    error = only_error(client.post("/v1/ik", json={"robot": "panda"}))
    assert "goal" in error["msg"]
    chain = K.chain_to_dict(K.assignment_arm().chain)
    error = only_error(client.post("/v1/simulate", json={"chain": chain, "goal": np.eye(4)
                                                        .tolist()}))
    assert error["loc"] == ["body", "q0"]
    error = only_error(client.post("/v1/simulate", json={"robot": "assignment2",
                                                        "goal": np.eye(4).tolist(),
                                                        "dt": 1e-6, "duration": 3600}))
    assert error["type"] == "response_too_large"
    error = only_error(client.post("/v1/ik", json={"robot": "panda", "goal": np.eye(4).tolist(),
                                                  "mask": [0] * 6}))
    assert error["loc"] == ["body", "mask"]


def test_a_vanishing_time_step_is_a_422_not_an_overflow(client):
    """dt = 5e-324 made ceil(duration / dt) overflow (a 500): now the step's range is named."""
    for dt in (5e-324, 1e-300, 0.0):
        r = client.post("/v1/simulate", json={"robot": "assignment2", "duration": 1, "dt": dt,
                                              "goal": {"position": [0.5, 0, 0.5]}})
        assert r.status_code == 422, (dt, r.text)
        detail = r.json()["detail"][0]
        assert detail["loc"] == ["body", "dt"] and "greater than or equal to" in detail["msg"]
        assert len(detail["msg"]) < 100  # no 300-digit number


def test_a_simulation_that_diverges_is_a_422_at_dt_not_null(client):
    """One prismatic joint along x, k_l dt = 1000: each Euler step multiplies the error by
    -999, past float64 within 110 steps; the answer held null (infinity, NaN) with a 200."""
    slide = [[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]]  # z of frame 1 along x
    chain = {"links": [{"transform": slide, "joint": "prismatic"},
                       {"transform": np.eye(4).tolist(), "joint": "fixed"}]}
    error = only_error(client.post("/v1/simulate", json={
        "chain": chain, "q0": [0.0], "goal": {"position": [1.0, 0.0, 0.0]}, "k_l": 1000,
        "dt": 1, "duration": 200}))
    assert error["loc"] == ["body", "dt"] and "k_l dt = 1000" in error["msg"], error
    assert "the simulation diverges at t = " in error["msg"]


def test_goal_errors_are_at_the_goals_own_fields(client):
    """A union's errors name the field of the member the input looks like, without the
    members' schema names; a goal so far away that results would overflow is refused there."""
    cases = [({"position": [1, 2]}, ["body", "goal", "position"], "at least 3 items"),
             ([[1, 0, 0, 0], [0, 1, 0]], ["body", "goal", 1], "at least 4 items"),
             ({"position": [1e200, 0, 0]}, ["body", "goal", "position"], "overflow")]
    for goal, loc, words in cases:
        r = client.post("/v1/ik", json={"robot": "panda", "goal": goal})
        assert r.status_code == 422, r.text
        details = r.json()["detail"]
        assert len(details) == 1 and details[0]["loc"] == loc and words in details[0]["msg"]
    r = client.post("/v1/chain", json={"chain": {"mjcf": "<mujoco/>",
                                                 "base_pose": {"position": [1]}}})
    assert r.json()["detail"][0]["loc"] == ["body", "chain", "base_pose", "position"]


def test_simulate_in_degrees_converts_the_velocity_limits_too(client):
    """The same motion asked in radians and in degrees (q0, limits in deg/s for the revolute
    joints, m/s for the prismatic one) is the same motion; and each commanded rate keeps
    within its limit (the limits are small enough to bind)."""
    arm = K.assignment_arm().chain
    revolute = arm.revolute_mask
    q0 = np.array([0.3, -0.4, 0.2, -0.5, 0.1, 0.1, 0.2])
    speeds = np.array([0.05, 0.05, 0.05, 0.05, 0.05, 0.01, 0.05])  # rad/s, m/s
    common = {"robot": "assignment2", "goal": {"position": [0.4, 0.1, 0.5]}, "dt": 0.01,
              "duration": 0.1}
    radians = client.post("/v1/simulate", json={**common, "q0": q0.tolist(),
                                                 "velocity_limits": speeds.tolist()})
    degrees = client.post("/v1/simulate", json={
        **common, "degrees": True, "q0": np.where(revolute, np.rad2deg(q0), q0).tolist(),
        "velocity_limits": np.where(revolute, np.rad2deg(speeds), speeds).tolist()})
    assert radians.status_code == 200 and degrees.status_code == 200, degrees.text
    qdot = np.array(radians.json()["qdot"])
    assert np.all(np.abs(qdot) <= speeds + 1e-12)
    assert np.isclose(np.abs(qdot).max(axis=0), speeds, rtol=1e-9).any()  # the limit binds
    np.testing.assert_allclose(degrees.json()["qdot"], qdot, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(degrees.json()["q"], radians.json()["q"], rtol=1e-9, atol=1e-12)
    wrong = client.post("/v1/simulate", json={**common, "q0": q0.tolist(),
                                              "velocity_limits": [0.1] * 6})
    assert only_error(wrong)["loc"] == ["body", "velocity_limits"]


def test_ik_limits_in_degrees_are_the_same_limits_in_radians(client):
    """Joint position limits given in degrees (revolute joints; metres for the prismatic one)
    bind as the same limits in radians, converted here by numpy: the same solution, within
    them."""
    arm = K.assignment_arm().chain
    revolute = arm.revolute_mask
    lower = np.array([-0.5, -0.5, -0.5, -0.5, -0.5, 0.0, -0.5])
    upper = np.array([0.5, 0.5, 0.5, 0.5, 0.5, 0.2, 0.5])
    goal = K.transform_wrt_base(arm, np.array([0.2, -0.3, 0.1, 0.4, -0.2, 0.1, 0.3]), "e")
    common = {"robot": "assignment2", "goal": goal.tolist(), "seed": 3}
    radians = client.post("/v1/ik", json={**common, "limits": [lower.tolist(), upper.tolist()]})
    degrees = client.post("/v1/ik", json={**common, "degrees": True, "limits": [
        np.where(revolute, np.rad2deg(lower), lower).tolist(),
        np.where(revolute, np.rad2deg(upper), upper).tolist()]})
    assert radians.status_code == 200 and degrees.status_code == 200, degrees.text
    assert radians.json()["success"] and degrees.json()["success"]
    q = np.array(degrees.json()["q"])
    assert np.all(q >= lower - 1e-9) and np.all(q <= upper + 1e-9)
    np.testing.assert_allclose(q, radians.json()["q"], rtol=0, atol=1e-9)
