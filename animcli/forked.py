"""Forked helper processes: one for half of a long parse, its result sent back through a pipe,
or a few that each answer requests in turn (CSV formatting, key reduction); all under one rule
for when forking is safe. No ``multiprocessing``: its pools run threads, and a pool stopped
while a worker was writing a result could hang its shutdown for good.

Forking costs milliseconds and shares the parent's memory (the text being read), so reading a
large file's second half in a helper while this process reads the first is nearly free. It is
used only on Linux and where this process runs no other thread (a fork copies only the calling
thread, and another's held locks would stay held in the helper).
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import struct
import sys
import threading
from collections.abc import Callable
from typing import IO, Any


def can_fork() -> bool:
    """Whether a helper can be forked safely here: on Linux (elsewhere system libraries may not
    survive a fork without exec), with no other thread running."""
    return sys.platform.startswith("linux") and hasattr(os, "fork") and threading.active_count() == 1


class Forked:
    """A running helper: read its result from ``pipe``, then :meth:`close` it."""

    def __init__(self, pid: int, pipe: IO[bytes]) -> None:
        self.pid, self.pipe = pid, pipe

    def close(self) -> None:
        """Close the pipe and wait for the helper to end."""
        self.pipe.close()
        os.waitpid(self.pid, 0)


def start(work: Callable[[IO[bytes]], None]) -> Forked | None:
    """Fork a helper that runs ``work(pipe)``, writing its result to the pipe, and ends without
    the parent's clean-up; ``None`` when no helper can be started (the caller does the work)."""
    if not can_fork():
        return None
    try:
        read, write = os.pipe()
        pid = os.fork()
    except OSError:
        return None
    if pid:
        os.close(write)
        return Forked(pid, os.fdopen(read, "rb"))
    try:
        os.close(read)
        with os.fdopen(write, "wb") as pipe:
            work(pipe)
    finally:
        os._exit(0)


def read_exactly(pipe: IO[bytes], n: int) -> bytes:
    """``n`` bytes from the helper (``OSError`` when it stopped early)."""
    data = pipe.read(n)
    if len(data) != n:
        raise OSError("the helper process stopped early")
    return data


class Helpers:
    """``count`` forked helpers that each apply ``work`` to the requests sent to them, one at a
    time: :meth:`send` a request to helper ``i``, then :meth:`receive` its answer (bytes) before
    sending it another. No threads and no shared queue: a parent that stops early (a closed
    pipe) closes them with :meth:`close`, and a helper that dies is an ``OSError`` on receiving."""

    def __init__(self, work: Callable[[Any], bytes], count: int) -> None:
        self._procs: list[tuple[int, IO[bytes], IO[bytes]]] = []
        try:
            for _ in range(count):
                self._procs.append(_serve(work))
        except OSError:
            self.close()
            raise

    def send(self, i: int, request: Any) -> None:
        """Send helper ``i`` a request (pickled)."""
        data = pickle.dumps(request, protocol=pickle.HIGHEST_PROTOCOL)
        pipe = self._procs[i][1]
        pipe.write(struct.pack("<q", len(data)))
        pipe.write(data)
        pipe.flush()

    def receive(self, i: int) -> bytes:
        """Helper ``i``'s answer to its request (``OSError`` when it failed or stopped)."""
        pipe = self._procs[i][2]
        (n,) = struct.unpack("<q", read_exactly(pipe, 8))
        if n < 0:
            raise OSError("a helper process failed")
        return read_exactly(pipe, n)

    def first_ready(self, among: list[int]) -> int:
        """Which of the helpers ``among`` (each with a request out) answers first."""
        pipes = {self._procs[i][2].fileno(): i for i in among}
        ready, _, _ = select.select(list(pipes), [], [])
        return pipes[ready[0]]

    def close(self) -> None:
        """Stop every helper (at once, whatever it was doing) and wait for it."""
        for pid, requests, answers in self._procs:
            for pipe in (requests, answers):
                try:
                    pipe.close()
                except OSError:
                    pass
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
            os.waitpid(pid, 0)
        self._procs = []


def _serve(work: Callable[[Any], bytes]) -> tuple[int, IO[bytes], IO[bytes]]:
    """Fork a helper answering length-prefixed requests until its request pipe closes."""
    req_read, req_write = os.pipe()
    ans_read, ans_write = os.pipe()
    pid = os.fork()
    if pid:
        os.close(req_read)
        os.close(ans_write)
        return pid, os.fdopen(req_write, "wb"), os.fdopen(ans_read, "rb")
    try:
        os.close(req_write)
        os.close(ans_read)
        with os.fdopen(req_read, "rb") as requests, os.fdopen(ans_write, "wb") as answers:
            while True:
                head = requests.read(8)
                if len(head) < 8:
                    break
                (n,) = struct.unpack("<q", head)
                try:
                    answer = work(pickle.loads(read_exactly(requests, n)))
                except Exception:
                    answers.write(struct.pack("<q", -1))
                    answers.flush()
                    continue
                answers.write(struct.pack("<q", len(answer)))
                answers.write(answer)
                answers.flush()
    finally:
        os._exit(0)
