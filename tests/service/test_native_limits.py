"""The validators that check the settings' limits natively (:func:`service.api.limits.
validator`) give what the schema's own validators, which call each Limit, give: the same
models for valid requests and the same errors, under the default settings and small ones;
and a large body is parsed without the garbage collector scanning the heap."""

from __future__ import annotations

import gc
from typing import Any

import orjson
import pytest
from pydantic import ValidationError

from service.api import limits, pipeline
from service.api.chains import ChainCache, ChainResolver
from service.api.operations import OPERATIONS
from service.settings import Settings

SMALL = Settings(max_links=4, max_configurations=3, max_name_length=8,
                 max_workspace_samples=50)
DEFAULT = Settings()
I4 = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.1], [0.0, 0.0, 0.0, 1.0]]


def links(n: int, name: str = "j") -> list[dict[str, Any]]:
    return [{"transform": I4, "joint": "revolute", "name": f"{name}{k}"} for k in range(n)]


REQUESTS: list[tuple[str, dict[str, Any]]] = [
    ("jacobian", {"robot": "panda", "q": [0.1] * 7}),
    ("jacobian", {"robot": "panda", "q": [[0.1] * 7] * 2}),
    ("jacobian", {"chain": {"links": links(3)}, "q": [0.0] * 3, "frame": 2}),
    ("jacobian", {"chain": {"links": links(3)}, "q": [[0.0] * 9] * 2}),  # rows over 4 and 7
    ("jacobian", {"chain": {"links": links(3)}, "q": [[0.0] * 300] * 2}),  # over 256
    ("jacobian", {"chain": {"links": links(3)}, "q": [0.0] * 300}),
    ("jacobian", {"chain": {"links": links(6)}, "q": [0.0] * 6}),  # 6 links: over 4
    ("jacobian", {"robot": "panda", "q": [[0.1] * 7] * 5}),  # 5 configurations: over 3
    ("jacobian", {"robot": "panda", "frame": 9}),  # a frame index over 4 + 1
    ("jacobian", {"robot": "panda", "frame": "a-very-long-frame-name"}),
    ("geometry", {"chain": {"links": links(2, name="a-very-long-joint-name")}, "q": [0, 0]}),
    ("geometry", {"chain": {"dh": {"rows": [{"a": 0, "alpha": 0, "d": 0, "theta": 0}] * 5}},
                  "q": [0] * 5, "frames": [0, 1, 2, 3, 4, 0, 1]}),
    ("ik", {"robot": "panda", "goals": [{"position": [0.3, 0, 0.5]}] * 4}),
    ("workspace", {"robot": "panda", "samples": 60}),
    ("workspace", {"robot": "panda", "samples": 40}),
    ("simulate", {"robot": "panda", "goal": {"position": [0.3, 0, 0.5]},
                  "velocity_limits": [1.0] * 9}),
    ("trajectory", {"robot": "panda", "q1": [0.1] * 7, "duration": 1.0, "samples": 5}),
    ("trajectory", {"robot": "panda", "via": [[0.1] * 7] * 3, "durations": [1.0] * 2,
                    "blend": 0.1, "acceleration_limits": [1.0] * 9}),
]


def outcome(validator: Any, data: dict[str, Any], settings: Settings) -> Any:
    """The model validated (as a dict), or every error with its type, place, text and
    context."""
    try:
        return validator.validate_python(data, context=settings).model_dump(warnings=False)
    except ValidationError as exc:
        return [(e["type"], e["loc"], e["msg"], repr(e.get("ctx"))) for e in exc.errors()]


@pytest.mark.parametrize("settings", [DEFAULT, SMALL], ids=["default", "small"])
@pytest.mark.parametrize(("name", "data"), REQUESTS)
def test_native_limits_validate_as_the_schemas_own(settings, name, data):
    model = OPERATIONS[name].model
    native = outcome(limits.validator(model, settings), data, settings)
    assert native == outcome(model.__pydantic_validator__, data, settings)


def test_every_limit_of_a_request_becomes_a_constraint():
    """No Limit is left as a call in any operation's native validator (pydantic names each
    call after its function: ``function-after[_check(), ...]``)."""
    for operation in OPERATIONS.values():
        assert "[_check()" in repr(operation.model.__pydantic_validator__)
        assert "[_check()" not in repr(limits.validator(operation.model, SMALL))


def test_a_list_too_long_is_refused_for_its_length_before_its_items():
    """Where the schema's own validator checked a list's length only once its items passed,
    the native one refuses a list too long at once (its items unvalidated): a DH table of 5
    rows under max_links 4, with 7 frames (over 4 + 1), the last two beyond frame 4."""
    data = {"chain": {"dh": {"rows": [{"a": 0, "alpha": 0, "d": 0, "theta": 0}] * 5}},
            "q": [0] * 5, "frames": [0, 1, 2, 3, 4, 5, 6]}
    errors = outcome(limits.validator(OPERATIONS["geometry"].model, SMALL), data, SMALL)
    assert [(kind, loc) for kind, loc, _, _ in errors] == [
        ("too_long", ("chain", "dh", "rows")), ("too_long", ("frames",))]
    assert errors[1][2] == "List should have at most 5 items after validation, not 7"


def test_the_validator_follows_the_settings_bounds():
    model = OPERATIONS["jacobian"].model
    assert limits.validator(model, SMALL) is limits.validator(model, Settings(
        max_links=4, max_configurations=3, max_name_length=8, max_workspace_samples=50))
    assert limits.validator(model, SMALL) is not limits.validator(model, DEFAULT)


def test_a_large_body_is_parsed_without_collections_and_the_collector_resumes(monkeypatch):
    """100,000 configurations: gc's own callbacks count no collection during the parse (with
    the pause lifted, the same parse sets off some); the collector is on after it, and after
    a refusal; what the parse allocated is left to one young collection after it."""
    body = orjson.dumps({"robot": "panda", "q": [[0.1] * 7] * 100_000})
    resolver = ChainResolver(Settings(max_configurations=200_000), ChainCache(8))
    state = {"inside": False, "during": 0}

    def count(phase: str, info: dict[str, int]) -> None:
        if phase == "start" and state["inside"]:
            state["during"] += 1

    real_parse = pipeline._parse

    def watched(*args: Any) -> Any:  # the parse itself, inside the pause
        state["inside"] = True
        try:
            return real_parse(*args)
        finally:
            state["inside"] = False

    monkeypatch.setattr(pipeline, "_parse", watched)

    def parse(text: bytes) -> Any:
        return pipeline.parse("jacobian", text, resolver)

    gc.callbacks.append(count)
    try:
        parsed = parse(body)
        assert state["during"] == 0 and gc.isenabled()
        assert len(parsed.request.q) == 100_000
        with pytest.raises(pipeline.Invalid):
            parse(body.replace(b"0.1]", b"true]", 1))
        assert state["during"] == 0 and gc.isenabled()
        monkeypatch.setattr(pipeline, "GC_PAUSE_BYTES", len(body))
        parse(body)
        assert state["during"] > 0  # what the pause spares
    finally:
        gc.callbacks.remove(count)


def test_after_warming_no_request_builds_a_validator(monkeypatch):
    """The app and each compute process warm their settings' validators at start: a request
    of every operation then parses without building one."""
    resolver = ChainResolver(Settings(max_links=5), ChainCache(8))
    pipeline.warm(resolver)

    def build(*args: object) -> None:
        raise AssertionError("a validator was built for a request")

    monkeypatch.setattr(limits, "_validator", build)
    for name in OPERATIONS:
        with pytest.raises(pipeline.Invalid):  # {} is no valid request of any operation
            pipeline.parse(name, b"{}", resolver)
