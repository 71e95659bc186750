"""An inline chain found in a body by its text, before the body is parsed.

A client that sends its robot inline sends the same chain text with every request, and only
q changes. Parsing that text (a hundred numbers for a 7-joint arm) and writing its canonical
key took half of such a request's parse. :class:`ChainTexts` remembers the texts, as they
appeared in bodies, of chains the chain cache holds; a body whose top-level ``"chain"`` value
is one of them is parsed without it, and the cached definition takes its place.

Only what can be told from the bytes at once is taken: the first ``"chain"`` in the body,
at the top level (no backslash before it, an even number of quotes, one object open and
every array closed), its value a remembered text, followed by ``,`` or ``}``. Anything else
is parsed whole, as before, so a duplicate ``"chain"`` key, a nested one, escapes or another
spelling of the same chain are told apart exactly as the full parse tells them.
"""

from __future__ import annotations

import json
import re
from collections import OrderedDict

_STRINGS = re.compile(rb'"[^"]*"')
_KEY = b'"chain"'
_FIRST = b'{"chain":'
_SPACE = b" \t\r\n"
_START = 32
"""Bytes of a text's start that index it (texts with the same start are told apart whole;
shorter texts, of chains with nothing in them, are not kept)."""


class ChainTexts:
    """Chain texts seen in bodies, each with the canonical key of its chain (the chain
    cache's), the ``size`` most recently used kept; texts over ``max_bytes`` are not (so at
    most ``size × max_bytes``: 8 MiB at the default 128 × 64 KiB)."""

    def __init__(self, size: int, max_bytes: int) -> None:
        self.size, self.max_bytes = size, max_bytes
        self._keys: OrderedDict[bytes, bytes] = OrderedDict()
        self._by_start: dict[bytes, list[bytes]] = {}

    def __len__(self) -> int:
        return len(self._keys)

    def find(self, body: bytes) -> tuple[bytes, bytes] | None:
        """``(key, rest)`` when the body's top-level chain is a remembered text: its chain's
        canonical key, and the body without the chain member (still to be parsed)."""
        if not self._keys:
            return None
        found = _chain_value(body)
        if found is None:
            return None
        key_at, start = found
        for text in self._by_start.get(body[start:start + _START], ()):
            if body.startswith(text, start):
                rest = _without(body, key_at, start + len(text))
                if rest is None:
                    return None
                self._keys.move_to_end(text)
                return self._keys[text], rest
        return None

    def learn(self, body: bytes, key: bytes) -> None:
        """Remember the text of ``body``'s top-level chain (a body that parsed and validated,
        whose chain's canonical key is ``key``), if it can be found from the bytes alone."""
        if self.size == 0 or not body.isascii():  # byte and character offsets agree
            return
        found = _chain_value(body)
        if found is None:
            return
        start = found[1]
        try:
            _, end = json.JSONDecoder().raw_decode(body.decode("ascii"), start)
        except ValueError:
            return
        text = body[start:end]
        if not _START <= len(text) <= self.max_bytes or text in self._keys \
                or _without(body, found[0], end) is None:
            return
        self._keys[text] = key
        self._by_start.setdefault(text[:_START], []).append(text)
        if len(self._keys) > self.size:
            oldest, _ = self._keys.popitem(last=False)
            same = self._by_start[oldest[:_START]]
            same.remove(oldest)
            if not same:
                del self._by_start[oldest[:_START]]


def _chain_value(body: bytes) -> tuple[int, int] | None:
    """Where the body's first ``"chain"`` key is and where its value starts, if that key is
    surely a member of the top-level object; else None."""
    if body.startswith(_FIRST):  # the first member, written tight: most clients' bodies
        key_at, start = 1, len(_FIRST)
    else:
        key_at = body.find(_KEY)
        if key_at < 0:
            return None
        before = body[:key_at]
        if before.strip(_SPACE) != b"{":  # not the first member (a client's usual order)
            if b"\\" in before or before.count(b'"') % 2:
                return None  # escapes, or inside a string: leave it to the parser
            # the structure: one object open, every array closed
            bare = _STRINGS.sub(b"", before)
            if bare.lstrip(_SPACE)[:1] != b"{" or bare.count(b"{") - bare.count(b"}") != 1 \
                    or bare.count(b"[") != bare.count(b"]"):
                return None
        colon = key_at + len(_KEY)
        while colon < len(body) and body[colon] in _SPACE:
            colon += 1
        if body[colon:colon + 1] != b":":
            return None  # "chain" as a value, not a key
        start = colon + 1
    while start < len(body) and body[start] in _SPACE:
        start += 1
    return key_at, start


def _without(body: bytes, key_at: int, end: int) -> bytes | None:
    """The body without its member from ``key_at`` (the key) to ``end`` (after the value)."""
    if key_at == 1 and body[end:end + 1] == b",":  # the first member, a comma right after
        return b"{" + body[end + 1:]
    before, after = body[:key_at].rstrip(_SPACE), body[end:].lstrip(_SPACE)
    if after[:1] == b",":
        return before + b" " + after[1:] if before.endswith((b"{", b",")) else None
    if after[:1] == b"}":
        if before.endswith(b","):
            return before[:-1] + after
        return before + after if before.endswith(b"{") else None
    return None
