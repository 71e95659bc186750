"""Every bad input gets a 4xx whose body names the field and the problem — never a 5xx."""

from __future__ import annotations

import copy

import pytest

import kinematics as K

ARM = K.assignment_arm()
CHAIN = K.chain_to_dict(ARM.chain)
Q = ARM.q.tolist()


def only_error(response, status=422):
    assert response.status_code == status, response.text
    detail = response.json()["detail"]
    assert len(detail) >= 1
    return detail[0]


def with_link(index, **changes):
    chain = copy.deepcopy(CHAIN)
    chain["links"][index].update(changes)
    return chain


def test_malformed_json(client):
    r = client.post("/v1/jacobian", content=b'{"robot": "assignment2", ',
                    headers={"content-type": "application/json"})
    error = only_error(r)
    assert error["type"] == "json_invalid" and error["loc"][0] == "body"


def test_body_that_is_not_an_object(client):
    error = only_error(client.post("/v1/jacobian", json=[1, 2, 3]))
    assert error["loc"] == ["body"]


@pytest.mark.parametrize(("transform", "loc_tail"), [
    ([[1, 0, 0], [0, 1, 0], [0, 0, 1]], ["transform", 0]),
    ([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1], [0, 0, 0, 1]], ["transform", 2]),
    ([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, "x"], [0, 0, 0, 1]], ["transform", 2, 3]),
])
def test_wrong_shapes(client, transform, loc_tail):
    error = only_error(client.post("/v1/jacobian",
                                   json={"chain": with_link(2, transform=transform), "q": Q}))
    assert error["loc"] == ["body", "chain", "links", 2, *loc_tail]


def test_a_number_that_overflows_is_refused_where_it_stands(client):
    """1e999 is JSON but overflows a double: 422 at the very entry of q."""
    body = b'{"robot": "assignment2", "q": [0, 0, 0, 1e999, 0, 0, 0]}'
    error = only_error(client.post("/v1/jacobian", content=body,
                                   headers={"content-type": "application/json"}))
    assert error["type"] == "finite_number" and error["loc"] == ["body", "q", 3]


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_numbers(client, literal):
    """NaN and Infinity are not JSON (RFC 8259): 422 saying so, and where."""
    body = f'{{"robot": "assignment2", "q": [0, 0, 0, {literal}, 0, 0, 0]}}'.encode()
    error = only_error(client.post("/v1/jacobian", content=body,
                                   headers={"content-type": "application/json"}))
    assert error["type"] == "json_invalid"
    start = body.index(literal.encode())
    assert error["loc"][0] == "body" and start <= error["loc"][1] <= start + 1
    assert "numbers must be finite" in error["msg"]
    chain_body = (
        '{"q": [0], "chain": {"links": [{"transform": '
        f'[[1, 0, 0, {literal}], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}}]}}}}'
    ).encode()
    error = only_error(client.post("/v1/jacobian", content=chain_body,
                                   headers={"content-type": "application/json"}))
    assert error["type"] == "json_invalid"


def test_malformed_json_says_where(client):
    error = only_error(client.post("/v1/jacobian", content=b'{"robot": "assignment2",}',
                                   headers={"content-type": "application/json"}))
    assert error["msg"] == "invalid JSON at character 24: trailing comma"


def test_non_orthonormal_rotation_names_the_link(client):
    bad = [[1, 0.1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.3], [0, 0, 0, 1]]
    error = only_error(client.post("/v1/geometry", json={"chain": with_link(3, transform=bad),
                                                        "q": Q}))
    assert error["loc"] == ["body", "chain", "links", 3, "transform"]
    assert error["type"] == "improper_rotation"
    assert error["msg"].startswith("link 4: rotation block is not orthonormal")


def test_reflection_and_bottom_row(client):
    mirror = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]]
    error = only_error(client.post("/v1/jacobian", json={"chain": with_link(0, transform=mirror),
                                                        "q": Q}))
    assert "link 1: rotation block has determinant -1" in error["msg"]
    skewed = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]
    error = only_error(client.post("/v1/jacobian", json={"chain": with_link(1, transform=skewed),
                                                        "q": Q}))
    assert error["type"] == "bottom_row" and "link 2: last row" in error["msg"]


@pytest.mark.parametrize("q", [Q[:6], [*Q, 0.0], [Q[:6], Q[:6]]])
def test_q_of_the_wrong_length_says_the_dof(client, q):
    error = only_error(client.post("/v1/jacobian", json={"chain": CHAIN, "q": q}))
    assert error["loc"] == ["body", "q"]
    assert "7 moving joints" in error["msg"]
    assert error["type"] == "joint_count"


def test_ragged_batch(client):
    error = only_error(client.post("/v1/jacobian", json={"robot": "assignment2",
                                                        "q": [Q, Q[:3]]}))
    assert error["loc"] == ["body", "q"]


@pytest.mark.parametrize(("endpoint", "body", "loc"), [
    ("/v1/jacobian", {"robot": "panda", "q": [[0.1] * 7, [0.1] * 6 + ["x"]]},
     ["body", "q", 1, 6]),
    ("/v1/velocity", {"robot": "panda", "q": [[0.1] * 7] * 2,
                      "qdot": [[0.1] * 7, [0.1] * 6 + ["x"]]}, ["body", "qdot", 1, 6]),
    ("/v1/ik", {"robot": "panda", "goals": [{"position": [0.3, 0, 0.5]}] * 2,
                "q0": [[0.1] * 7, [0.1] * 6 + ["x"]]}, ["body", "q0", 1, 6]),
])
def test_a_batch_value_is_located_by_row_and_column_in_every_q_like_field(client, endpoint,
                                                                          body, loc):
    """q, qdot and q0 take one configuration or a batch: the union's tag is no field, and
    the location names the row and the joint (qdot and q0 said ``qdot.batch.1.6``)."""
    error = only_error(client.post(endpoint, json=body))
    assert error["loc"] == loc and error["type"] == "float_type"


@pytest.mark.parametrize("q", [[], "abc", [[]], 3])
def test_q_that_is_not_numbers(client, q):
    error = only_error(client.post("/v1/jacobian", json={"robot": "assignment2", "q": q}))
    assert error["loc"][:2] == ["body", "q"]


@pytest.mark.parametrize(("endpoint", "extra", "loc"), [
    ("/v1/jacobian", {"frame": "tool"}, ["body", "frame"]),
    ("/v1/transform", {"frame": "3", "wrt": "9"}, ["body", "wrt"]),
    ("/v1/transform", {"frame": 99}, ["body", "frame"]),
    ("/v1/geometry", {"frames": ["e", "nope"]}, ["body", "frames", 1]),
    ("/v1/geometry", {"jacobian": {"frame": "x"}}, ["body", "jacobian", "frame"]),
])
def test_unknown_frame_lists_the_valid_names(client, endpoint, extra, loc):
    error = only_error(client.post(endpoint, json={"robot": "assignment2", **extra}))
    assert error["loc"] == loc
    assert "valid frames are: b, 1, 2, 3, 4, 5, 6, 7, e" in error["msg"]


def test_unknown_robot_lists_the_valid_names(client):
    error = only_error(client.post("/v1/jacobian", json={"robot": "puma"}))
    assert error["loc"] == ["body", "robot"]
    valid = "built-in robots are: assignment2, panda, puma560, stanford, ur5"
    assert valid in error["msg"]
    error = only_error(client.get("/v1/robots/puma"), status=404)
    assert valid in error["msg"]


def test_chain_and_robot_together_or_neither(client):
    for body in ({"chain": CHAIN, "robot": "assignment2", "q": Q}, {"q": Q}):
        error = only_error(client.post("/v1/jacobian", json=body))
        assert "exactly one of 'chain' or 'robot'" in error["msg"]
    error = only_error(client.post("/v1/jacobian", json={"chain": CHAIN}))
    assert "'q' is required" in error["msg"]


@pytest.mark.parametrize(("path", "body", "msg"), [
    ("/v1/jacobian", {"q": Q}, "give exactly one of 'chain' or 'robot'"),
    ("/v1/jacobian", {"chain": CHAIN}, "'q' is required with an inline 'chain'"),
    ("/v1/check", {"robot": "assignment2", "answers": [
        {"name": "1T2", "kind": "link_transform", "value": [[1.0]]}]},
     "a link_transform names its 'link'"),
    ("/v1/geometry", {"robot": "assignment2", "frames": ["e", "e"]}, "entries must be unique"),
    ("/v1/ik", {"robot": "panda"}, "give exactly one of 'goal' or 'goals'"),
])
def test_a_validators_message_is_the_message_alone(client, path, body, msg):
    """pydantic writes "Value error, " before a validator's ValueError: the answer does not."""
    error = only_error(client.post(path, json=body))
    assert error["msg"] == msg and error["type"] == "value_error"


def test_unknown_field_and_joint_type(client):
    error = only_error(client.post("/v1/jacobian", json={"robot": "assignment2", "colour": 1}))
    assert error["loc"] == ["body", "colour"] and error["type"] == "extra_forbidden"
    error = only_error(client.post("/v1/jacobian", json={"chain": with_link(0, joint="hinge"),
                                                        "q": Q}))
    assert error["loc"] == ["body", "chain", "links", 0, "joint"]


def test_duplicate_frame_names(client):
    chain = with_link(1, name="3")
    error = only_error(client.post("/v1/jacobian", json={"chain": chain, "q": Q}))
    assert error["loc"] == ["body", "chain", "links", 2, "name"]
    assert "'3' is used by frame 2 and frame 3" in error["msg"]


def test_too_many_links(small_client):
    chain = {"links": [{"transform": K.transform_from(
        K.rotation_z(0), [0, 0, 0.1]).tolist()}] * 5}
    error = only_error(small_client.post("/v1/jacobian", json={"chain": chain, "q": [0] * 5}))
    assert error["loc"] == ["body", "chain", "links"]
    assert "at most 4 links, got 5" in error["msg"]


def test_too_many_configurations(small_client):
    error = only_error(small_client.post("/v1/geometry", json={"robot": "assignment2",
                                                              "q": [Q] * 11}))
    assert error["loc"] == ["body", "q"]
    assert "at most 10 configurations per request, got 11" in error["msg"]
    assert small_client.post("/v1/geometry", json={"robot": "assignment2",
                                                   "q": [Q] * 10}).status_code == 200


def test_too_large_a_body(small_client):
    r = small_client.post("/v1/geometry", json={"robot": "assignment2", "q": [Q] * 100})
    error = only_error(r, status=413)
    assert "larger than the limit of 4096 bytes" in error["msg"]


def test_too_large_a_streamed_body(small_client):
    """No Content-Length: the limit still holds while the body streams in."""
    def chunks():
        yield b'{"robot": "assignment2", "q": ['
        for _ in range(400):
            yield b"[0, 0, 0, 0, 0, 0, 0],"
        yield b"[0, 0, 0, 0, 0, 0, 0]]}"
    r = small_client.post("/v1/geometry", content=chunks(),
                          headers={"content-type": "application/json"})
    assert r.status_code == 413


def test_default_body_limit_is_32_mb(client):
    filler = b" " * (32 * 1024 * 1024)
    r = client.post("/v1/geometry", content=b'{"robot": "assignment2"' + filler + b"}",
                    headers={"content-type": "application/json"})
    assert r.status_code == 413


def test_prismatic_displacement_that_would_overflow(client):
    q = list(Q)
    q[5] = 1e200
    error = only_error(client.post("/v1/jacobian", json={"chain": CHAIN, "q": q}))
    assert error["loc"] == ["body", "q"] and "beyond 1e+150 m" in error["msg"]
    huge = [[1, 0, 0, 1e200], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    error = only_error(client.post("/v1/jacobian", json={"chain": with_link(0, transform=huge),
                                                        "q": Q}))
    assert error["loc"] == ["body", "chain", "links", 0, "transform"]
    assert error["type"] == "translation_range"
