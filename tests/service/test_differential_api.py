"""The differential-kinematics endpoints against independent values: finite differences of
the forward kinematics, the assignment arm's rank at q = 0, the Robotics Toolbox's Puma 560
figures, and the analytic formula of a planar arm; and their errors."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K

from ..kinematics.finite_differences import numerical_jacobian
from .test_errors import only_error

ARM = K.assignment_arm()
CHAIN = K.chain_to_dict(ARM.chain)
QDOT = [0.1, -0.2, 0.3, 0.1, 0.5, 0.05, -0.4]


def test_velocity_is_the_finite_difference_jacobian_times_qdot(client):
    body = client.post("/v1/velocity", json={"chain": CHAIN, "q": ARM.q.tolist(),
                                             "qdot": QDOT}).json()
    expected = numerical_jacobian(ARM.chain, ARM.q, 7) @ np.array(QDOT)
    np.testing.assert_allclose(body["twist"], expected, atol=1e-6)
    assert body["rows"] == ["wx", "wy", "wz", "vx", "vy", "vz"] and body["frame"] == "7"


def test_velocity_batches_and_degrees(client):
    q = np.array([ARM.q, np.zeros(7)])
    qdot = np.array([QDOT, QDOT])
    body = client.post("/v1/velocity", json={"robot": "assignment2", "q": q.tolist(),
                                             "qdot": qdot.tolist()}).json()
    for i in range(2):
        np.testing.assert_allclose(body["twist"][i], numerical_jacobian(ARM.chain, q[i], 7)
                                   @ qdot[i], atol=1e-6)
    revolute = [c for c in range(7) if c != 5]
    q_deg, qdot_deg = q.copy(), qdot.copy()
    q_deg[:, revolute], qdot_deg[:, revolute] = np.degrees(q[:, revolute]), \
        np.degrees(qdot[:, revolute])
    again = client.post("/v1/velocity", json={"robot": "assignment2", "q": q_deg.tolist(),
                                              "qdot": qdot_deg.tolist(), "degrees": True})
    np.testing.assert_allclose(again.json()["twist"], body["twist"], atol=1e-12)


def test_analysis_of_the_assignment_arm_at_zero(client):
    result = client.post("/v1/analysis", json={"robot": "assignment2",
                                               "q": [0.0] * 7}).json()["analysis"]
    assert result["rank"] == 4 and result["singular"] and result["condition_number"] is None
    assert result["manipulability"]["all"] == 0.0 and len(result["lost_directions"]) == 2
    assert ["5", "7"] in [g[-2:] for g in result["coincident"]]


def test_analysis_of_the_puma_560_at_its_nominal_pose(client):
    result = client.post("/v1/analysis", json={"robot": "puma560"}).json()["analysis"]
    assert result["manipulability"]["all"] == pytest.approx(0.0786, abs=1e-4)
    assert result["manipulability"]["trans"] == pytest.approx(0.111181, abs=1e-4)
    assert result["manipulability"]["rot"] == pytest.approx(2.44949, abs=1e-4)
    assert result["rank"] == 6 and result["condition_number"] > 1


def test_analysis_of_chosen_rows(client):
    planar = {"dh": {"rows": [{"a": 0.7, "alpha": 0, "d": 0, "theta": 0},
                              {"a": 0.4, "alpha": 0, "d": 0, "theta": 0}]}}
    result = client.post("/v1/analysis", json={"chain": planar, "q": [0.2, 1.0],
                                               "rows": ["vx", "vy"]}).json()["analysis"]
    assert result["manipulability"]["all"] == pytest.approx(0.7 * 0.4 * np.sin(1.0))


def test_jacobian_derivative_over_http(client):
    h = 1e-6
    body = client.post("/v1/jacobian", json={"robot": "assignment2", "qdot": QDOT}).json()
    q = ARM.q
    ends = [np.array(client.post("/v1/jacobian", json={"robot": "assignment2", "q": (
        q + s * h * np.array(QDOT)).tolist()}).json()["jacobian"]["matrix"]) for s in (1, -1)]
    np.testing.assert_allclose(body["jacobian"]["derivative"], (ends[0] - ends[1]) / (2 * h),
                               atol=1e-6)
    np.testing.assert_allclose(body["jacobian"]["drift"],
                               np.array(body["jacobian"]["derivative"]) @ QDOT, atol=1e-12)


def test_point_and_analytic_jacobians_over_http(client):
    point = [0.2, 0.0, 0.0]
    body = client.post("/v1/jacobian", json={"robot": "assignment2", "point": point}).json()
    T = K.transform_wrt_base(ARM.chain, ARM.q, "e")
    r = T[:3, :3] @ point
    J = numerical_jacobian(ARM.chain, ARM.q, 7)
    J[3:] -= np.cross(r, J[:3].T).T  # the point's velocity: v + ω × r
    np.testing.assert_allclose(body["jacobian"]["matrix"], J, atol=1e-6)
    zyx = client.post("/v1/jacobian", json={"robot": "assignment2",
                                            "representation": "zyx"}).json()["jacobian"]
    assert zyx["rows"] == ["yaw_rate", "pitch_rate", "roll_rate", "vx", "vy", "vz"]
    assert zyx["representation"] == "zyx"


def test_errors_name_the_field(client):
    error = only_error(client.post("/v1/velocity", json={"robot": "assignment2",
                                                        "qdot": [0.0] * 6}))
    assert error["loc"] == ["body", "qdot"] and error["msg"].startswith("qdot:")
    error = only_error(client.post("/v1/velocity", json={"robot": "assignment2",
                                                        "q": [ARM.q.tolist()] * 2,
                                                        "qdot": QDOT}))
    assert error["loc"] == ["body", "qdot"] and error["type"] == "qdot_shape"
    error = only_error(client.post("/v1/velocity", content=b'{"robot": "assignment2", '
                                   b'"qdot": [0, 0, 0, NaN, 0, 0, 0]}',
                                   headers={"content-type": "application/json"}))
    assert error["type"] == "json_invalid"
    error = only_error(client.post("/v1/velocity", json={"robot": "assignment2",
                                                        "qdot": QDOT, "point": [0, 0]}))
    assert error["loc"] == ["body", "point"]
    singular = {"links": [{"transform": K.transform_from(K.rotation_y(np.pi / 2),
                                                         [0, 0, 0.1]).tolist()}]}
    error = only_error(client.post("/v1/jacobian", json={"chain": singular, "q": [0.0],
                                                        "representation": "zyx"}))
    assert error["type"] == "representation_singularity" and "pitch" in error["msg"]
    error = only_error(client.post("/v1/jacobian", json={"robot": "assignment2",
                                                        "representation": "rpy",
                                                        "reference": "frame"}))
    assert error["loc"] == ["body", "representation"]
    error = only_error(client.post("/v1/analysis", json={"robot": "assignment2",
                                                        "rows": ["vx", "vx"]}))
    assert error["loc"] == ["body", "rows"]


@pytest.mark.parametrize(("path", "qdot", "loc"), [
    ("/v1/velocity", [1e300] * 7, ["body", "qdot", 0]),
    ("/v1/jacobian", [0, 0, 1e160, 0, 0, 0, 0], ["body", "qdot", 2]),  # drift ~ 1e320: null
    ("/v1/jacobian", [[0.1] * 7, [0, 0, 0, 0, 0, 0, -1e51]], ["body", "qdot", 1, 6]),
])
def test_a_rate_beyond_its_bound_is_a_422_at_its_entry(client, path, qdot, loc):
    """q-dot is bounded (1e50 rad/s or m/s) like the displacements: J-dot q-dot of 1e160
    rad/s overflowed to infinity, answered 200 with null."""
    batch = isinstance(qdot[0], list)
    body = {"robot": "panda", "qdot": qdot, **({"q": [[0.0] * 7, [0.1] * 7]} if batch else {})}
    error = only_error(client.post(path, json=body))
    assert error["loc"] == loc and "is beyond 1e+50 rad/s or m/s" in error["msg"], error


def test_the_largest_rates_on_the_longest_chain_within_the_limits_answer_finite_numbers(
        client):
    """256 links whose translations add up to 1e150 m, every other joint prismatic at 1e150 m,
    every rate 1e50: the worst case the bounds allow answers numbers (the bound's
    derivation, validation.MAX_RATE, gives |J-dot q-dot| <= 6 n² R |q-dot|² < 1e308)."""
    n = 256
    turn = K.transform_from(K.rotation_x(np.pi / 2) @ K.rotation_z(0.3), [1e150 / n, 0, 0])
    chain = {"links": [{"transform": turn.tolist(), "joint": "prismatic" if j % 2 else 0}
                       for j in range(n)]}
    q = [1e150 if j % 2 else 0.7 for j in range(n)]
    for path in ("/v1/jacobian", "/v1/velocity"):
        r = client.post(path, json={"chain": chain, "q": q, "qdot": [1e50] * n})
        assert r.status_code == 200, r.text
        body = r.json()
        numbers = ([body["jacobian"]["matrix"], body["jacobian"]["derivative"],
                    body["jacobian"]["drift"]] if "jacobian" in body else [body["twist"]])
        for values in numbers:
            assert np.isfinite(np.array(values, dtype=np.float64)).all()
        assert np.abs(np.array(numbers[-1])).max() > 1e200  # near the bound indeed
