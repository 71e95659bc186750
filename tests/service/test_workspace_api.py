"""POST /v1/workspace through the app (in process): a planar 2R's map lies in its annulus (by hand),
every sample is counted, the sample budget is stated in the OpenAPI document and held, and
bad fields are 422s at their names."""

from __future__ import annotations

import numpy as np
import pytest

from .test_errors import only_error

L1, L2 = 1.0, 0.5
TWO_R = {"links": [
    {"transform": np.eye(4).tolist(), "joint": "revolute"},
    {"transform": [[1, 0, 0, L1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "joint": "revolute"},
    {"transform": [[1, 0, 0, L2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "joint": "fixed"}]}


def test_a_planar_2r_map_lies_in_its_annulus(client):
    r = client.post("/v1/workspace", json={"chain": TWO_R, "samples": 50_000, "voxel": 0.05})
    assert r.status_code == 200, r.text
    body = r.json()
    voxels = body["voxels"]
    centres = np.array(voxels["centers"])
    radius = np.hypot(centres[:, 0], centres[:, 1])
    half = 0.05 * np.sqrt(2) / 2
    assert radius.min() >= abs(L1 - L2) - half and radius.max() <= L1 + L2 + half
    assert sum(voxels["counts"]) == 50_000 and body["reached"] == len(centres)
    assert max(voxels["translational_max"]) == pytest.approx(L1 * L2, rel=1e-3)
    assert body["frame"] == "3" and body["voxel"] == 0.05 and len(body["shape"]) == 3
    assert set(voxels) == {"centers", "counts", "manipulability_max", "translational_max",
                           "inverse_condition_max", "reachability"}


def test_the_sample_budget_is_in_the_document_and_held(client):
    schema = client.get("/openapi.json").json()["components"]["schemas"]["WorkspaceRequest"]
    assert schema["properties"]["samples"]["maximum"] == 1_000_000
    r = client.post("/v1/workspace", json={"robot": "panda", "samples": 1_000_001})
    error = only_error(r)
    assert r.status_code == 422 and error["loc"] == ["body", "samples"]
    assert "1000000" in error["msg"] and "KINEMATICS_MAX_WORKSPACE_SAMPLES" in error["msg"]


@pytest.mark.parametrize(("fields", "where"), [
    ({"voxel": 0}, ["body", "voxel"]), ({"voxel": -0.1}, ["body", "voxel"]),
    ({"samples": 0}, ["body", "samples"]), ({"voxel": 1e-4}, ["body", "voxel"]),
    ({"frame": "nowhere"}, ["body", "frame"]),
])
def test_bad_fields_are_422_at_their_names(client, fields, where):
    r = client.post("/v1/workspace", json={"robot": "panda", **fields})
    assert r.status_code == 422, r.text
    assert only_error(r)["loc"] == where


@pytest.mark.parametrize("voxel", [5e-324, 1e-300, 0.008])
def test_a_voxel_too_small_for_the_grid_is_422_naming_the_smallest(client, voxel):
    """The 2R reaches L1 + L2 = 1.5 m: a grid of at most 368 voxels a side (368³ ≤ 50e6)
    spanning 2 (1.5 + v) takes v ≥ 3 / 366 = 0.0082 m (an overflow to infinity before)."""
    r = client.post("/v1/workspace", json={"chain": TWO_R, "samples": 10, "voxel": voxel})
    error = only_error(r)
    assert error["loc"] == ["body", "voxel"], error
    assert "at least 0.0082 m" in error["msg"] and "50,000,000 voxels" in error["msg"]
