"""``POST /v1/grade`` on the real server (loopback): the .m files or a zip, uploaded as
multipart/form-data, answered with the grader's JSON; refusals name the part; gradings at
once are bounded; 501 where the server has no Octave."""

from __future__ import annotations

import io
import os
import socket
import sys
import time
import zipfile
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest

from ..kinematics.grading.octave import needs_grader
from ..kinematics.grading.submissions import CORRECT, MISTAKEN, geometric_model
from .server import running_server


@pytest.fixture(autouse=True)
def grader() -> None:
    needs_grader()


def uploads(files: dict[str, str]) -> list[tuple[str, tuple[str, bytes, str]]]:
    return [("files", (name, text.encode(), "text/plain")) for name, text in files.items()]


def test_m_files_are_graded(server_client):
    answer = server_client.post("/v1/grade", files=uploads(CORRECT["loops"]))
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["verdict"] == "correct" and body["error"] is None
    assert [m["verdict"] for m in body["methods"]] == ["correct"] * 3


def test_a_zip_is_graded_and_the_mistake_named(server_client):
    data = io.BytesIO()
    with zipfile.ZipFile(data, "w") as archive:
        for name, text in MISTAKEN["reversed_product"][0].items():
            archive.writestr(f"student/{name}", text)
    answer = server_client.post("/v1/grade", files=[
        ("files", ("student.zip", data.getvalue(), "application/zip"))])
    assert answer.status_code == 200, answer.text
    methods = {m["method"]: m for m in answer.json()["methods"]}
    assert methods["getTransformWrtBase"]["diagnoses"][0]["code"] == "reversed_product"
    assert methods["updateJacobian"]["verdict"] == "missing"


def test_refusals_name_the_part(server_client):
    json = server_client.post("/v1/grade", json={"files": []})
    assert json.status_code == 415
    assert json.json()["detail"][0]["loc"] == ["header", "content-type"]
    notes = server_client.post("/v1/grade", files=uploads({"notes.m": "x = 1;"}))
    assert notes.status_code == 422
    assert notes.json()["detail"][0]["loc"] == ["body", "files"]
    named = server_client.post("/v1/grade", files=uploads({"a b.txt": "x"}))
    assert named.status_code == 422 and named.json()["detail"][0]["loc"] == ["body", "files", 0]
    broken = server_client.post("/v1/grade", files=[("files", ("s.zip", b"PK no zip", "x"))])
    assert broken.status_code == 422 and broken.json()["detail"][0]["loc"] == ["body", "zip"]


def test_an_upload_over_the_limit_is_refused_before_it_is_read(server):
    """By its Content-Length, at once: the 3 MB are never sent (a client still sending when
    the server answers may see its connection reset instead, so none is sent here)."""
    head = (b"POST /v1/grade HTTP/1.1\r\nhost: 127.0.0.1\r\n"
            b"content-type: multipart/form-data; boundary=x\r\ncontent-length: 3000000\r\n\r\n")
    with socket.create_connection(("127.0.0.1", server.port), timeout=10) as connection:
        connection.sendall(head)
        answer = connection.recv(65536)
    assert answer.split(b" ")[1] == b"413", answer[:200]
    assert b"over 2097152 bytes" in answer


def test_gradings_at_once_are_bounded(server):
    """Two endless loops hold both places; a third grading is refused at once with 503."""
    looping = geometric_model("while true\nend", "bTk = eye(4);")
    with httpx.Client(base_url=server.url, timeout=60.0) as client, \
            ThreadPoolExecutor(2) as pool:
        held = [pool.submit(client.post, "/v1/grade",
                            files=uploads({"geometricModel.m": looping})) for _ in range(2)]
        time.sleep(3.0)  # both uploaded and running (each runs 15 s)
        third = client.post("/v1/grade", files=uploads(CORRECT["loops"]))
        assert third.status_code == 503 and third.headers["retry-after"]
        for future in held:
            answer = future.result()
            assert answer.status_code == 200 and answer.json()["verdict"] == "error"
            assert "wall-clock" in answer.json()["error"]["message"] or \
                "CPU" in answer.json()["error"]["message"]


def test_without_octave_the_answer_is_501_with_the_reason():
    env = {"PATH": os.path.dirname(sys.executable)}
    with running_server(env=env) as server, httpx.Client(base_url=server.url) as client:
        answer = client.post("/v1/grade", files=uploads(CORRECT["loops"]))
    assert answer.status_code == 501
    assert "Octave" in answer.json()["detail"][0]["msg"]
