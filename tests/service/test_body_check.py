"""The body's check before parsing (service.api.budget.check_body) refuses exactly the bodies
its rule names, also where it skips a scan because the body is too short to pass a bound:
more ``"transform"`` keys than ``3 × max_links + 8``, else a parse estimated over the working
memory budget (the body's bytes, plus one parsed number a comma and one more)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from service.api import budget
from service.api.errors import RequestError
from service.settings import Settings

SMALL = Settings(max_links=1, max_work_bytes=5_000)
"""At most 11 "transform" keys (a 132-byte body may hold 12), and a budget that a body of
76 commas passes."""


def _refusal(body: bytes, limits: Settings) -> str | None:
    """The rule, counted in full."""
    if body.count(b'"transform"') > 3 * limits.max_links + 8:
        return "too_many_links"
    if len(body) + budget.PARSED_NUMBER_BYTES * (body.count(b",") + 1) > limits.work_budget:
        return "work_too_large"
    return None


def _checked(body: bytes, limits: Settings) -> str | None:
    try:
        budget.check_body(limits, body)
    except RequestError as exc:
        return exc.type
    return None


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from([b'"transform"', b",", b"x", b'"transform",', b" "]),
                max_size=40))
def test_every_body_is_refused_by_the_rule_and_only_by_it(pieces):
    body = b"".join(pieces)
    assert _checked(body, SMALL) == _refusal(body, SMALL)


@pytest.mark.parametrize(("body", "refusal"), [
    (b'"transform"' * 11, None),                 # 121 bytes: 11 keys, the most
    (b'"transform"' * 12, "too_many_links"),     # 132 bytes, the shortest body with 12
    (b"," * 75, None),                           # 75 + 64 × 76 = 4,939 bytes
    (b"," * 76, "work_too_large"),               # 76 + 64 × 77 = 5,004 > 5,000
    (b"x" * 76, None),                           # as long, without commas: one number
])
def test_the_bounds_hold_at_their_edges(body, refusal):
    assert _checked(body, SMALL) == refusal
