"""The OpenAPI document: valid, documented, its examples accepted, and fuzzed by schemathesis."""

from __future__ import annotations

from importlib.metadata import version

import numpy as np
import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from openapi_spec_validator import validate
from schemathesis.config import SchemathesisConfig

from service.api.chains import chain_from_spec
from service.api.schemas import ChainSpec
from service.settings import get_settings
from tests.reference import PRINTED_5T3, PRINTED_UPDATED, TOL, PRINTED_bTe


@pytest.fixture(scope="module")
def openapi(client) -> dict:
    return client.get("/openapi.json").json()


def test_document_is_valid_openapi(openapi):
    validate(openapi)
    assert openapi["info"]["title"] == "Kinematics service"
    for path in ("/v1/geometry", "/v1/transform", "/v1/jacobian", "/v1/robots",
                 "/v1/robots/{name}", "/healthz"):
        assert path in openapi["paths"]


def test_the_documented_version_is_the_installed_distributions(openapi):
    assert openapi["info"]["version"] == version("kinematics-service")


def test_docs_page_is_served(client):
    r = client.get("/docs")
    assert r.status_code == 200 and "swagger" in r.text.lower()


def _models_with_examples(openapi):
    for name, schema in openapi["components"]["schemas"].items():
        for example in schema.get("examples", []):
            yield name, example


ENDPOINT_OF = {"GeometryRequest": "/v1/geometry", "TransformRequest": "/v1/transform",
               "JacobianRequest": "/v1/jacobian"}


def test_every_request_model_has_a_description_and_examples(openapi):
    schemas = openapi["components"]["schemas"]
    for name in ENDPOINT_OF:
        assert schemas[name].get("description")
        assert schemas[name].get("examples")
        for field, prop in schemas[name]["properties"].items():
            assert prop.get("description"), f"{name}.{field} has no description"


def test_examples_are_accepted(client, openapi):
    seen = 0
    for name, example in _models_with_examples(openapi):
        if name in ENDPOINT_OF:
            r = client.post(ENDPOINT_OF[name], json=example)
            assert r.status_code == 200, (name, example, r.text)
            seen += 1
        elif name == "ChainSpec":
            dof = chain_from_spec(ChainSpec.model_validate(example), get_settings()).dof
            r = client.post("/v1/jacobian", json={"chain": example, "q": [0.0] * dof})
            assert r.status_code == 200, r.text
            seen += 1
    assert seen >= 9


# A schema-valid request may still be refused with 422 when what it says is not a chain
# (a 4x4 matrix that is not a rotation, a frame the chain does not have, a q of the wrong
# length): no JSON Schema can state those. Every other refusal of schema-valid data (400,
# 413, 415, …) still fails the check.
CONFIG = SchemathesisConfig.from_dict({"checks": {"positive_data_acceptance": {
    "expected-statuses": ["2xx", "404", "422"]}}})


@pytest.fixture(scope="module")
def api_schema(server):
    return schemathesis.openapi.from_url(f"{server.url}/openapi.json", config=CONFIG)


def test_fuzz_finds_no_server_error_and_no_schema_violation(api_schema):
    """Bounded property-based fuzzing of every operation, valid and invalid inputs alike,
    with schemathesis's default checks (schema-valid requests accepted, schema-invalid ones
    refused, no 5xx, answers that match the document)."""
    operations = [result.ok() for result in api_schema.get_all_operations()]
    assert len(operations) >= 6
    for operation in operations:
        @given(case=operation.as_strategy())
        @settings(max_examples=40, deadline=None, derandomize=True, database=None,
                  suppress_health_check=list(HealthCheck))
        def run(case):
            case.call_and_validate(timeout=30)

        run()


def test_response_examples_are_what_the_server_answers(client):
    """The documented responses are the assignment's numbers (printed bTe and 5T3; the
    textbook Jacobian of the printed link transforms; numpy's SVD of it), and the server
    answers them, to the printed precision."""
    from service.api import examples, schemas
    assert examples.PRINTED_bTe == PRINTED_bTe and examples.PRINTED_5T3 == PRINTED_5T3
    J = textbook_jacobian(PRINTED_UPDATED, "RRRRRPR")
    np.testing.assert_allclose(examples.TEXTBOOK_J, J, atol=5e-5)
    np.testing.assert_allclose(examples.SINGULAR_VALUES, np.linalg.svd(J, compute_uv=False),
                               atol=5e-5)
    pairs = [
        (schemas.GeometryResponse, examples.GEOMETRY_EXAMPLE, "/v1/geometry",
         {"robot": "assignment2", "include": ["base_transforms"], "frames": ["e"],
          "jacobian": {}}),
        (schemas.TransformResponse, examples.TRANSFORM_EXAMPLE, "/v1/transform",
         {"robot": "assignment2", "frame": "3", "wrt": "5"}),
        (schemas.JacobianResponse, examples.JACOBIAN_EXAMPLE, "/v1/jacobian",
         {"robot": "assignment2"}),
        (schemas.AnalysisResponse, examples.ANALYSIS_EXAMPLE, "/v1/analysis",
         {"robot": "assignment2"}),
    ]
    for model, example, path, request in pairs:
        model.model_validate(example)
        answer = client.post(path, json=request).json()
        assert set(answer) == set(example)
        for key, value in example.items():
            if isinstance(value, list) and value and not isinstance(value[0], str):
                np.testing.assert_allclose(answer[key], value, atol=TOL)
            elif key == "jacobian":
                np.testing.assert_allclose(answer[key]["matrix"], value["matrix"], atol=TOL)
                assert {k: v for k, v in answer[key].items() if k != "matrix"} == \
                    {k: v for k, v in value.items() if k != "matrix"}
            elif key == "analysis":
                for name, expected in value.items():
                    if isinstance(expected, float):
                        assert answer[key][name] == pytest.approx(expected, rel=1e-3)
                    elif name == "singular_values":
                        np.testing.assert_allclose(answer[key][name], expected, atol=TOL)
                    elif name == "manipulability":
                        for part, figure in expected.items():
                            assert answer[key][name][part] == pytest.approx(figure, abs=TOL)
                    else:
                        assert answer[key][name] == expected, name
            else:
                assert answer[key] == value
    schemas.ErrorResponse.model_validate(examples.ERROR_EXAMPLE)


def textbook_jacobian(links: list, types: str) -> np.ndarray:
    """[z_j; z_j × (p_e − p_j)] (revolute) or [0; z_j] (prismatic), from link transforms
    iTj(q) by plain matrix products: the reference the documentation's Jacobian follows."""
    poses, T = [], np.eye(4)
    for M in links:
        T = T @ np.array(M, dtype=float)
        poses.append(T)
    J = np.zeros((6, len(links)))
    for j, kind in enumerate(types):
        z, p = poses[j][:3, 2], poses[j][:3, 3]
        if kind == "R":
            J[:3, j], J[3:, j] = z, np.cross(z, poses[-1][:3, 3] - p)
        else:
            J[3:, j] = z
    return J
