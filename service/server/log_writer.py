"""Log lines written to stderr in batches by a thread of their own, so that a busy server makes
one write a batch instead of one a request, and the event loop only appends a line."""

from __future__ import annotations

import atexit
import logging
import os
import sys
import threading
from typing import TextIO


class BufferedStderrHandler(logging.Handler):
    """A line waits at most ``delay`` seconds (less once ``capacity`` lines wait); a warning
    or worse is written at once, by the thread that logs it. One writer thread, started with
    the first line (again in a forked child), writes the batches: the handler before it
    started a timer thread for each, twenty a second under load. At most
    ``backlog × capacity`` lines wait: beyond, the caller writes them itself, so that a stderr
    read slowly slows the server down rather than filling its memory. Written at exit too."""

    def __init__(self, delay: float = 0.1, capacity: int = 256, backlog: int = 4,
                 stream: TextIO | None = None) -> None:
        super().__init__()
        self.delay, self.capacity, self.backlog = delay, capacity, backlog
        self._stream = stream  # None: sys.stderr when written (a test may replace it)
        self._reset()
        os.register_at_fork(after_in_child=self._reset)
        atexit.register(self.close)

    def _reset(self) -> None:
        """A fresh state (also in a forked child: the lines waiting are its parent's)."""
        # Locks, taken in this order only: the handler's own (logging holds it around emit),
        # then _writing (one write at a time, in the lines' order), then _queue (the lines).
        self._writing = threading.Lock()
        self._queue = threading.Lock()
        self._lines: list[str] = []
        self._due = threading.Event()  # a line waits
        self._full = threading.Event()  # capacity lines wait: write them now
        self._writer: threading.Thread | None = None
        self._closed = False

    def emit(self, record: logging.LogRecord) -> None:
        try:
            line = self.format(record)
        except Exception:
            self.handleError(record)
            return
        self.write(line, urgent=record.levelno >= logging.WARNING)

    def write(self, line: str, *, urgent: bool = False) -> None:
        """Queue one formatted line (written at once if ``urgent``)."""
        with self._queue:
            self._lines.append(line)
            waiting = len(self._lines)
            if waiting == 1:
                self._due.set()
                if self._writer is None and not self._closed:
                    self._writer = threading.Thread(target=self._run, daemon=True,
                                                    name="kinematics-log-writer")
                    self._writer.start()
            elif waiting == self.capacity:
                self._full.set()
        if urgent or waiting >= self.backlog * self.capacity or self._closed:
            self.flush()

    def _run(self) -> None:
        while not self._closed:
            self._due.wait()
            self._full.wait(self.delay)  # the lines logged meanwhile join the batch
            self._due.clear()
            self._full.clear()
            self.flush()

    def flush(self) -> None:
        """Write every line waiting, in order."""
        with self._writing:
            with self._queue:
                lines, self._lines = self._lines, []
            if not lines:
                return
            stream = self._stream or sys.stderr
            try:
                stream.write("\n".join(lines) + "\n")
                stream.flush()
            except (OSError, ValueError):  # stderr gone (a closed pipe): the lines are lost,
                pass  # not the request that logged them, nor the writer thread

    def close(self) -> None:
        """Write what waits and stop the writer thread (lines logged later are written by
        their caller)."""
        self._closed = True
        self._due.set()
        self._full.set()
        writer = self._writer
        if writer is not None and writer is not threading.current_thread():
            writer.join(timeout=5)
        self.flush()
        super().close()
