"""The OpenAPI document as a contract: a Python client generated from it (openapi-python-client)
calls every operation against the real server, TypeScript types generated from it
(openapi-typescript) type-check a client and refuse a wrong one, and the document equals the
committed snapshot.

Refresh the snapshot after an intended API change:
``KINEMATICS_UPDATE_SNAPSHOT=1 python -m pytest tests/service/test_generated_clients.py``.
"""

from __future__ import annotations

import importlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinematics as K
from kinematics.grading import grading_unavailable
from kinematics.grading.driver import reference_class

from ..kinematics.finite_differences import numerical_jacobian
from ..npm import npm_install
from ..reference import TOL, PRINTED_bTe

SNAPSHOT = Path(__file__).with_name("openapi.snapshot.json")
BIN = Path(sys.executable).parent
ARM = K.assignment_arm()


@pytest.fixture(scope="module")
def document(client, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("openapi") / "openapi.json"
    path.write_text(json.dumps(client.get("/openapi.json").json(), indent=1))
    return path


def test_the_document_equals_the_snapshot(document):
    live = json.loads(document.read_text())
    if os.environ.get("KINEMATICS_UPDATE_SNAPSHOT") == "1":
        SNAPSHOT.write_text(json.dumps(live, indent=1, ensure_ascii=False) + "\n")
    assert live == json.loads(SNAPSHOT.read_text()), (
        "the API changed: review the difference, then refresh the snapshot (see this "
        "module's docstring)")


@pytest.fixture(scope="module")
def python_client(document, tmp_path_factory):
    out = tmp_path_factory.mktemp("python_client")
    result = subprocess.run(
        [str(BIN / "openapi-python-client"), "generate", "--path", str(document), "--meta",
         "none", "--output-path", str(out / "kinematics_client")],
        capture_output=True, text=True, timeout=300, check=False,
        env={**os.environ, "PATH": f"{BIN}:{os.environ['PATH']}"})
    said = result.stdout + result.stderr
    assert result.returncode == 0, said
    assert "Warning" not in said and "WARNING" not in said, said
    sys.path.insert(0, str(out))
    try:
        yield importlib.import_module("kinematics_client")
    finally:
        sys.path.remove(str(out))


def operations_of(package) -> set[str]:
    root = Path(package.__file__).parent / "api"
    return {p.stem for p in root.glob("*/*.py") if p.stem != "__init__"}


def test_the_generated_python_client_calls_every_operation(python_client, server):
    with python_client.Client(base_url=server.url, timeout=30.0) as client:
        called = calls_through(client)
    assert called == operations_of(python_client)  # every operation was called


def calls_through(client) -> set[str]:
    """Call every operation through the generated client; the names of those called."""
    api = importlib.import_module("kinematics_client.api")
    models = importlib.import_module("kinematics_client.models")
    call = {}

    def op(tag: str, name: str):
        module = importlib.import_module(f"{api.__name__}.{tag}.{name}")
        call[name] = module
        return module

    chain = models.ChainSpec.from_dict(K.chain_to_dict(ARM.chain))
    q = ARM.q.tolist()

    # health and metrics
    assert op("health", "get_health").sync(client=client) is not None
    assert op("health", "head_health").sync_detailed(client=client).status_code == 200
    assert op("health", "get_readiness").sync_detailed(client=client).status_code == 200
    assert op("health", "head_readiness").sync_detailed(client=client).status_code == 200
    assert "kinematics_requests_total" in op("health", "get_metrics").sync(client=client)

    # robots, and the URDF export
    names = [r.name for r in op("robots", "list_robots").sync(client=client)]
    assert "assignment2" in names
    detail = op("robots", "get_robot").sync("assignment2", client=client)
    assert detail.dof == 7 and detail.q == pytest.approx(q)
    urdf = op("robots", "get_robot_urdf").sync("ur5", client=client)
    assert urdf.startswith("<robot") and K.chain_from_urdf(urdf).dof == 6
    mjcf = op("robots", "get_robot_mjcf").sync("ur5", client=client)
    assert mjcf.startswith("<mujoco") and K.chain_from_mjcf(mjcf).dof == 6

    # an inline course-form chain: bTe as printed
    geometry = op("kinematics", "get_geometry").sync(client=client, body=models.GeometryRequest(
        chain=chain, q=q, frames=["e"], include=[models.GeometryRequestIncludeItem(
            "base_transforms")]))
    np.testing.assert_allclose(geometry.base_transforms[0], PRINTED_bTe, atol=TOL)
    # the Jacobian against finite differences, by robot name, and in a batch
    jacobian = op("kinematics", "get_jacobian")
    answer = jacobian.sync(client=client, body=models.JacobianRequest(robot="assignment2"))
    np.testing.assert_allclose(answer.jacobian.matrix, numerical_jacobian(ARM.chain, ARM.q, 7),
                               atol=1e-6)
    batch = jacobian.sync(client=client, body=models.JacobianRequest(chain=chain, q=[q, q]))
    assert batch.batch and len(batch.jacobian.matrix) == 2
    # a DH table and a URDF
    dh = models.ChainSpec.from_dict({"dh": {"rows": [
        {"a": 0.7, "alpha": 0, "d": 0, "theta": 0}, {"a": 0.4, "alpha": 0, "d": 0, "theta": 0}]}})
    planar = jacobian.sync(client=client, body=models.JacobianRequest(chain=dh, q=[0.0, 0.0]))
    assert planar.jacobian.matrix[4] == pytest.approx([1.1, 0.4])  # vy of a stretched 2R
    from_urdf = jacobian.sync(client=client, body=models.JacobianRequest(
        chain=models.ChainSpec.from_dict({"urdf": urdf}), q=[0.0] * 6))
    assert len(from_urdf.jacobian.columns) == 6
    # the URDF described: in course form, its joint types and zero q
    described = op("kinematics", "describe_chain").sync(client=client, body=models.ChainQuery(
        chain=models.ChainSpec.from_dict({"urdf": urdf})))
    assert described.joint_types == ["revolute"] * 6 and described.q == [0.0] * 6
    assert K.chain_from_dict(described.chain.to_dict()).dof == 6
    # frame to frame, velocity, analysis, report
    transform = op("kinematics", "get_transform").sync(client=client, body=models.TransformRequest(
        robot="assignment2", frame="3", wrt="5"))
    assert transform.transform[0][3] == pytest.approx(0.2298, abs=TOL)
    velocity = op("kinematics", "get_velocity").sync(client=client, body=models.VelocityRequest(
        robot="assignment2", qdot=[0.1] * 7))
    np.testing.assert_allclose(velocity.twist, numerical_jacobian(ARM.chain, ARM.q, 7)
                               @ np.full(7, 0.1), atol=1e-6)
    analysis = op("kinematics", "get_analysis").sync(client=client, body=models.AnalysisRequest(
        robot="assignment2", q=[0.0] * 7))
    assert analysis.analysis.rank == 4
    goal = K.transform_wrt_base(ARM.chain, ARM.q, "e").tolist()
    solved = op("kinematics", "solve_ik").sync(client=client, body=models.IKRequest.from_dict(
        {"robot": "assignment2", "goal": goal}))
    assert solved.success is True
    np.testing.assert_allclose(K.transform_wrt_base(ARM.chain, solved.q, "e"), goal, atol=1e-6)
    run = op("kinematics", "simulate_motion").sync(client=client,
                                                   body=models.SimulateRequest.from_dict(
        {"robot": "assignment2", "goal": goal, "duration": 0.1}))
    assert run.converged is True and run.steps == 0  # it starts at the goal
    planned = op("kinematics", "plan_trajectory").sync(
        client=client, body=models.TrajectoryRequest.from_dict(
            {"robot": "assignment2", "q1": [0.0] * 7, "duration": 1.0, "samples": 3}))
    np.testing.assert_allclose(planned.q[1], ARM.q / 2, atol=1e-12)  # half way at T/2
    assert planned.violation is None
    report = op("reports", "get_report").sync_detailed(client=client, body=models.ReportRequest(
        robot="assignment2"))
    assert report.status_code == 200 and b"0.7039" in report.content
    checked = op("answers", "check_answers").sync(client=client, body=models.CheckRequest.from_dict(
        {"robot": "assignment2", "answers": [{"name": "bTe", "kind": "transform",
                                              "value": PRINTED_bTe}]}))
    assert checked.answers[0].verdict == "correct"
    files = importlib.import_module("kinematics_client.types")
    model = files.File(payload=io.BytesIO(reference_class("geometricModel").encode()),
                       file_name="geometricModel.m")
    graded = op("grading", "grade_code").sync(client=client,
                                              body=models.GradeCodeBody(files=[model]))
    if grading_unavailable() is None:
        assert graded.verdict == "correct"
    else:  # no Octave or no sandbox here: said so
        assert isinstance(graded, models.ErrorResponse)
    mapped = op("kinematics", "map_workspace").sync(client=client, body=models.WorkspaceRequest(
        robot="assignment2", samples=2000, voxel=0.1))
    assert sum(mapped.voxels.counts) == 2000 and mapped.reached == len(mapped.voxels.centers)

    # an error the client parses into its error model
    error = jacobian.sync(client=client, body=models.JacobianRequest(robot="assignment2",
                                                                     frame="zz"))
    assert isinstance(error, models.ErrorResponse)
    assert error.detail[0].loc == ["body", "frame"] and error.detail[0].type_ == "unknown_frame"
    return set(call)


CLIENT_TS = """
import type { components, paths } from "./schema";

type Body = paths["/v1/jacobian"]["post"]["requestBody"]["content"]["application/json"];
type Answer = paths["/v1/jacobian"]["post"]["responses"]["200"]["content"]["application/json"];

const chain: components["schemas"]["ChainSpec"] = {
  links: [{ transform: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.1], [0, 0, 0, 1]],
            joint: JOINT }],
};
const body: Body = { chain, q: [0.5], rows: "linear_first" };

export async function jacobian(base: string): Promise<string[]> {
  const response = await fetch(`${base}/v1/jacobian`, {
    method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body),
  });
  const answer = (await response.json()) as Answer;
  return answer.jacobian.rows;
}
"""


@pytest.fixture(scope="module")
def typescript(document, tmp_path_factory) -> Path:
    work = npm_install(tmp_path_factory.mktemp("typescript"), "openapi-typescript@7",
                       "typescript@5")
    subprocess.run([str(work / "node_modules/.bin/openapi-typescript"), str(document), "-o",
                    str(work / "schema.d.ts"), "--default-non-nullable", "false"],
                   cwd=work, check=True, timeout=300,
                   capture_output=True)
    return work


def type_check(work: Path, joint: str) -> subprocess.CompletedProcess[str]:
    (work / "client.ts").write_text(CLIENT_TS.replace("JOINT", joint))
    return subprocess.run([str(work / "node_modules/.bin/tsc"), "--noEmit", "--strict",
                           "--target", "es2022", "--lib", "es2022,dom", "--module", "es2022",
                           "--moduleResolution", "bundler", "client.ts"],
                          cwd=work, capture_output=True, text=True, timeout=300, check=False)


def test_typescript_types_check_a_client_and_refuse_a_wrong_one(typescript):
    for joint in ('"revolute"', "0", "1", '"fixed"'):
        result = type_check(typescript, joint)
        assert result.returncode == 0, result.stdout + result.stderr
    wrong = type_check(typescript, '"hinge"')
    assert wrong.returncode != 0 and "hinge" in wrong.stdout


def test_urdf_is_served_as_the_client_prefers(client):
    default = client.get("/v1/robots/ur5/urdf")
    assert default.headers["content-type"].startswith("application/xml")
    text = client.get("/v1/robots/ur5/urdf", headers={"accept": "text/xml"})
    assert text.headers["content-type"].startswith("text/xml") and text.text == default.text
