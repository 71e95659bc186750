"""An inline chain found by its text: the body without it is the body without its chain
member (as the JSON parser reads the whole body), the answers are the full parse's, byte for
byte, and anything in doubt is left to the full parse."""

from __future__ import annotations

import json

import jiter
import orjson
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kinematics as K
from service.api import pipeline
from service.api.chain_texts import ChainTexts
from service.api.chains import ChainCache, ChainResolver
from service.settings import Settings as ServiceSettings

CHAIN = orjson.dumps(K.chain_to_dict(K.assignment_arm().chain))
KEY = b"the chain's canonical key"


def _parsed(body: bytes) -> object:
    return jiter.from_json(body, catch_duplicate_keys=True)


def _learned(body: bytes) -> ChainTexts:
    texts = ChainTexts(4, 64 * 1024)
    texts.learn(body, KEY)
    assert len(texts) == 1
    return texts


@pytest.mark.parametrize("body", [
    b'{"chain": CHAIN, "q": Q}',
    b'{"chain":CHAIN,"q":Q}',  # as orjson and most clients write it
    b'{"chain":CHAIN ,"q":Q}',
    b'{"q": Q, "chain": CHAIN}',
    b'{"q": [Q], "chain" :\n CHAIN\t, "frame": "e", "rows": "linear_first"}',
    b'  {"frame": {"x": "}"}, "chain":CHAIN}',
    b'{"chain": CHAIN}',
])
def test_a_remembered_chain_is_cut_out_and_the_rest_parses_as_the_body_without_it(body):
    def sent(q: bytes) -> bytes:
        return body.replace(b"CHAIN", CHAIN).replace(b"Q", q)

    texts = _learned(sent(b"[0, 0, 0, 0, 0, 0, 0]"))
    for q in (b"[0, 0, 0, 0, 0, 0, 0]", b"[0.1, -2.5, 3, 0, 1e-3, 0.5, 7]"):
        found = texts.find(sent(q))  # the same chain text, any q
        assert found is not None
        key, rest = found
        whole = _parsed(sent(q))
        assert isinstance(whole, dict)
        assert key == KEY and _parsed(rest) == {k: v for k, v in whole.items() if k != "chain"}


@pytest.mark.parametrize("body", [
    b'{"frame": "chain", "chain": CHAIN, "q": [0, 0, 0, 0, 0, 0, 0]}',  # first: a value
    b'{"tool": {"chain": CHAIN}, "chain": CHAIN}',  # first: nested
    b'{"name": "a \\"quote\\"", "chain": CHAIN}',  # escapes before it
    b'[{"chain": CHAIN}]',  # not an object
    b'{"chain": CHAIN "q": []}',  # no comma after it
])
def test_what_the_bytes_do_not_tell_at_once_is_left_to_the_parser(body):
    body = body.replace(b"CHAIN", CHAIN)
    texts = _learned(b'{"chain": CHAIN}'.replace(b"CHAIN", CHAIN))
    assert texts.find(body) is None


def test_a_text_written_otherwise_is_not_found():
    texts = _learned(b'{"chain": CHAIN}'.replace(b"CHAIN", CHAIN))
    spaced = orjson.dumps(orjson.loads(CHAIN), option=orjson.OPT_INDENT_2)
    assert texts.find(b'{"chain": ' + spaced + b"}") is None
    assert texts.find(b'{"chain": ' + CHAIN[:-1] + b', "name": "x"}}') is None


def test_the_least_recently_used_text_goes_first():
    texts = ChainTexts(2, 64 * 1024)
    bodies = [b'{"chain": {"name": "chain number %d", "links": []}}' % i for i in range(3)]
    for i, body in enumerate(bodies[:2]):
        texts.learn(body, b"%d" % i)
    assert texts.find(bodies[0]) is not None  # used: the first is now the newest
    texts.learn(bodies[2], b"2")
    assert len(texts) == 2
    assert texts.find(bodies[1]) is None
    assert texts.find(bodies[0]) is not None and texts.find(bodies[2]) is not None


def _resolver(size: int = 8) -> ChainResolver:
    return ChainResolver(ServiceSettings(), ChainCache(size))


def _answers(resolver: ChainResolver, bodies: list[bytes]) -> list[tuple[int, bytes]]:
    return [(a.status, bytes(a.body)) for a in
            (pipeline.answer("jacobian", body, resolver) for body in bodies)]


def test_answers_are_the_full_parses_and_a_remembered_chain_is_not_parsed(monkeypatch):
    """Three bodies teach the resolver the chain (built, then its text learned); then bodies
    with other q, other options and errors are answered as a fresh resolver answers them
    (every body parsed whole), with the chain's canonical key never computed again."""
    first = [b'{"chain": %s, "q": [0, 0, 0, 0, 0, 0, 0]}' % CHAIN] * 2
    later = [
        b'{"chain": %s, "q": [0.3, -0.2, 0.1, 0.5, -0.4, 0.2, 0.9]}' % CHAIN,
        b'{"frame": 4, "chain": %s, "q": [[0.3, -0.2, 0.1, 0.5, -0.4, 0.2, 0.9]]}' % CHAIN,
        b'{"chain": %s, "q": [0.3, -0.2]}' % CHAIN,  # q of the wrong length: 422
        b'{"chain": %s, "q": [0, 0, 0, 0, 0, 0, 0], "q": [1]}' % CHAIN,  # duplicate key
        b'{"chain": %s, "q": [0, 0, 0, 0, 0, 0, 0], "chain": {"links": []}}' % CHAIN,
        b'{"chain": %s, "q": [0, 0, 0, 0, 0, 0, 0], "frame": "nowhere"}' % CHAIN,
    ]
    expected = _answers(_resolver(), first + later)
    resolver = _resolver()
    assert _answers(resolver, first) == expected[:2]
    assert len(resolver.texts) == 1

    keyed = pipeline.chain_key

    def not_again(raw: object) -> bytes | None:
        if isinstance(raw, dict) and len(raw.get("links", ())) == 7:
            raise AssertionError("the remembered chain was parsed and keyed again")
        return keyed(raw)

    monkeypatch.setattr(pipeline, "chain_key", not_again)
    assert _answers(resolver, later) == expected[2:]
    assert [status for status, _ in expected[2:]] == [200, 200, 422, 422, 422, 422]


def test_a_text_whose_chain_left_the_cache_is_parsed_again():
    resolver = _resolver(size=1)
    body = b'{"chain": %s, "q": [0, 0, 0, 0, 0, 0, 0]}' % CHAIN
    other = orjson.dumps({"chain": {"links": [{"transform": K.transform_from(
        K.rotation_from_ypr(0, 0, 0), [0, 0, 0.1]).tolist(), "joint": "revolute"}]},
        "q": [0.0]})
    expected = _answers(_resolver(), [body])
    _answers(resolver, [body, body, other])  # learned, then pushed out of the cache
    assert resolver.known_text(body) is None
    assert _answers(resolver, [body]) == expected


_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-10, 10) | st.text("{}[]\",:\\ ab", max_size=6),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(
        st.text("{}[]\",:\\ chain", max_size=6), inner, max_size=3), max_leaves=8)


@settings(max_examples=300, deadline=None)
@given(members=st.dictionaries(st.text("{}[]\",:\\ chainq", max_size=7).filter(
    lambda k: k != "chain"), _VALUES, max_size=4), place=st.integers(0, 4),
    indent=st.sampled_from([None, 1]), separators=st.sampled_from([(",", ":"), (", ", ": ")]))
def test_whatever_surrounds_the_chain_a_found_rest_is_the_body_without_it(members, place,
                                                                           indent, separators):
    """Bodies of any other members (keys and strings full of quotes, brackets, escapes and
    'chain'), the chain among them anywhere, written compactly or spread over lines: when the
    chain is found, the rest parses as the body without it (found or not, never wrong); with
    no escape and no other 'chain' before it, it is found."""
    items = list(members.items())
    items.insert(min(place, len(items)), ("chain", "CHAIN"))
    text = json.dumps(dict(items), indent=indent, separators=separators).encode()
    body = text.replace(b'"CHAIN"', CHAIN)
    texts = _learned(b'{"chain": %s}' % CHAIN)
    found = texts.find(body)
    if found is not None:
        assert _parsed(found[1]) == {k: v for k, v in _parsed(body).items() if k != "chain"}
    before = body[:body.index(CHAIN)]
    if b"\\" not in before and before.count(b'"chain"') == 1:  # nothing in doubt
        assert found is not None
