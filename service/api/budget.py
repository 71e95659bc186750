"""What one request may cost, judged from the request before the work it asks for.

Three measures, each with its bound:

- **answer size**: the floats it returns × :data:`BYTES_PER_NUMBER` against
  ``max_response_bytes`` (422 ``response_too_large``);
- **compute time**: link steps (one link's transform and Jacobian column for one
  configuration, about 20 ns) decide whether it may run on the event loop or goes to a compute
  process (:func:`fits_loop`);
- **working memory**: the parsed body, the arrays the operation allocates and the encoded
  answer, against the worker's working-memory budget (422 ``work_too_large``). The body's share
  is bounded from its commas before it is parsed.

Every factor was measured (peak resident memory of a compute process, see
``tests/service/test_work_memory.py``, which holds the estimates above the measured peaks).
"""

from __future__ import annotations

from typing import NamedTuple

from service.api.errors import RequestError
from service.settings import Settings

BYTES_PER_NUMBER = 25
"""Upper bound of one float64 in the answer's JSON: '-1.2345678901234567e-123,'."""
PARSED_NUMBER_BYTES = 64
"""Memory one number of the body holds once parsed and validated: its Python float (24 B),
its slots in the parsed and validated lists (16 B), its place in q's arrays (16 B). Measured:
61 B, whether the number is written ``0`` or ``-0.12345678901234567``."""
ARRAY_BYTES = 8
"""Memory one float of the answer's arrays holds before it is encoded (copies of them are an
operation's working floats)."""
INLINE_RESPONSE_BYTES = 256 * 1024
"""Requests whose answer is estimated below this (and whose work is small) are answered on
the event loop: well under a millisecond of work."""
INLINE_LINK_STEPS = 50_000
"""…and whose configurations × links stay below this."""


class Cost(NamedTuple):
    """A request's cost, estimated from the request and its chain before any work.

    ``numbers``: floats in the answer; ``link_steps``: compute time in link steps;
    ``inputs``: numbers of the request that stay parsed while it computes (q, rates, goals);
    ``floats``: working floats beyond the answer's own arrays (e.g. every frame's pose when only
    the tool's is returned)."""

    numbers: int
    link_steps: int
    inputs: int = 0
    floats: int = 0

    def work_bytes(self, body_bytes: int) -> int:
        """Peak working memory (bytes) of the request, its body of ``body_bytes`` included."""
        return (body_bytes + PARSED_NUMBER_BYTES * self.inputs + 8 * self.floats
                + (ARRAY_BYTES + BYTES_PER_NUMBER) * self.numbers)


_TRANSFORM = b'"transform"'


def check_body(settings: Settings, body: bytes) -> None:
    """Refuse, before parsing it (two C scans of its bytes: milliseconds for 16 MiB), a body
    that holds more links than a chain may have, or whose parse alone would pass the memory
    budget.

    - Links: each has one ``"transform"`` key, and a valid request names ``"transform"`` at
      most three times a link (the key, the link's name, a frame asked for). Parsing a 14 MB
      body of 200,000 links only to count them took a second.
    - Memory: a number at most per comma, plus one, each :data:`PARSED_NUMBER_BYTES`.

    A body too short to pass a bound (every byte of it a comma, or every 11 bytes a
    ``"transform"``) is not scanned for it: most bodies are a few kilobytes."""
    size, most = len(body), 3 * settings.max_links + 8
    if size >= len(_TRANSFORM) * (most + 1) and (count := body.count(_TRANSFORM)) > most:
        raise RequestError(("body", "chain", "links"), f"a chain may have at most "
                           f"{settings.max_links} links; this body holds {count:,} "
                           "\"transform\" keys (setting KINEMATICS_MAX_LINKS)",
                           "too_many_links")
    if size + PARSED_NUMBER_BYTES * (size + 1) <= settings.work_budget:
        return
    estimate = size + PARSED_NUMBER_BYTES * (body.count(b",") + 1)
    if estimate > settings.work_budget:
        raise RequestError(("body",), _too_much(settings, estimate, "parsing this body "
                                                 f"({len(body):,} bytes)"), "work_too_large")


def check(settings: Settings, cost: Cost, body_bytes: int) -> int:
    """Refuse a request whose answer or working memory would pass its budget, before any
    work. Returns the working-memory estimate (bytes)."""
    limit = settings.max_response_bytes
    estimate = cost.numbers * BYTES_PER_NUMBER
    if estimate > limit:
        raise RequestError(
            ("body",), f"the answer would be about {estimate:,} bytes ({cost.numbers:,} "
            f"numbers), over the limit of {limit:,} bytes (setting "
            "KINEMATICS_MAX_RESPONSE_BYTES); ask for fewer configurations, frames or outputs",
            "response_too_large")
    work = cost.work_bytes(body_bytes)
    if work > settings.work_budget:
        raise RequestError(("body",), _too_much(settings, work, "this request"),
                           "work_too_large")
    return work


def fits_loop(cost: Cost) -> bool:
    """Whether a request this costly may be answered on the event loop (well under a
    millisecond), rather than in a compute process."""
    return (cost.numbers * BYTES_PER_NUMBER <= INLINE_RESPONSE_BYTES
            and cost.link_steps <= INLINE_LINK_STEPS)


def _too_much(settings: Settings, estimate: int, what: str) -> str:
    return (f"{what} would need about {estimate / 2**20:,.0f} MiB of working memory, over "
            f"the limit of {settings.work_budget / 2**20:,.0f} MiB (setting "
            f"KINEMATICS_MAX_WORK_BYTES, by default derived from KINEMATICS_MEMORY_BYTES); ask "
            "for fewer configurations, goals or outputs, or in several requests")
