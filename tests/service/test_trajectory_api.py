"""/v1/trajectory: joint answers against the trapezoid and quintic by hand, via points,
Cartesian lines checked by the forward kinematics, the first limit violation, errors at
their fields, and the largest requests within the limits, bounded."""

from __future__ import annotations

import time

import numpy as np
import pytest

import kinematics as K

from .test_errors import only_error

PANDA = K.get_robot("panda")
GOAL_Q = [0.5, -0.3, 0.2, -2.0, 0.1, 1.8, 0.5]


def post(client, **body):
    return client.post("/v1/trajectory", json=body)


def test_a_trapezoid_by_hand(client):
    """Joint 1 of an inline 1-joint chain, 0 → 2 rad in 3 s: blends of 1 s, 1 rad/s."""
    chain = {"links": [{"transform": np.eye(4).tolist(), "joint": "revolute"}]}
    body = post(client, chain=chain, q0=[0.0], q1=[2.0], law="trapezoidal", duration=3.0,
                samples=7).json()
    assert body["t"] == [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0] and body["duration"] == 3.0
    np.testing.assert_allclose(np.array(body["q"])[:, 0], [0, 0.125, 0.5, 1.0, 1.5, 1.875, 2])
    np.testing.assert_allclose(np.array(body["qd"])[:, 0], [0, 0.5, 1.0, 1.0, 1.0, 0.5, 0])
    assert body["violation"] is None and body["space"] == "joint"


def test_a_quintic_from_the_robots_q_meets_its_ends(client):
    body = post(client, robot="panda", q1=GOAL_Q, duration=2.0, samples=11).json()
    q, qd, qdd = (np.array(body[k]) for k in ("q", "qd", "qdd"))
    np.testing.assert_allclose(q[0], PANDA.q, atol=1e-15)
    np.testing.assert_allclose(q[-1], GOAL_Q, atol=1e-12)
    np.testing.assert_allclose(q[5], (PANDA.q + np.array(GOAL_Q)) / 2, atol=1e-12)
    assert np.abs(qd[[0, -1]]).max() < 1e-12 and np.abs(qdd[[0, -1]]).max() < 1e-12
    assert body["joints"] == list(PANDA.chain.joint_names)


def test_timed_by_the_panda_velocity_limits_and_given_accelerations(client):
    body = post(client, robot="panda", q1=GOAL_Q, law="trapezoidal",
                acceleration_limits=[5.0] * 7, rate=1000).json()
    qd, qdd = np.array(body["qd"]), np.array(body["qdd"])
    v = K.joint_velocity_limits(PANDA.chain)
    assert np.all(np.abs(qd).max(axis=0) <= v + 1e-12) and np.abs(qdd).max() <= 5 + 1e-12
    assert np.isclose(np.abs(qdd).max(), 5.0) or np.any(np.isclose(np.abs(qd).max(0), v))
    assert body["violation"] is None
    assert body["t"][-1] == body["duration"] and len(body["t"]) == int(body["duration"] * 1000) + 2


def test_too_fast_is_located(client):
    body = post(client, robot="panda", q1=GOAL_Q, duration=0.2, samples=21).json()
    violation = body["violation"]
    assert violation["quantity"] == "velocity" and violation["joint"] == "1"  # 0.5 rad, the most
    qd = np.array(body["qd"])
    first = int(np.argmax(np.abs(qd).max(axis=1) > 2.175))  # the first sample past 2.175
    assert violation["index"] == first and violation["t"] == body["t"][first]
    assert abs(violation["limit"]) == 2.175 and "passes its limit" in violation["message"]


def test_acceleration_limits_given_are_checked(client):
    body = post(client, robot="panda", q1=GOAL_Q, duration=2.0, samples=101,
                acceleration_limits=[0.1] * 7).json()
    assert body["violation"]["quantity"] == "acceleration"


def test_via_points_in_degrees(client):
    via = [[0, 40, -140, 0, 40, 0], [30, 35, -120, 10, 35, 0], [60, 40, -140, 0, 40, 0]]
    body = post(client, robot="puma560", via=via, durations=[1.0, 1.0], blend=0.3,
                samples=47, degrees=True).json()
    q = np.array(body["q"])
    np.testing.assert_allclose(q[0], np.deg2rad(via[0]), atol=1e-12)
    np.testing.assert_allclose(q[-1], np.deg2rad(via[-1]), atol=1e-12)
    assert body["duration"] == pytest.approx(2.3)
    library = K.via_points(np.deg2rad(via), durations=[1.0, 1.0], blend=0.3, samples=47)
    np.testing.assert_allclose(q, library.q, atol=1e-12)  # the operation passes it on


def test_a_cartesian_line_is_on_the_line(client):
    start = K.transform_wrt_base(PANDA.chain, PANDA.q, "t")
    end = start.copy()
    end[:3, 3] += [0.1, 0.15, -0.1]
    body = post(client, robot="panda", space="cartesian", start=start.tolist(),
                end=end.tolist(), duration=2.0, samples=200).json()
    assert body["failure"] is None and body["frame"] == "t"
    reached = K.transform_wrt_base(PANDA.chain, np.array(body["q"]), "t")
    s = np.array(body["s"])
    np.testing.assert_allclose(reached[:, :3, 3], start[:3, 3] + s[:, None] * [0.1, 0.15, -0.1],
                               atol=2e-6)
    np.testing.assert_allclose(reached[:, :3, :3], np.broadcast_to(start[:3, :3], (200, 3, 3)),
                               atol=2e-5)


def test_a_cartesian_line_out_of_reach_answers_the_part_before(client):
    start = K.transform_wrt_base(PANDA.chain, PANDA.q, "t")
    body = post(client, robot="panda", space="cartesian", start=start.tolist(),
                end={"position": [3.0, 0.0, 0.5]}, duration=2.0, samples=100,
                jump_threshold=3.0).json()
    failure = body["failure"]
    assert failure["reason"] in ("unreachable", "limit", "singularity"), failure
    assert len(body["q"]) == failure["index"] == len(body["t"]) and failure["index"] > 0
    assert failure["t"] == pytest.approx(2.0 * failure["index"] / 99)


@pytest.mark.parametrize(("extra", "loc", "words"), [
    ({"space": "cartesian"}, ["body", "q1"], "goes with space 'joint'"),
    ({"via": [GOAL_Q, GOAL_Q]}, ["body", "via"], "not both"),
    ({"q1": None}, ["body", "q1"], "give q1"),
    ({"samples": 10, "rate": 10}, ["body", "rate"], "not both"),
    ({"duration": None}, ["body", "duration"], "limits to time"),
    ({"duration": -1}, ["body", "duration"], "greater than 0"),
    ({"duration": 3601}, ["body", "duration"], "less than or equal to 3600"),
    ({"samples": 1}, ["body", "samples"], "greater than or equal to 2"),
    ({"samples": 100_001}, ["body", "samples"], "less than or equal to 100000"),
    ({"rate": 20_000}, ["body", "rate"], "less than or equal to 10000"),
    ({"duration": 1001, "rate": 100}, ["body", "rate"], "KINEMATICS_MAX_CONFIGURATIONS"),
    ({"q1": [0.1] * 6}, ["body", "q1"], "7"),
    ({"law": "trapezoidal", "qd0": [0.1] * 7}, ["body", "qd0"], "quintic"),
    ({"law": "cubic"}, ["body", "law"], "'quintic' or 'trapezoidal'"),
    ({"acceleration_limits": [1.0] * 6}, ["body", "acceleration_limits"], "7 values"),
    ({"acceleration_limits": [-1.0] * 7}, ["body", "acceleration_limits", 0], "greater than"),
    ({"limits": [[-4.0] * 7, [4.0] * 7]}, ["body", "limits"], "outside the robot's own"),
    ({"velocity_limits": [1.0] * 7, "duration": None}, ["body", "duration"], "limits"),
])
def test_bad_input_is_named(client, extra, loc, words):
    body = {"robot": "panda", "q1": GOAL_Q, "duration": 1.0, **extra}
    body = {k: v for k, v in body.items() if v is not None}
    error = only_error(post(client, **body))
    assert error["loc"][:len(loc)] == loc and words in error["msg"], error


@pytest.mark.parametrize(("extra", "loc", "words"), [
    ({"start": None}, ["body", "start"], "needs start"),
    ({"duration": None}, ["body", "duration"], "needs duration"),
    ({"blend": 0.2}, ["body", "blend"], "goes with space 'joint'"),
    ({"start": {"position": [0, 0, 0], "quaternion": [2, 0, 0, 0]}}, ["body", "start"],
     "quaternion"),
    ({"end": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}, ["body", "end"],
     "rotation"),
    ({"frame": "nope"}, ["body", "frame"], "unknown frame"),
    ({"jump_threshold": 0}, ["body", "jump_threshold"], "greater than 0"),
    ({"q0": [0.0] * 3}, ["body", "q0"], "7"),
])
def test_bad_cartesian_input_is_named(client, extra, loc, words):
    body = {"robot": "panda", "space": "cartesian", "start": {"position": [0.3, 0, 0.5]},
            "end": {"position": [0.4, 0, 0.5]}, "duration": 1.0, **extra}
    body = {k: v for k, v in body.items() if v is not None}
    error = only_error(post(client, **body))
    assert error["loc"][:len(loc)] == loc and words.lower() in error["msg"].lower(), error


def test_an_inline_chain_needs_q0(client):
    chain = {"links": [{"transform": np.eye(4).tolist()}]}
    error = only_error(post(client, chain=chain, q1=[1.0], duration=1.0))
    assert error["loc"] == ["body", "q0"]


def test_the_largest_requests_within_the_limits_are_bounded(client):
    """At the limits: 100,000 samples of a 7-joint quintic, 1,000 via points, and a Panda
    line of 100,000 samples (IK at each): each answered (47 MB of JSON) well within the
    request timeout (30 s; measured on two loaded cores: 1-10 s), and a larger one refused
    before any work."""
    cases = {
        "quintic": ({"robot": "panda", "q1": GOAL_Q, "duration": 3600, "samples": 100_000},
                    20.0),
        "via": ({"robot": "panda", "via": [PANDA.q.tolist(), GOAL_Q] * 500,
                 "acceleration_limits": [5.0] * 7, "samples": 100_000}, 20.0),
        "line": ({"robot": "panda", "space": "cartesian",
                  "start": K.transform_wrt_base(PANDA.chain, PANDA.q, "t").tolist(),
                  "end": {"position": [0.4, 0.1, 0.4], "quaternion": [0, 1, 0, 0]},
                  "duration": 3600, "samples": 100_000}, 25.0),
    }
    for name, (body, seconds) in cases.items():
        started = time.perf_counter()
        r = post(client, **body)
        elapsed = time.perf_counter() - started
        assert r.status_code == 200, (name, r.text[:300])
        answer = r.json()
        assert len(answer["t"]) == 100_000 and answer.get("failure") is None, name
        assert elapsed < seconds, (name, elapsed)
        print(f"{name}: {elapsed:.2f} s")
    error = only_error(post(client, robot="panda", q1=GOAL_Q, duration=1100, rate=100))
    assert error["type"] == "too_many_samples" and error["loc"] == ["body", "rate"]
    assert "110,002 samples" in error["msg"]
    error = only_error(post(client, robot="panda", q1=GOAL_Q, duration=3600, rate=100))
    assert error["type"] == "response_too_large"  # counted before any work
