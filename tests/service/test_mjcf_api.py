"""MJCF and base poses over HTTP (the app, in process): an inline MJCF chain answers as MuJoCo
computes it, every chain form takes a base pose that moves every base-frame answer by exactly
that transform, the built-ins come out as MJCF that MuJoCo loads, and bad documents are 422s
at ``body.chain.mjcf``."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K

from ..kinematics.test_mjcf import mujoco_state, random_model

mujoco = pytest.importorskip("mujoco")

ARM = K.assignment_arm()
# the base's pose, by hand: turned 90° about z, then lifted 0.8 m and moved 0.5 m along x
BASE = [[0.0, -1.0, 0.0, 0.5], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.8], [0.0, 0.0, 0.0, 1.0]]


def test_an_inline_mjcf_chain_answers_as_mujoco_computes_it(client):
    xml, names = random_model(11)
    q = np.random.default_rng(2).uniform(-1, 1, K.chain_from_mjcf(xml).dof)
    r = client.post("/v1/geometry", json={"chain": {"mjcf": xml}, "q": q.tolist(),
                                          "frames": [names[-1]], "jacobian": {"frame": names[-1]}})
    assert r.status_code == 200, r.text
    model, data = mujoco_state(xml, q)
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, names[-1])
    T = np.array(r.json()["base_transforms"][0])
    np.testing.assert_allclose(T[:3, 3], data.xpos[body], atol=1e-9)
    np.testing.assert_allclose(T[:3, :3], data.xmat[body].reshape(3, 3), atol=1e-9)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jac(model, data, jacp, jacr, data.xpos[body], body)
    np.testing.assert_allclose(r.json()["jacobian"]["matrix"], np.vstack([jacr, jacp]),
                               atol=1e-9)


def forms(client) -> dict[str, dict]:
    dh = {"dh": {"rows": [{"a": 0.3, "alpha": 1.5708, "d": 0.2, "theta": 0},
                          {"a": 0.4, "alpha": 0, "d": 0, "theta": 0, "joint": "prismatic"}]}}
    return {"links": K.chain_to_dict(ARM.chain), "dh": dh,
            "urdf": {"urdf": client.get("/v1/robots/ur5/urdf").text},
            "mjcf": {"mjcf": client.get("/v1/robots/puma560/mjcf").text}}


@pytest.mark.parametrize("form", ["links", "dh", "urdf", "mjcf"])
def test_a_base_pose_moves_every_base_frame_answer(client, form):
    chain = forms(client)[form]
    dof = len(client.post("/v1/chain", json={"chain": chain}).json()["joints"])
    q = np.linspace(-0.6, 0.6, dof).tolist()
    T = np.array(BASE)
    for pose in (BASE, {"position": [0.5, 0.0, 0.8], "ypr": [np.pi / 2, 0, 0]},
                 {"position": [0.5, 0.0, 0.8], "quaternion": [np.sqrt(0.5), 0, 0, np.sqrt(0.5)]}):
        plain = client.post("/v1/jacobian", json={"chain": chain, "q": q, "include_pose": True})
        placed = client.post("/v1/jacobian", json={"chain": {**chain, "base_pose": pose},
                                                   "q": q, "include_pose": True})
        assert placed.status_code == 200, placed.text
        np.testing.assert_allclose(placed.json()["jacobian"]["pose"],
                                   T @ np.array(plain.json()["jacobian"]["pose"]), atol=1e-9)
        np.testing.assert_allclose(placed.json()["jacobian"]["matrix"],
                                   np.kron(np.eye(2), T[:3, :3]) @ plain.json()["jacobian"]
                                   ["matrix"], atol=1e-9)


def test_ik_goals_are_in_the_world_when_the_base_is_placed(client):
    chain = {**K.chain_to_dict(ARM.chain), "base_pose": BASE}
    goal = (np.array(BASE) @ K.transform_wrt_base(ARM.chain, ARM.q, "e")).tolist()
    r = client.post("/v1/ik", json={"chain": chain, "q0": [0.1] * 7, "goal": goal})
    assert r.status_code == 200 and r.json()["success"], r.text
    reached = np.array(BASE) @ K.transform_wrt_base(ARM.chain, r.json()["q"], "e")
    np.testing.assert_allclose(reached, goal, atol=1e-6)


def test_a_built_in_robot_takes_a_base_pose_of_its_own(client):
    """{"robot", "base_pose"}: the robot placed as its chain would be by chain.base_pose, its
    default q kept; a goal in the world is reached in the world."""
    panda = K.get_robot("panda")
    last = panda.chain.n_links
    T = np.array(BASE)
    for pose in (BASE, {"position": [0.5, 0.0, 0.8], "ypr": [np.pi / 2, 0, 0]}):
        placed = client.post("/v1/jacobian", json={"robot": "panda", "base_pose": pose,
                                                   "include_pose": True})
        assert placed.status_code == 200, placed.text
        np.testing.assert_allclose(placed.json()["jacobian"]["pose"],
                                   T @ K.transform_wrt_base(panda.chain, panda.q, last), atol=1e-9)
        np.testing.assert_allclose(placed.json()["jacobian"]["matrix"],
                                   np.kron(np.eye(2), T[:3, :3])
                                   @ K.jacobian(panda.chain, panda.q, last), atol=1e-9)
    described = client.post("/v1/chain", json={"robot": "panda", "base_pose": BASE}).json()
    np.testing.assert_allclose(described["chain"]["links"][0]["transform"],
                               T @ panda.chain.links[0].transform, atol=1e-12)
    goal = (T @ K.transform_wrt_base(panda.chain, panda.q, last)).tolist()
    r = client.post("/v1/ik", json={"robot": "panda", "base_pose": BASE, "goal": goal})
    assert r.status_code == 200 and r.json()["success"], r.text
    reached = T @ K.transform_wrt_base(panda.chain, r.json()["q"], last)
    np.testing.assert_allclose(reached, goal, atol=1e-5)


def test_a_robots_base_pose_is_checked_and_an_inline_chain_keeps_it_inside(client):
    bad = [row[:] for row in BASE]
    bad[0][0] = 2.0
    r = client.post("/v1/transform", json={"robot": "panda", "base_pose": bad})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "base_pose"], \
        r.text
    assert "not orthonormal" in r.json()["detail"][0]["msg"]
    r = client.post("/v1/transform", json={"robot": "panda", "base_pose": {"position": [1]}})
    assert r.json()["detail"][0]["loc"] == ["body", "base_pose", "position"], r.text
    r = client.post("/v1/transform", json={"chain": K.chain_to_dict(ARM.chain), "q": [0] * 7,
                                           "base_pose": BASE})
    assert r.status_code == 422, r.text
    assert r.json()["detail"] == [{"loc": ["body"], "type": "value_error", "msg":
                                   "'base_pose' beside 'robot' places a built-in robot; an "
                                   "inline chain takes it inside: chain.base_pose"}]


@pytest.mark.parametrize("robot", list(K.ROBOTS))
def test_the_built_ins_as_mjcf_load_in_mujoco(client, robot):
    r = client.get(f"/v1/robots/{robot}/mjcf")
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/xml")
    chain = K.get_robot(robot).chain
    q = np.full(chain.dof, 0.3)
    model, data = mujoco_state(r.text, q)
    served = client.post("/v1/geometry", json={"robot": robot, "q": q.tolist(),
                                               "include": ["base_transforms"]}).json()
    for k, name in enumerate(served["frames"][1:], start=1):
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        np.testing.assert_allclose(data.xpos[body],
                                   np.array(served["base_transforms"][k])[:3, 3], atol=1e-9)


@pytest.mark.parametrize(("xml", "words"), [
    ('<mujoco><include file="a.xml"/><worldbody/></mujoco>', "<include> is not read"),
    ('<!DOCTYPE mujoco [<!ENTITY e SYSTEM "file:///etc/passwd">]><mujoco>&e;</mujoco>',
     "must not contain a DTD"),
    ('<!DOCTYPE m [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;">]><mujoco>&b;</mujoco>',
     "must not contain a DTD"),
    ('<mujoco><worldbody><body name="a"><joint type="ball"/></body></worldbody></mujoco>',
     "ball joints"),
    # 500s before: a RecursionError, a ValueError; '１' was read as 1
    ("<mujoco><default>" + "".join(f'<default class="c{k}">' for k in range(1_500))
     + "</default>" * 1_501 + "</mujoco>",
     "line 1: MJCF nests elements more than 288 deep; the limit follows from the most links"),
    ('<mujoco><worldbody><body name="a"><joint ref="abc"/></body></worldbody></mujoco>',
     "line 1: joint 'a_joint': ref='abc' must be one finite number, in ASCII decimals"),
    ('<mujoco><worldbody><body name="a" pos="0 0 \uff11"><joint/></body></worldbody></mujoco>',
     "body 'a': pos='0 0 \uff11' must be 3 finite numbers, in ASCII decimals"),
])
def test_refused_mjcf_is_a_422_at_the_document(client, xml, words):
    r = client.post("/v1/chain", json={"chain": {"mjcf": xml}})
    assert r.status_code == 422, r.text
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["body", "chain", "mjcf"] and words in detail["msg"], detail


def test_a_base_pose_that_is_not_rigid_is_a_422_at_base_pose(client):
    bad = [row[:] for row in BASE]
    bad[0][0] = 2.0
    r = client.post("/v1/chain", json={"chain": {**K.chain_to_dict(ARM.chain), "base_pose": bad}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:3] == ["body", "chain",
                                                                         "base_pose"], r.text
    r = client.post("/v1/chain", json={"chain": {"mjcf": "<mujoco/>", "tool": BASE}})
    assert r.status_code == 422 and "tool only go with 'dh'" in r.text
