"""End-to-end through the app (in process, its compute processes running), checked against
the assignment and the library's independent oracles (printed matrices, finite differences)."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K
from service.api.errors import RequestError
from service.api.responses import dumps

from ..kinematics.finite_differences import numerical_jacobian
from ..reference import PRINTED_5T3, PRINTED_UPDATED, TOL, PRINTED_bTe

ARM = K.assignment_arm()
CHAIN = K.chain_to_dict(ARM.chain)
Q = ARM.q.tolist()


def test_healthz(client):
    assert client.get("/healthz").json() == {"status": "ok"}


@pytest.mark.parametrize("source", [{"robot": "assignment2"}, {"chain": CHAIN, "q": Q}])
def test_geometry_matches_the_assignment(client, source):
    body = client.post("/v1/geometry", json=source).json()
    assert body["frames"] == ["b", "1", "2", "3", "4", "5", "6", "7"]
    assert body["base_frames"] == body["frames"]
    np.testing.assert_allclose(body["link_transforms"], PRINTED_UPDATED, atol=TOL)
    np.testing.assert_allclose(body["base_transforms"][7], PRINTED_bTe, atol=TOL)
    np.testing.assert_allclose(body["base_transforms"][0], np.eye(4), atol=0)
    assert body["batch"] is False and body["configurations"] == 1


def test_transform_5T3(client):
    body = client.post("/v1/transform",
                       json={"chain": CHAIN, "q": Q, "frame": "3", "wrt": "5"}).json()
    assert (body["frame"], body["wrt"]) == ("3", "5")
    np.testing.assert_allclose(body["transform"], PRINTED_5T3, atol=TOL)


@pytest.mark.parametrize("path", ["/v1/transform", "/v1/jacobian"])
def test_transform_and_jacobian_default_to_the_last_frame(client, path):
    body = client.post(path, json={"robot": "assignment2"}).json()
    frame = body["frame"] if path == "/v1/transform" else body["jacobian"]["frame"]
    assert frame == "7" == body["frames"][-1]
    if path == "/v1/transform":  # bTe: the base is the default 'wrt'
        assert body["wrt"] == "b"
        np.testing.assert_allclose(body["transform"], PRINTED_bTe, atol=TOL)


def test_jacobian_matches_finite_differences(client):
    body = client.post("/v1/jacobian", json={"chain": CHAIN, "q": Q}).json()["jacobian"]
    assert body["rows"] == ["wx", "wy", "wz", "vx", "vy", "vz"]
    assert body["columns"] == ["1", "2", "3", "4", "5", "6", "7"]
    assert body["frame"] == "7" and body["reference"] == "base"
    np.testing.assert_allclose(body["matrix"], numerical_jacobian(ARM.chain, ARM.q, 7),
                               atol=1e-6)
    # joint 1 by hand: z = base z through the origin, v = (-p_y, p_x, 0) of the printed bTe
    p = np.array(PRINTED_bTe)[:3, 3]
    np.testing.assert_allclose(np.array(body["matrix"])[:, 0], [0, 0, 1, -p[1], p[0], 0],
                               atol=TOL)


def test_jacobian_options(client):
    body = client.post("/v1/jacobian", json={
        "robot": "assignment2", "frame": "4", "rows": "linear_first", "reference": "frame",
        "include_pose": True}).json()["jacobian"]
    assert body["rows"] == ["vx", "vy", "vz", "wx", "wy", "wz"]
    T = np.array(body["pose"])
    fd = numerical_jacobian(ARM.chain, ARM.q, 4)
    R = T[:3, :3]
    expected = np.vstack([R.T @ fd[3:], R.T @ fd[:3]])
    np.testing.assert_allclose(body["matrix"], expected, atol=1e-6)
    assert np.all(np.array(body["matrix"])[:, 4:] == 0)


def test_geometry_with_jacobian_and_selected_frames(client):
    body = client.post("/v1/geometry", json={
        "robot": "assignment2", "include": ["base_transforms"], "frames": ["e", 3],
        "jacobian": {"frame": "e"}}).json()
    assert "link_transforms" not in body
    assert body["base_frames"] == ["7", "3"]
    np.testing.assert_allclose(body["base_transforms"][0], PRINTED_bTe, atol=TOL)
    np.testing.assert_allclose(body["jacobian"]["matrix"],
                               numerical_jacobian(ARM.chain, ARM.q, 7), atol=1e-6)


def test_batch_equals_single_requests(client, rng):
    configs = rng.uniform(-np.pi, np.pi, size=(70, 7))  # above the library's SoA threshold
    batch = client.post("/v1/geometry", json={
        "robot": "assignment2", "q": configs.tolist(), "jacobian": {}}).json()
    assert batch["batch"] is True and batch["configurations"] == 70
    for i in (0, 33, 69):
        one = client.post("/v1/geometry", json={
            "robot": "assignment2", "q": configs[i].tolist(), "jacobian": {}}).json()
        np.testing.assert_allclose(batch["base_transforms"][i], one["base_transforms"],
                                   atol=1e-12)
        np.testing.assert_allclose(batch["link_transforms"][i], one["link_transforms"],
                                   atol=1e-12)
        np.testing.assert_allclose(batch["jacobian"]["matrix"][i], one["jacobian"]["matrix"],
                                   atol=1e-12)
    transforms = client.post("/v1/transform", json={
        "robot": "assignment2", "q": configs.tolist(), "frame": "3", "wrt": "5"}).json()
    one = client.post("/v1/transform", json={
        "robot": "assignment2", "q": configs[5].tolist(), "frame": "3", "wrt": "5"}).json()
    np.testing.assert_allclose(transforms["transform"][5], one["transform"], atol=1e-12)


def test_batch_end_effector_only(client):
    body = client.post("/v1/jacobian", json={
        "robot": "assignment2", "q": [Q, Q], "include_pose": True}).json()
    assert set(body) == {"robot", "batch", "configurations", "frames", "joints", "joint_types",
                         "limits", "jacobian"}
    np.testing.assert_allclose(body["jacobian"]["pose"], [PRINTED_bTe] * 2, atol=TOL)


def test_robots(client):
    robots = client.get("/v1/robots").json()
    assert [r["name"] for r in robots] == ["assignment2", "puma560", "stanford", "ur5", "panda"]
    assert all(r["source"] for r in robots)
    detail = client.get("/v1/robots/assignment2").json()
    assert detail["dof"] == 7 and detail["q"][5] == 0.15
    # the definition it serves is a valid request chain with the same answer
    body = client.post("/v1/transform", json={"chain": detail["chain"], "q": detail["q"],
                                              "frame": "e"}).json()
    np.testing.assert_allclose(body["transform"], PRINTED_bTe, atol=TOL)


def test_course_joint_codes(client):
    chain = {"links": [{**link, "joint": 1 if link["joint"] == "prismatic" else 0}
                       for link in CHAIN["links"]]}
    body = client.post("/v1/transform", json={"chain": chain, "q": Q, "frame": "e"}).json()
    np.testing.assert_allclose(body["transform"], PRINTED_bTe, atol=TOL)


def test_an_answer_never_holds_a_non_finite_number():
    """orjson writes NaN and infinity as null: the encoder refuses them (a 422 at the body),
    wherever they are, and writes None as null as before."""
    for content in ({"a": np.array([[1.0, np.inf]])}, {"a": [1.0, {"b": float("nan")}]},
                    {"a": (np.float32("nan"),)}, {"a": None, "b": np.array([-np.inf])}):
        with pytest.raises(RequestError) as caught:
            dumps(content)
        assert caught.value.loc == ("body",) and caught.value.type == "result_overflow"
    assert dumps({"a": None, "b": np.arange(2.0), "c": [1, "x"]}) == \
        b'{"a":null,"b":[0.0,1.0],"c":[1,"x"]}'
