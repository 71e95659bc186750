"""The Dockerfile, checked without a Docker engine: its install step runs in a fresh virtual
environment and the service starts there exactly as the image's CMD starts it."""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import httpx
import pytest

from .server import running_server

ROOT = Path(__file__).resolve().parents[2]
VENV_IN_IMAGE = "/opt/venv"


def instructions() -> list[tuple[str, str]]:
    """(INSTRUCTION, arguments) in order, continuation lines joined, comments dropped."""
    text = (ROOT / "Dockerfile").read_text()
    lines = [line for line in text.splitlines() if not line.lstrip().startswith("#")]
    joined = re.sub(r"\\\n\s*", " ", "\n".join(lines))
    result = []
    for line in joined.splitlines():
        if line.strip():
            word, _, rest = line.strip().partition(" ")
            result.append((word.upper(), rest.strip()))
    return result


def stages() -> list[list[tuple[str, str]]]:
    out: list[list[tuple[str, str]]] = []
    for instruction in instructions():
        if instruction[0] == "FROM":
            out.append([])
        out[-1].append(instruction)
    return out


def image_env() -> dict[str, str]:
    env: dict[str, str] = {}
    for word, args in stages()[-1]:
        if word == "ENV":
            for item in shlex.split(args):
                key, _, value = item.partition("=")
                env[key] = value
    return env


def test_image_shape():
    build, final = stages()
    assert build[0][1].startswith("python:3.11-slim") and final[0][1] == "python:3.11-slim"
    users = [args for word, args in final if word == "USER"]
    assert users and users[-1] not in ("root", "0")
    env = image_env()
    assert ("EXPOSE", env["KINEMATICS_PORT"]) in final
    health = next(args for word, args in final if word == "HEALTHCHECK")
    assert "/healthz" in health
    install = [args for word, args in build if word == "RUN"]
    assert any("pip install" in cmd and " -e " not in cmd for cmd in install)
    ignored = (ROOT / ".dockerignore").read_text().split()
    assert ".git" in ignored and "tests" in ignored


@pytest.mark.timeout(900)
def test_image_steps_in_a_fresh_venv(tmp_path):
    build, final = stages()
    context = tmp_path / "src"
    context.mkdir()
    for word, args in build:  # COPY the build context as the image does
        if word == "COPY":
            *sources, _ = shlex.split(args)
            for source in sources:
                src = ROOT / source
                if src.is_dir():
                    shutil.copytree(src, context / source,
                                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
                else:
                    shutil.copy2(src, context / source)
    venv = tmp_path / "venv"
    for word, args in build:
        if word == "RUN":
            command = args.replace(VENV_IN_IMAGE, str(venv))
            subprocess.run(command.replace("python -m venv", f"{sys.executable} -m venv", 1),
                           shell=True, cwd=context, check=True, timeout=840)
    # not an editable install: the package must not point back at the source tree
    where = "import service; print(service.__file__)"
    shown = subprocess.run([venv / "bin" / "python", "-c", where], capture_output=True,
                           text=True, check=True, cwd=tmp_path).stdout
    assert str(venv) in shown
    env = {**image_env()}
    env["PATH"] = env["PATH"].replace(VENV_IN_IMAGE, str(venv)).replace("$PATH",
                                                                        os.environ["PATH"])
    cmd = json.loads(next(args for word, args in final if word == "CMD"))
    health = next(args for word, args in final if word == "HEALTHCHECK")
    health_cmd = json.loads(health[health.index("CMD") + 3:].strip())
    # the image binds 0.0.0.0; the test keeps to loopback (running_server sets the address)
    env.pop("KINEMATICS_HOST")
    env.pop("KINEMATICS_PORT")
    with running_server(command=[shutil.which(cmd[0], path=env["PATH"]), *cmd[1:]],
                        env=env) as server:
        port = server.url.rsplit(":", 1)[1]
        probe_env = {**os.environ, **env, "KINEMATICS_PORT": port}
        probe = subprocess.run([shutil.which(health_cmd[0], path=env["PATH"]), *health_cmd[1:]],
                               env=probe_env, timeout=30, check=False)
        assert probe.returncode == 0
        r = httpx.post(f"{server.url}/v1/report", json={"robot": "assignment2"}, timeout=30)
        assert r.status_code == 200 and "0.7039" in r.text  # templates shipped in the package
