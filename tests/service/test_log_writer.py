"""Log lines written in batches by one writer thread (service.server.log_writer): in order,
within their delay, a warning at once, a full batch early, a slow stderr slowing its callers
rather than growing without bound, everything written at close, and one thread however many
batches."""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Iterator

import pytest

from service.server.log_writer import BufferedStderrHandler
from tests.docker.docker import wait_for


class Stream:
    """A stderr that keeps each write with its time; ``gate`` (when given) holds every write
    until it is set."""

    def __init__(self, gate: threading.Event | None = None) -> None:
        self.writes: list[tuple[float, str]] = []
        self.gate = gate

    def write(self, text: str) -> None:
        if self.gate is not None:
            self.gate.wait(10)
        self.writes.append((time.monotonic(), text))

    def flush(self) -> None:
        pass

    def lines(self) -> list[str]:
        return "".join(text for _, text in self.writes).splitlines()


def _wait_for(condition, what: str) -> None:
    wait_for(condition, 5, what, interval=0.005)  # bounded; fails the test beyond


@pytest.fixture
def handlers() -> Iterator[list[BufferedStderrHandler]]:
    made: list[BufferedStderrHandler] = []
    yield made
    for handler in made:
        handler.close()


def _handler(made: list[BufferedStderrHandler], stream: Stream,
             **options: float) -> BufferedStderrHandler:
    handler = BufferedStderrHandler(stream=stream, **options)  # type: ignore[arg-type]
    made.append(handler)
    return handler


def test_lines_are_written_in_order_in_one_write_within_their_delay(handlers):
    stream = Stream()
    handler = _handler(handlers, stream, delay=0.2)
    start = time.monotonic()
    for i in range(10):
        handler.write(f"line {i}")
    assert stream.writes == []  # waiting, not written by the caller
    _wait_for(lambda: stream.writes, "the batch written")
    assert len(stream.writes) == 1
    assert 0.15 <= stream.writes[0][0] - start < 2.0
    assert stream.lines() == [f"line {i}" for i in range(10)]


def test_a_warning_is_written_at_once_after_the_lines_before_it(handlers):
    stream = Stream()
    handler = _handler(handlers, stream, delay=30)
    handler.setFormatter(logging.Formatter("%(levelname)s %(message)s"))
    handler.write("an access line")
    handler.handle(logging.makeLogRecord({"levelno": logging.WARNING, "levelname": "WARNING",
                                          "msg": "a warning"}))
    assert stream.lines() == ["an access line", "WARNING a warning"]  # by the caller


def test_a_full_batch_is_written_before_its_delay(handlers):
    stream = Stream()
    handler = _handler(handlers, stream, delay=30, capacity=5)
    for i in range(5):
        handler.write(f"line {i}")
    _wait_for(lambda: stream.writes, "the full batch written")
    assert stream.lines() == [f"line {i}" for i in range(5)]


def test_a_slow_stderr_holds_its_callers_back_beyond_the_backlog(handlers):
    gate = threading.Event()
    stream = Stream(gate)
    handler = _handler(handlers, stream, delay=0.01, capacity=2, backlog=2)
    handler.write("line 0")  # the writer thread takes it, then waits on the stream
    _wait_for(lambda: not handler._lines, "the writer taking the first line")
    threading.Timer(0.3, gate.set).start()
    start = time.monotonic()
    for i in range(1, 5):  # the fourth waiting line: the caller writes, after the thread
        handler.write(f"line {i}")
    assert time.monotonic() - start >= 0.25
    _wait_for(lambda: len(stream.lines()) == 5, "every line written")
    assert stream.lines() == [f"line {i}" for i in range(5)]


def test_close_writes_what_waits_and_ends_the_thread(handlers):
    stream = Stream()
    handler = _handler(handlers, stream, delay=30)
    handler.write("waiting")
    writer = handler._writer
    assert writer is not None and writer.is_alive()
    handler.close()
    assert stream.lines() == ["waiting"]
    assert not writer.is_alive()
    handler.write("after close")  # by the caller, at once
    assert stream.lines() == ["waiting", "after close"]


def test_one_writer_thread_writes_every_batch(handlers, monkeypatch):
    starts: list[str] = []
    start_thread = threading.Thread.start

    def counted(thread: threading.Thread) -> None:
        starts.append(thread.name)
        start_thread(thread)

    monkeypatch.setattr(threading.Thread, "start", counted)
    stream = Stream()
    handler = _handler(handlers, stream, delay=0.005, capacity=4)
    for batch in range(30):
        for i in range(4):
            handler.write(f"{batch}.{i}")
        _wait_for(lambda batch=batch: len(stream.lines()) == 4 * (batch + 1),
                  f"batch {batch} written")
    assert len(stream.lines()) == 120 and len(stream.writes) >= 30
    assert starts == ["kinematics-log-writer"]


class GoneStream(Stream):
    def write(self, text: str) -> None:
        raise BrokenPipeError("stderr's reader is gone")


def test_a_stderr_gone_loses_lines_but_fails_no_caller_and_keeps_the_writer(handlers):
    handler = _handler(handlers, GoneStream(), delay=0.005, capacity=2, backlog=2)
    for i in range(20):  # beyond the backlog: the caller writes too
        handler.write(f"line {i}")
    handler.write("a warning", urgent=True)
    _wait_for(lambda: not handler._lines, "the lines taken (and lost)")
    assert handler._writer is not None and handler._writer.is_alive()
