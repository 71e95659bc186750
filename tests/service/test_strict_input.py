"""No coercion, no duplicate keys, JSON only; errors located at the fields the client wrote."""

from __future__ import annotations

import copy

import pytest

import kinematics as K

from .test_errors import only_error

ARM = K.assignment_arm()
CHAIN = K.chain_to_dict(ARM.chain)
Q = ARM.q.tolist()


def post(client, path, body, **headers):
    return client.post(path, content=body, headers={"content-type": "application/json",
                                                    **headers})


@pytest.mark.parametrize(("body", "loc"), [
    ({"chain": {"links": [{"transform": CHAIN["links"][0]["transform"], "joint": True}]},
      "q": [0]}, ["body", "chain", "links", 0, "joint"]),
    ({"robot": "assignment2", "q": ["0.1", 0, 0, 0, 0, 0, 0]}, ["body", "q", 0]),
    ({"robot": "assignment2", "q": [True, 0, 0, 0, 0, 0, 0]}, ["body", "q", 0]),
    ({"robot": "assignment2", "frame": True}, ["body", "frame"]),
    ({"robot": "assignment2", "include_pose": "yes"}, ["body", "include_pose"]),
    ({"robot": "assignment2", "include_pose": 1}, ["body", "include_pose"]),
    ({"robot": "assignment2", "rows": 0}, ["body", "rows"]),
])
def test_no_coercion(client, body, loc):
    error = only_error(client.post("/v1/jacobian", json=body))
    assert error["loc"] == loc, error


def test_joint_codes_and_names_still_work(client):
    chain = copy.deepcopy(CHAIN)
    for link, code in zip(chain["links"], [0, "revolute", 0, 0, 0, 1, 0], strict=True):
        link["joint"] = code
    assert client.post("/v1/jacobian", json={"chain": chain, "q": Q}).status_code == 200


def test_duplicate_keys_are_refused(client):
    error = only_error(post(client, "/v1/jacobian",
                            b'{"robot": "assignment2", "frame": "3", "frame": "e"}'))
    assert error["type"] == "json_invalid" and 'duplicate key "frame"' in error["msg"]
    assert 39 <= error["loc"][1] <= 48  # the second "frame"


@pytest.mark.parametrize("content_type", [None, "text/plain", "application/x-www-form-urlencoded"])
def test_body_must_be_sent_as_json(client, content_type):
    headers = {} if content_type is None else {"content-type": content_type}
    r = client.post("/v1/jacobian", content=b'{"robot": "assignment2"}', headers=headers)
    error = only_error(r, status=415)
    assert error["type"] == "unsupported_media_type" and error["loc"] == ["header",
                                                                          "content-type"]
    assert post(client, "/v1/jacobian", b'{"robot": "assignment2"}').status_code == 200
    r = client.post("/v1/jacobian", content=b'{"robot": "assignment2"}',
                    headers={"content-type": "application/json; charset=utf-8"})
    assert r.status_code == 200


def test_unknown_names_are_echoed_truncated(client):
    error = only_error(client.post("/v1/jacobian", json={"robot": "assignment2",
                                                        "frame": "z" * 64}))
    assert error["type"] == "unknown_frame" and "…" in error["msg"] and len(error["msg"]) < 200
    error = only_error(client.post("/v1/jacobian", json={"robot": "assignment2",
                                                        "frame": "z" * 65}))
    assert error["loc"] == ["body", "frame"] and error["type"] == "frame_ref"


def test_dh_errors_point_at_the_row_field(client):
    rows = [{"a": 0.1, "alpha": 0, "d": 0, "theta": 0}, {"a": 1e200, "alpha": 0, "d": 0,
                                                         "theta": 0}]
    error = only_error(client.post("/v1/jacobian", json={"chain": {"dh": {"rows": rows}},
                                                        "q": [0, 0]}))
    assert error["loc"] == ["body", "chain", "dh", "rows", 1, "a"] and error["type"] == "dh_format"
    tool = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0.5, 0, 0, 1]]
    error = only_error(client.post("/v1/jacobian", json={"chain": {"dh": {"rows": rows[:1]},
                                                                  "tool": tool}, "q": [0]}))
    assert error["loc"] == ["body", "chain", "tool"] and error["type"] == "bottom_row"


def test_urdf_errors_point_into_the_urdf(client):
    urdf = '<robot name="r">\n<link name="a"/>\n<link name="b"/>\n<joint name="j" type="ball">' \
           '<parent link="a"/><child link="b"/></joint>\n</robot>'
    error = only_error(client.post("/v1/jacobian", json={"chain": {"urdf": urdf}, "q": []}))
    assert error["loc"] == ["body", "chain", "urdf"] and error["type"] == "urdf"
    assert error["msg"].startswith("line 4: joint 'j'")


URDF = ('<robot name="theirs"><link name="base"/><link name="arm"/><joint name="j" '
        'type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="5" velocity="2"/></joint></robot>')


def test_a_urdf_chain_keeps_the_name_given(client):
    r = client.post("/v1/jacobian", json={"chain": {"name": "mine", "urdf": URDF}, "q": [0.5]})
    assert r.status_code == 200 and r.json()["robot"] == "mine"
    r = client.post("/v1/jacobian", json={"chain": {"urdf": URDF}, "q": [0.5]})
    assert r.json()["robot"] == "theirs"


def test_limits_are_reported_for_joints_under_their_names(client):
    body = client.post("/v1/jacobian", json={"chain": {"urdf": URDF}, "q": [0.5]}).json()
    assert body["limits"] == {"arm": {"lower": -1.0, "upper": 1.0, "velocity": 2.0,
                                      "effort": 5.0}}
    assert set(body["limits"]) <= set(body["joints"])


def test_a_chain_of_fixed_links_is_queried_with_an_empty_q(client):
    link = {"transform": [[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1]],
            "joint": "fixed"}
    r = client.post("/v1/geometry", json={"chain": {"links": [link, link]}, "q": [],
                                          "jacobian": {}})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["base_transforms"][2][0][3] == pytest.approx(0.2)
    assert body["jacobian"]["matrix"] == [[]] * 6


def test_frames_must_be_unique(client):
    error = only_error(client.post("/v1/geometry", json={"robot": "assignment2",
                                                        "frames": ["e", "e"]}))
    assert error["loc"] == ["body", "frames"]
    error = only_error(client.post("/v1/geometry", json={"robot": "assignment2",
                                                        "frames": ["e", "7"]}))
    assert error["type"] == "duplicate_frames"
    error = only_error(client.post("/v1/geometry", json={"robot": "assignment2",
                                                        "frames": ["e"] * 1024}))
    assert error["loc"] == ["body", "frames"] and error["type"] == "too_long"


def test_the_schema_states_the_cross_field_rules(openapi_document):
    schema = openapi_document["components"]["schemas"]["JacobianRequest"]
    assert schema["dependentRequired"] == {"chain": ["q"]}
    assert schema["dependentSchemas"] == {"chain": {"not": {"required": ["robot"]}}}
    assert "not both" in schema["description"]
    for field in ("chain", "robot", "q"):  # given with a value, or left out: never null
        assert "null" not in str(schema["properties"][field])


@pytest.fixture(scope="module")
def openapi_document(client):
    return client.get("/openapi.json").json()


@pytest.mark.parametrize("body", [{"robot": "assignment2", "chain": CHAIN},
                                  {"chain": CHAIN}, {"robot": "assignment2", "chain": None},
                                  {"q": Q}])
def test_the_cross_field_rules_are_enforced(client, body):
    only_error(client.post("/v1/jacobian", json=body))
