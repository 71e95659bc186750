"""Chains as DH tables and URDF over HTTP, built-in robots, URDF export, and their errors."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K

from ..kinematics.test_urdf import BILLION_LAUGHS, TWO_LINK
from .test_errors import only_error

PLANAR = {"convention": "standard", "rows": [{"a": 0.7, "alpha": 0, "d": 0, "theta": 0},
                                             {"a": 0.4, "alpha": 0, "d": 0, "theta": 0}]}


def test_dh_chain_planar_2r(client):
    t1, t2 = 0.3, -0.9
    body = client.post("/v1/geometry", json={"chain": {"dh": PLANAR}, "q": [t1, t2],
                                             "jacobian": {}}).json()
    assert body["frames"] == ["0", "j1", "1", "j2", "2"]
    end = np.array(body["base_transforms"][-1])
    np.testing.assert_allclose(end[:2, 3], [0.7 * np.cos(t1) + 0.4 * np.cos(t1 + t2),
                                            0.7 * np.sin(t1) + 0.4 * np.sin(t1 + t2)],
                               atol=1e-12)
    J = np.array(body["jacobian"]["matrix"])
    np.testing.assert_allclose(J[3], [-0.7 * np.sin(t1) - 0.4 * np.sin(t1 + t2),
                                      -0.4 * np.sin(t1 + t2)], atol=1e-12)


def test_modified_dh_with_tool_matches_the_built_in_panda(client):
    panda = K.get_robot("panda")
    rows = [{"a": 0, "alpha": 0, "d": 0.333, "theta": 0}, {"a": 0, "alpha": -np.pi / 2, "d": 0,
            "theta": 0}, {"a": 0, "alpha": np.pi / 2, "d": 0.316, "theta": 0},
            {"a": 0.0825, "alpha": np.pi / 2, "d": 0, "theta": 0},
            {"a": -0.0825, "alpha": -np.pi / 2, "d": 0.384, "theta": 0},
            {"a": 0, "alpha": np.pi / 2, "d": 0, "theta": 0},
            {"a": 0.088, "alpha": np.pi / 2, "d": 0, "theta": 0}]
    tool = np.eye(4)
    tool[2, 3] = 0.107
    chain = {"dh": {"convention": "modified", "rows": rows}, "tool": tool.tolist()}
    inline = client.post("/v1/transform", json={"chain": chain, "q": panda.q.tolist(),
                                                "frame": "t"}).json()
    built_in = client.post("/v1/transform", json={"robot": "panda", "frame": "t"}).json()
    np.testing.assert_allclose(inline["transform"], built_in["transform"], atol=1e-12)


def test_urdf_chain(client):
    body = client.post("/v1/transform", json={"chain": {"urdf": TWO_LINK}, "q": [0.0, 0.0],
                                              "frame": "hand"}).json()
    np.testing.assert_allclose(np.array(body["transform"])[:3, 3], [0.7, 0, 0.5], atol=1e-12)
    assert body["frames"][0] == "base" and body["robot"] == "two"


def test_urdf_tip_choice_and_limits_round_trip(client):
    urdf = TWO_LINK.replace("</robot>", '<link name="side"/><joint name="s" type="fixed">'
                            '<parent link="base"/><child link="side"/></joint></robot>')
    error = only_error(client.post("/v1/jacobian", json={"chain": {"urdf": urdf}, "q": [0, 0]}))
    assert error["loc"] == ["body", "chain", "urdf"]
    assert "several leaves below it" in error["msg"] and "choose the tip" in error["msg"]
    ok = client.post("/v1/jacobian", json={"chain": {"urdf": urdf, "tip": "hand"},
                                           "q": [0, 0]})
    assert ok.status_code == 200


@pytest.mark.parametrize("name", list(K.ROBOTS))
def test_built_in_robots_export_to_urdf_and_read_back(client, name):
    urdf = client.get(f"/v1/robots/{name}/urdf")
    assert urdf.status_code == 200 and urdf.headers["content-type"] == "application/xml"
    robot = client.get(f"/v1/robots/{name}").json()
    from_urdf = client.post("/v1/geometry", json={"chain": {"urdf": urdf.text},
                                                  "q": robot["q"], "jacobian": {}}).json()
    built_in = client.post("/v1/geometry", json={"robot": name, "jacobian": {}}).json()
    assert from_urdf["frames"] == built_in["frames"]
    np.testing.assert_allclose(from_urdf["base_transforms"], built_in["base_transforms"],
                               atol=1e-12)
    np.testing.assert_allclose(from_urdf["jacobian"]["matrix"], built_in["jacobian"]["matrix"],
                               atol=1e-12)
    assert robot.get("source")


@pytest.mark.parametrize(("urdf", "message"), [
    ("<robot><link name='a'/>", "malformed XML"),
    (TWO_LINK.replace('type="revolute"', 'type="ball"'), "unknown joint type 'ball'"),
    (TWO_LINK.replace('<child link="fore"/>', '<child link="ghost"/>'),
     "child link 'ghost' is not defined"),
    (TWO_LINK.replace('<parent link="base"/><child link="upper"/>',
                      '<parent link="hand"/><child link="upper"/>'), "cycle"),
    (TWO_LINK.replace('type="revolute"', 'type="floating"'), "floating joints"),
    (BILLION_LAUGHS, "must not contain a DTD"),
    (TWO_LINK.replace('<origin xyz="0 0 0.5"', '<origin xyz="0 0 1_0"'),  # read as 10
     "xyz='0 0 1_0' is not a list of decimal numbers"),
    (TWO_LINK.replace("</robot>", "<a>" * 300 + "</a>" * 300 + "</robot>"),
     "URDF nests elements more than 288 deep"),  # 256 links (the setting) + 32
])
def test_bad_urdf_is_a_422(client, urdf, message):
    error = only_error(client.post("/v1/geometry", json={"chain": {"urdf": urdf}, "q": [0.0]}))
    assert error["loc"] == ["body", "chain", "urdf"]
    assert message in error["msg"]


def test_dh_row_with_fields_missing(client):
    rows = [{"a": 0.7, "alpha": 0, "theta": 0}]
    error = only_error(client.post("/v1/geometry", json={"chain": {"dh": {"rows": rows}},
                                                         "q": [0.0]}))
    assert error["loc"] == ["body", "chain", "dh", "rows", 0, "d"]
    assert error["type"] == "missing"


@pytest.mark.parametrize(("chain", "message"), [
    ({"dh": PLANAR, "urdf": TWO_LINK},
     "exactly one of 'links', 'dh', 'urdf' or 'mjcf', got dh and urdf"),
    ({"name": "nothing"}, "exactly one of 'links', 'dh', 'urdf' or 'mjcf'"),
    ({"dh": PLANAR, "tip": "x"}, "tip only go with 'urdf'"),
])
def test_chain_forms_exclude_each_other(client, chain, message):
    error = only_error(client.post("/v1/geometry", json={"chain": chain, "q": [0.0, 0.0]}))
    assert error["loc"] == ["body", "chain"]
    assert message in error["msg"]


def test_dh_tables_count_against_the_link_limit(small_client):
    rows = [{"a": 0.1, "alpha": 0, "d": 0, "theta": 0}] * 3  # 3 rows, 6 links (standard DH)
    error = only_error(small_client.post("/v1/geometry", json={"chain": {"dh": {"rows": rows}},
                                                               "q": [0, 0, 0]}))
    assert "at most 4 links, got 6" in error["msg"]


def test_urdf_limits_are_reported(client):
    body = client.post("/v1/jacobian", json={"chain": {"urdf": TWO_LINK}, "q": [0, 0]}).json()
    assert body["limits"] == {"shoulder_axis": {"lower": -1.5, "upper": 2.0, "velocity": 3.0,
                                                "effort": 40.0}}
    planar = {"dh": {"rows": [{"a": 0.7, "alpha": 0, "d": 0, "theta": 0}]}}  # no limits given
    assert "limits" not in client.post("/v1/jacobian", json={"chain": planar, "q": [0]}).json()
