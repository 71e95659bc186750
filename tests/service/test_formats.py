"""Chains as DH tables and URDF over HTTP, built-in robots, URDF export, and their errors."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import kinematics as K

from ..kinematics.test_urdf import BILLION_LAUGHS, TWO_LINK
from ..reference import PRINTED_UPDATED, TOL, PRINTED_bTe
from .test_errors import only_error

ARM = K.assignment_arm()
BUILD_TREE = {"iTj_0": [link.transform.tolist() for link in ARM.chain.links],
              "jointType": [0, 0, 0, 0, 0, 1, 0]}  # the assignment's, as the course writes it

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


def test_a_dh_table_as_text_is_the_same_table(client):
    """The page's text grammar over the API: the planar 2R arm as text answers as its rows."""
    text = "# a alpha d theta joint\n0.7, 0, 0, 0, r\n0.4 0 0 0 revolute  # forearm\n"
    as_text = client.post("/v1/geometry", json={"chain": {"dh": {"text": text}},
                                                "q": [0.3, -0.9], "jacobian": {}})
    assert as_text.status_code == 200, as_text.text
    as_rows = client.post("/v1/geometry", json={"chain": {"dh": PLANAR}, "q": [0.3, -0.9],
                                                "jacobian": {}})
    assert as_text.json() == as_rows.json()


@pytest.mark.parametrize(("table", "kind", "words"), [
    ({"text": "0.7 0 0 0 r\n0.4 0 0 r"}, "dh_format", 'line 2: DH row \'0.4 0 0 r\': '
     'expected "a alpha d theta joint" (four finite numbers and r, p, 0 or 1)'),
    ({"text": "0.7 0 0 0 fixed"}, "dh_format", "line 1: unknown joint type 'fixed'"),
    ({"text": "# only a comment"}, "dh_format",
     "a DH table has at least one row; this text holds none"),
    ({"text": "0.1 0 0 0 r\n" * 5}, "too_many_links",
     "a DH table may have at most 4 rows, got 5 (setting KINEMATICS_MAX_LINKS)"),
    ({"text": 7}, "string_type", "Input should be a valid string"),
])
def test_a_dh_text_that_is_no_table_is_refused_at_its_text(small_client, table, kind, words):
    error = only_error(small_client.post("/v1/chain", json={"chain": {"dh": table}}))
    assert (error["loc"], error["type"]) == (["body", "chain", "dh", "text"], kind), error
    assert words in error["msg"], error


@pytest.mark.parametrize(("table", "loc", "kind", "words"), [
    ({}, ["rows"], "missing", "Field required"),
    ({"rows": 7}, ["rows"], "list_type", "Input should be a valid list"),
    ({"rows": PLANAR["rows"], "text": "0.7 0 0 0 r"}, [], "value_error",
     "a DH table has 'rows' or 'text', not both"),
])
def test_a_dh_table_has_its_rows_or_their_text(client, table, loc, kind, words):
    error = only_error(client.post("/v1/chain", json={"chain": {"dh": table}}))
    assert (error["loc"], error["type"]) == (["body", "chain", "dh", *loc], kind), error
    assert words in error["msg"], error


PAGE = Path(__file__).parents[2] / "service" / "static" / "app.js"


def test_the_api_reads_dh_text_as_the_page_does():
    """The page's own parseDH (app.js, run by node) and K.parse_dh_text on the same texts:
    the same rows, or both refuse (the page passes an unknown joint on: the API refuses it)."""
    node = shutil.which("node")
    if node is None:
        if os.environ.get("CI") == "true":
            pytest.fail("node is missing: .ci/system-packages installs it")
        pytest.skip("node not installed")
    source = PAGE.read_text()
    start = source.index("function parseDH(text) {")
    parse_dh = source[start:source.index("\n}\n", start) + 2]
    texts = ["0 1.5708 0.3 0 r\n0.4, 0, 0, 0, P # elbow\r\n\n1e-1 .5 -2. +3 1",
             "0 0 0 0 Revolute\n0 0 0 0 prismatic\n0 0 0 0 0", "\t0\t0\t0\t0\tr\t",
             "0 0 0 r", "0 0 0 0 r 1", "0 0 x 0 r", "0 0 0 0 x", "0 0 0 0 fixed"]
    script = (parse_dh + "\nconst out = JSON.parse(require('fs').readFileSync(0, 'utf8'))"
              ".map((t) => { try { return parseDH(t).rows; } catch (e) { return null; } });"
              "\nprocess.stdout.write(JSON.stringify(out));")
    result = subprocess.run([node, "-e", script], input=json.dumps(texts), text=True,
                            capture_output=True, timeout=60, check=True)
    known = {"revolute", "prismatic", 0, 1}
    for text, page in zip(texts, json.loads(result.stdout), strict=True):
        try:
            api = K.parse_dh_text(text)
        except K.DHFormatError:
            api = None
        if page is not None and any(row["joint"] not in known for row in page):
            page = None  # the page's request is refused by the API for its joint
        assert api == page, text


def test_dh_row_with_fields_missing(client):
    rows = [{"a": 0.7, "alpha": 0, "theta": 0}]
    error = only_error(client.post("/v1/geometry", json={"chain": {"dh": {"rows": rows}},
                                                         "q": [0.0]}))
    assert error["loc"] == ["body", "chain", "dh", "rows", 0, "d"]
    assert error["type"] == "missing"


def test_the_build_tree_form_is_the_course_form_under_the_templates_names(client):
    """{iTj_0, jointType}: the assignment's printed iTj(q) and bTe, and the same answer as the
    same chain in course form (links)."""
    q = ARM.q.tolist()
    body = client.post("/v1/geometry", json={"chain": BUILD_TREE, "q": q, "jacobian": {}})
    assert body.status_code == 200, body.text
    np.testing.assert_allclose(body.json()["link_transforms"], PRINTED_UPDATED, atol=TOL)
    np.testing.assert_allclose(body.json()["base_transforms"][-1], PRINTED_bTe, atol=TOL)
    links = {"links": [{"transform": T, "joint": ["revolute", "prismatic"][code]}
                       for T, code in zip(BUILD_TREE["iTj_0"], BUILD_TREE["jointType"],
                                          strict=True)]}
    assert client.post("/v1/geometry", json={"chain": links, "q": q, "jacobian": {}}).json() \
        == body.json()


def test_build_tree_code_2_is_a_fixed_link(client):
    tool = K.transform_from(np.eye(3), [0.0, 0.0, 0.2]).tolist()
    chain = {"iTj_0": [*BUILD_TREE["iTj_0"], tool], "jointType": [*BUILD_TREE["jointType"], 2],
             "name": "with a tool", "base_name": "base"}
    body = client.post("/v1/transform", json={"chain": chain, "q": ARM.q.tolist()}).json()
    assert body["frames"] == ["base", "1", "2", "3", "4", "5", "6", "7", "8"]
    assert body["joints"] == ["1", "2", "3", "4", "5", "6", "7"] and body["frame"] == "8"
    np.testing.assert_allclose(body["transform"], np.array(PRINTED_bTe) @ tool, atol=TOL)


def _with(index, matrix):
    matrices = [T[:] for T in BUILD_TREE["iTj_0"]]
    matrices[index] = matrix
    return matrices


@pytest.mark.parametrize(("chain", "loc", "kind", "message"), [
    ({**BUILD_TREE, "jointType": [0, 0, 0, 0, 0, 1]}, ["jointType"], "joint_type",
     "jointType has 6 codes for 7 matrices in iTj_0: give one per matrix"),
    ({**BUILD_TREE, "jointType": [0, 0, 0, 0, 0, 1, 3]}, ["jointType", 6], "joint_type",
     "unknown joint type 3; jointType holds 0 (revolute), 1 (prismatic) or 2 (fixed)"),
    ({**BUILD_TREE, "jointType": [0, 0, 0, 0, 0, True, 0]}, ["jointType", 5], "joint_type",
     "unknown joint type True"),
    ({"iTj_0": BUILD_TREE["iTj_0"]}, [], "value_error", "'iTj_0' goes with 'jointType'"),
    ({**BUILD_TREE, "iTj_0": _with(3, [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])},
     ["iTj_0", 3], "improper_rotation", "link 4: rotation block is not orthonormal"),
    ({**BUILD_TREE, "iTj_0": _with(2, [[1, 0, 0], [0, 1, 0], [0, 0, 1]])}, ["iTj_0", 2, 0],
     "too_short", "List should have at least 4 items"),
    ({**BUILD_TREE, "base_name": "3"}, ["base_name"], "frame_name",
     "frame name '3' is used by frame 0 and frame 3"),
    ({**BUILD_TREE, "links": [{"transform": BUILD_TREE["iTj_0"][0]}]}, [], "value_error",
     "exactly one of 'links', 'iTj_0', 'dh', 'urdf' or 'mjcf', got links and iTj_0"),
    ({"links": [{"transform": BUILD_TREE["iTj_0"][0]}], "jointType": [0]}, [], "value_error",
     "jointType only go with 'iTj_0'"),
])
def test_build_tree_errors_are_at_their_field(client, chain, loc, kind, message):
    error = only_error(client.post("/v1/transform", json={"chain": chain, "q": [0.0] * 7}))
    assert (error["loc"], error["type"]) == (["body", "chain", *loc], kind), error
    assert message in error["msg"], error


def test_an_unknown_chain_field_answers_with_the_forms_there_are(client):
    chain = {"iTJ_0": BUILD_TREE["iTj_0"], "jointType": BUILD_TREE["jointType"]}
    error = only_error(client.post("/v1/transform", json={"chain": chain, "q": [0.0] * 7}))
    assert error["loc"] == ["body", "chain", "iTJ_0"] and error["type"] == "extra_forbidden"
    assert error["msg"].startswith("unknown chain field 'iTJ_0'; a chain is one of: 'links' ")
    for form in ("'links'", "'iTj_0' with 'jointType'", "'dh'", "'urdf'", "'mjcf'",
                 "'base_pose'"):
        assert form in error["msg"], form


def test_build_tree_counts_against_the_link_limit(small_client):
    chain = {"iTj_0": BUILD_TREE["iTj_0"][:5], "jointType": [0] * 5}
    error = only_error(small_client.post("/v1/transform", json={"chain": chain, "q": [0] * 5}))
    assert error["loc"] == ["body", "chain", "iTj_0"] and error["type"] == "too_many_links"
    assert "at most 4 links, got 5 (setting KINEMATICS_MAX_LINKS)" in error["msg"]


@pytest.mark.parametrize(("chain", "message"), [
    ({"dh": PLANAR, "urdf": TWO_LINK},
     "exactly one of 'links', 'iTj_0', 'dh', 'urdf' or 'mjcf', got dh and urdf"),
    ({"name": "nothing"}, "exactly one of 'links', 'iTj_0', 'dh', 'urdf' or 'mjcf'"),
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
