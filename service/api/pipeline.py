"""A request's way from its body's bytes to its answer's bytes, in three steps that every
process shares, so that the event loop and the compute processes give byte-identical answers:

1. :func:`parse`: refuse by size what cannot be parsed within the budgets, parse (duplicate
   keys, NaN and Infinity refused), validate strictly under the running settings' limits;
2. :func:`plan`: the operation's cost from the request and its chain's size, before the chain
   is built; refused beyond the budgets; small enough for the event loop or not;
3. :func:`compute`: resolve the chain (through the cache), run the operation, encode.

The dispatch (:mod:`service.server.dispatch`) runs steps 1 and 2 once, on the event loop or in
a compute process, and step 3 where the plan says; a plan made on the loop travels to a
compute process as it is (nothing is parsed twice). Every client error becomes its 4xx.
"""

from __future__ import annotations

import gc
import logging
from typing import Any, NamedTuple

import jiter
import orjson
from pydantic import BaseModel, ValidationError

from kinematics import KinematicsError
from service.api import budget, limits
from service.api.answer import Answer, error_answer, internal_error
from service.api.chains import ChainResolver, Resolved, chain_key
from service.api.errors import (
    RequestError,
    check_sizes,
    error_body,
    json_error,
    located,
    validation_details,
)
from service.api.operations import OPERATIONS

log = logging.getLogger("kinematics.service")

class Parsed(NamedTuple):
    """A body parsed and validated: its operation's name, the request, the canonical key of
    its inline chain (the cache's), and the body's size (bytes, for the working memory)."""

    name: str
    request: BaseModel
    chain_key: bytes | None
    body_bytes: int


class Plan(NamedTuple):
    """A request costed within its budgets: its working-memory estimate (bytes), whether it
    is small enough to be answered on the event loop, and then its chain if it was at hand (a
    plan that travels to a compute process carries none: that process resolves it)."""

    parsed: Parsed
    work_bytes: int
    loop: bool
    resolved: Resolved | None = None


GC_PAUSE_BYTES = 64 * 1024
"""Bodies over this size are parsed and validated with the cyclic garbage collector paused:
the parse makes a list per configuration, all of them live, and the collections they set off
scan the whole heap again and again (100,000 configurations: 0.40 s of collections in a
0.46 s parse). A parse makes no reference cycles, so pausing leaves no garbage behind."""


def parse(name: str, body: bytes, resolver: ChainResolver) -> Parsed:
    """Step 1: the body of operation ``name`` parsed and validated (:class:`RequestError`
    for any client error; :class:`Invalid` for pydantic's errors, all of them)."""
    if len(body) <= GC_PAUSE_BYTES or not gc.isenabled():
        return _parse(name, body, resolver)
    gc.disable()
    try:
        return _parse(name, body, resolver)
    finally:
        gc.enable()


def _parse(name: str, body: bytes, resolver: ChainResolver) -> Parsed:
    settings = resolver.settings
    budget.check_body(settings, body)
    data, key = _without_known_chain(body, resolver)
    if data is None:
        try:
            data = jiter.from_json(body, catch_duplicate_keys=True, allow_inf_nan=False,
                                   cache_mode="keys")
        except ValueError as exc:
            loc, msg = json_error(body, exc)
            raise RequestError(loc, msg, "json_invalid") from None
        check_sizes(data, settings)
        raw_chain = data.get("chain") if isinstance(data, dict) else None
        key = chain_key(raw_chain) if isinstance(raw_chain, dict) else None
        known = None if key is None else resolver.known(key, body)
        if known is not None:  # validated before, the very same content
            data = {**data, "chain": known}
    try:  # the schema's limits: the running settings' (service.api.limits)
        request = limits.validator(OPERATIONS[name].model, settings).validate_python(
            data, context=settings)
    except ValidationError as exc:
        raise Invalid(validation_details(exc, ("body",))) from None
    return Parsed(name, request, key, len(body))


def _without_known_chain(body: bytes, resolver: ChainResolver) -> tuple[Any, bytes | None]:
    """A body whose chain is written as one seen before, parsed without it, the chain's
    validated definition in its place, and the chain's key; ``(None, None)`` for any other
    body, or any doubt (a duplicate ``chain`` key, a syntax error: the whole body's parse
    tells them)."""
    seen = resolver.known_text(body)
    if seen is None:
        return None, None
    key, spec, rest = seen
    try:
        data = jiter.from_json(rest, catch_duplicate_keys=True, allow_inf_nan=False,
                               cache_mode="keys")
    except ValueError:
        return None, None
    if not isinstance(data, dict) or "chain" in data:
        return None, None
    check_sizes(data, resolver.settings)
    data["chain"] = spec
    return data, key


def plan(parsed: Parsed, resolver: ChainResolver) -> Plan:
    """Step 2: the request's cost, refused beyond its budgets, before its chain is built."""
    operation = OPERATIONS[parsed.name]
    found = resolver.at_hand(parsed.request, parsed.chain_key)
    try:
        cost = operation.cost(parsed.request, resolver.size(parsed.request, found))
    except KinematicsError as exc:
        raise located(exc, ("body",)) from exc
    work = budget.check(resolver.settings, cost, parsed.body_bytes)
    loop = operation.loop and budget.fits_loop(cost)
    return Plan(parsed, work, loop, found if loop else None)


def compute(planned: Plan, resolver: ChainResolver) -> Answer:
    """Step 3: the answer, its chain resolved (built, or found in the cache)."""
    parsed = planned.parsed
    try:
        resolved = planned.resolved or resolver.resolve(parsed.request, parsed.chain_key)
        result = OPERATIONS[parsed.name].function(parsed.request, resolved)
    except KinematicsError as exc:  # any library error not located more precisely
        raise located(exc, ("body",)) from exc
    result.work_bytes = planned.work_bytes
    return result


def prepare(name: str, body: bytes, resolver: ChainResolver) -> Plan | Answer:
    """Steps 1 and 2: the request's plan, or the answer that refuses it."""
    try:
        return plan(parse(name, body, resolver), resolver)
    except Exception as exc:
        return refusal(exc, name)


def finish(planned: Plan, resolver: ChainResolver) -> Answer:
    """Step 3, every error answered."""
    try:
        return compute(planned, resolver)
    except Exception as exc:
        return refusal(exc, planned.parsed.name)


def warm(resolver: ChainResolver) -> None:
    """Build every operation's validator for the resolver's settings (about 1 ms each), so
    that no first request of an operation waits for its own."""
    for operation in OPERATIONS.values():
        limits.validator(operation.model, resolver.settings)


def answer(name: str, body: bytes, resolver: ChainResolver) -> Answer:
    """The three steps at once (a compute process answering a body it was sent)."""
    try:
        return compute(plan(parse(name, body, resolver), resolver), resolver)
    except Exception as exc:
        return refusal(exc, name)


def answer_on_loop(name: str, body: bytes, resolver: ChainResolver) -> Answer | Plan:
    """The three steps for a plan small enough for the event loop: its answer (or the one
    that refuses the request); the plan itself for a compute process to :func:`finish`."""
    try:
        planned = plan(parse(name, body, resolver), resolver)
        return compute(planned, resolver) if planned.loop else planned
    except Exception as exc:
        return refusal(exc, name)


def refusal(exc: Exception, name: str) -> Answer:
    """The answer to what a step raised (called where it is caught): a client error's 4xx,
    503 for memory running out, 500 for a defect of ours (logged, with its traceback)."""
    if isinstance(exc, RequestError):
        return error_answer(exc)
    if isinstance(exc, Invalid):
        return Answer(orjson.dumps({"detail": exc.details}), status=422, refusal="validation")
    if isinstance(exc, MemoryError):
        log.error("out of memory answering %s", name)
        return Answer(error_body((), "the server ran out of memory for this request; ask for "
                                 "less", "out_of_memory"), status=503, refusal="out_of_memory",
                      headers={"retry-after": "10"})
    log.exception("internal error answering %s", name)
    return internal_error()


class Invalid(Exception):  # noqa: N818 (the request is invalid, not the code)
    """A body that fails validation, with every error pydantic found (``{loc, msg, type}``)."""

    def __init__(self, details: list[dict[str, object]]) -> None:
        super().__init__(details)
        self.details = details
