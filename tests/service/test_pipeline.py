"""The pipeline's steps in this process: a plan made on the event loop is answered in another
process without parsing its body again, and the running settings' limits govern validation
and the OpenAPI document."""

from __future__ import annotations

import pickle

import numpy as np
import orjson
import pytest

import kinematics as K
from service.api import pipeline
from service.api.chains import ChainCache, ChainResolver
from service.app import create_app
from service.settings import Settings

from .conftest import SMALL_LIMITS
from .in_process import InProcess

ASSIGNMENT_Q = [0.1, -0.4, 0.7, 0.2, -0.3, 0.5, 0.6]


def _resolver(**settings: int) -> ChainResolver:
    return ChainResolver(Settings(**settings), ChainCache(8))


def test_a_plan_travels_whole_and_is_answered_without_parsing(monkeypatch):
    body = orjson.dumps({"robot": "panda", "q": [ASSIGNMENT_Q] * 3})
    planned = pipeline.prepare("jacobian", body, _resolver())
    assert isinstance(planned, pipeline.Plan)
    travelled = pickle.loads(pickle.dumps(planned))  # as it goes to a compute process

    def parse_again(*args: object) -> None:
        raise AssertionError("the body was parsed a second time")

    monkeypatch.setattr(pipeline, "parse", parse_again)
    answered = pipeline.finish(travelled, _resolver())  # another process's resolver
    assert answered.status == 200
    matrix = np.array(orjson.loads(bytes(answered.body))["jacobian"]["matrix"])
    assert matrix.shape == (3, 6, 7)


def test_the_cost_decides_the_loop_once_before_the_chain_is_built():
    links = [{"transform": np.eye(4).tolist(), "joint": "revolute"}] * 3
    small = orjson.dumps({"chain": {"links": links}, "q": [0.0, 0.0, 0.0]})
    large = orjson.dumps({"chain": {"links": links}, "q": [[0.0, 0.0, 0.0]] * 20_000})
    resolver = _resolver()
    on_loop, elsewhere = (pipeline.prepare("jacobian", b, resolver) for b in (small, large))
    assert isinstance(on_loop, pipeline.Plan) and on_loop.loop
    assert isinstance(elsewhere, pipeline.Plan) and not elsewhere.loop
    assert len(resolver.cache) == 0  # no chain built yet
    assert not pipeline.prepare("report", orjson.dumps({"robot": "assignment2"}),
                                resolver).loop  # type: ignore[union-attr]


def test_a_plan_for_the_loop_carries_its_chain_and_one_for_a_process_does_not():
    resolver = _resolver()
    small = orjson.dumps({"robot": "panda", "q": ASSIGNMENT_Q})
    large = orjson.dumps({"robot": "panda", "q": [ASSIGNMENT_Q] * 20_000})
    on_loop, elsewhere = (pipeline.prepare("jacobian", b, resolver) for b in (small, large))
    assert isinstance(on_loop, pipeline.Plan) and on_loop.loop
    assert on_loop.resolved is not None and on_loop.resolved.chain is K.get_robot("panda").chain
    assert isinstance(elsewhere, pipeline.Plan) and not elsewhere.loop
    assert elsewhere.resolved is None  # pickled to a compute process without a chain
    links = [{"transform": np.eye(4).tolist(), "joint": "revolute"}] * 3
    inline = orjson.dumps({"chain": {"links": links}, "q": [0.0, 0.0, 0.0]})
    first = pipeline.prepare("jacobian", inline, resolver)
    assert isinstance(first, pipeline.Plan) and first.resolved is None  # still to be built
    built = pipeline.finish(first, resolver)
    again = pipeline.prepare("jacobian", inline, resolver)
    assert isinstance(again, pipeline.Plan) and again.resolved is not None  # the cache's
    assert pipeline.finish(again, resolver).body == built.body
    # the three-link chain's Jacobian at q = 0 with identity links: every joint turns about
    # the base z axis through the origin, so each column is [0 0 1 0 0 0]
    matrix = np.array(orjson.loads(bytes(built.body))["jacobian"]["matrix"])
    np.testing.assert_array_equal(matrix, np.tile([[0], [0], [1], [0], [0], [0]], (1, 3)))


def test_the_settings_given_govern_validation():
    links = [{"transform": np.eye(4).tolist(), "joint": "revolute"}] * 5
    body = orjson.dumps({"chain": {"links": links}, "frame": 5, "q": [0.0] * 5})
    refused = pipeline.answer("jacobian", body, _resolver(max_links=4))
    detail = orjson.loads(bytes(refused.body))["detail"][0]
    assert refused.status == 422 and detail["type"] == "too_many_links"
    assert "at most 4 links" in detail["msg"]
    assert pipeline.answer("jacobian", body, _resolver()).status == 200
    frame = orjson.dumps({"robot": "assignment2", "frame": 6})  # a frame index over 4
    detail = orjson.loads(bytes(pipeline.answer("jacobian", frame, _resolver(max_links=4)).body))
    assert detail["detail"][0]["type"] == "frame_ref"
    assert "from 0 to 4" in detail["detail"][0]["msg"]


@pytest.mark.parametrize(("settings", "links", "batch", "samples"), [
    ({}, 256, 100_000, 1_000_000),
    ({**SMALL_LIMITS, "max_workspace_samples": 77}, 4, 10, 77),
])
def test_the_openapi_document_states_the_running_limits(settings, links, batch, samples):
    app = create_app(Settings(log_level="warning", **settings))
    schemas = app.openapi()["components"]["schemas"]
    chain = schemas["ChainSpec"]["properties"]
    assert chain["links"]["anyOf"][0]["maxItems"] == links
    assert schemas["DHTable"]["properties"]["rows"]["maxItems"] == links
    q_batch = schemas["JacobianRequest"]["properties"]["q"]["oneOf"][1]
    assert q_batch["maxItems"] == batch
    assert schemas["WorkspaceRequest"]["properties"]["samples"]["maximum"] == samples


def test_the_compute_processes_hold_the_apps_own_limits():
    """A body over 64 KiB is parsed only in a compute process: the app's max_links (4, not
    the environment's 256) refuses its 5-link chain there too."""
    links = [{"transform": np.eye(4).tolist(), "joint": "revolute"}] * 5
    body = orjson.dumps({"chain": {"links": links}, "q": [[0.0] * 5] * 5_000})
    assert len(body) > 64 * 1024
    settings = Settings(log_level="warning", max_links=4, compute_processes=1)
    with InProcess(create_app(settings)) as client:
        r = client.post("/v1/jacobian", content=body,
                        headers={"content-type": "application/json"})
    detail = r.json()["detail"][0]
    assert r.status_code == 422 and detail["type"] == "too_many_links", r.text
    assert detail["loc"] == ["body", "chain", "links"] and "at most 4 links" in detail["msg"]
