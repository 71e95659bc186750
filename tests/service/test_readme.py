"""README's curl examples are real: each command runs against the live server and its answer
matches the output printed under it (numbers to 1e-12; '...' marks a trimmed output)."""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import httpx
import numpy as np

README = Path(__file__).resolve().parents[2] / "README.md"


def examples() -> list[tuple[str, list[str]]]:
    """(command, printed output lines) of every ``$ curl`` in README's console blocks."""
    blocks = re.findall(r"```console\n(.*?)```", README.read_text(), flags=re.S)
    found = []
    for block in blocks:
        lines = block.splitlines()
        i = 0
        while i < len(lines):
            if not lines[i].startswith("$ curl"):
                i += 1
                continue
            command = lines[i][2:]
            while command.endswith("\\"):
                i += 1
                command = command[:-1] + " " + lines[i].strip()
            i += 1
            output = []
            while i < len(lines) and lines[i].strip() and not lines[i].startswith("$ "):
                output.append(lines[i])
                i += 1
            found.append((command, output))
    return found


def run_curl(command: str, base_url: str) -> str:
    """Run a README curl line (``-s``, ``-X``, ``-H``, ``-d``, an optional ``| head -N``)."""
    command, _, pipe = command.partition("|")
    command = command.split("#")[0]
    words = shlex.split(command)[1:]
    method, headers, data, url = "GET", {}, None, None
    while words:
        word = words.pop(0)
        if word == "-s":
            continue
        if word == "-X":
            method = words.pop(0)
        elif word == "-H":
            key, _, value = words.pop(0).partition(":")
            headers[key.strip()] = value.strip()
        elif word == "-d":
            data = words.pop(0)
        else:
            url = word
    assert url is not None and url.startswith("localhost:8000")
    response = httpx.request(method, base_url + url.removeprefix("localhost:8000"),
                             headers=headers, content=data, timeout=30)
    text = response.text
    if pipe.strip().startswith("head -"):
        text = "\n".join(text.splitlines()[: int(pipe.strip().split("-")[1])])
    return text


def same_json(got, expected) -> bool:
    if isinstance(expected, dict):
        return isinstance(got, dict) and got.keys() == expected.keys() and all(
            same_json(got[k], v) for k, v in expected.items())
    if isinstance(expected, list):
        return isinstance(got, list) and len(got) == len(expected) and all(
            same_json(g, e) for g, e in zip(got, expected, strict=True))
    if isinstance(expected, float) and isinstance(got, int | float):
        return bool(np.isclose(got, expected, rtol=1e-12, atol=1e-12))
    return bool(got == expected)


def test_readme_has_curl_examples_for_every_endpoint():
    """Every path of the OpenAPI document (read from the app, not typed here) has a curl."""
    from service.app import create_app

    commands = [command.split("#")[0].split("|")[0] for command, _ in examples()]
    # and the curl lines of sh blocks (a multipart upload, whose answer needs Octave)
    commands += [line for block in re.findall(r"```sh\n(.*?)```", README.read_text(), flags=re.S)
                 for line in block.splitlines() if line.startswith("curl ")]
    urls = [next(w for w in shlex.split(c) if w.startswith("localhost:8000")) for c in commands]
    served = {url.removeprefix("localhost:8000") for url in urls}
    pattern = {path: re.compile("^" + re.sub(r"\\{[^}]+\\}", "[^/]+", re.escape(path)) + "$")
               for path in create_app().openapi()["paths"]}
    missing = [path for path, regex in pattern.items()
               if not any(regex.match(url) for url in served)]
    assert missing == []


def test_readme_curl_outputs_are_real(server):
    """Each printed answer is the answer; where ``...`` trims it, each piece between them
    stands in the answer, in order."""
    for command, printed in examples():
        answer = run_curl(command, server.url)
        text = "\n".join(printed)
        if "..." in text:
            at = 0
            for piece in (p.strip(", ") for p in text.split("...")):
                found = answer.find(piece, at)
                assert found >= 0, (command, piece)
                at = found + len(piece)
        elif text.startswith(("{", "[")):
            assert same_json(json.loads(answer), json.loads(text)), command
        else:
            assert answer == text, command


def test_readme_library_examples_run(capsys):
    """README's Python blocks run as written, in order, in one namespace; the first prints
    the assignment's bTe, and the analysis finds rank 4 at q = 0."""
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    namespace: dict = {}
    with np.printoptions():  # the example sets print options: keep them to this test
        for block in blocks:
            exec(compile(block, "README.md", "exec"), namespace)
    printed = capsys.readouterr().out
    assert "-0.7039" in printed and "0.5155" in printed
    assert namespace["result"].rank == 4


def test_readme_is_for_users_and_its_links_resolve():
    """Under 400 lines (design notes and benchmark logs live in docs/ and benchmarks/), and
    every relative link names a file of the repository (and a heading there, with #)."""
    text = README.read_text()
    assert len(text.splitlines()) < 400
    root = README.parent
    for target in re.findall(r"\]\(((?!https?:)[^)]+)\)", text):
        path, _, anchor = target.partition("#")
        assert (root / path).is_file(), target
        if anchor:
            headings = re.findall(r"^#+ (.+)$", (root / path).read_text(), flags=re.M)
            slugs = {re.sub(r"[^\w\- ]", "", h).strip().lower().replace(" ", "-")
                     for h in headings}
            assert anchor in slugs, target
