"""Forked helper processes: one for half of a long parse, its result sent back through a pipe,
or a pool of them (CSV formatting, key reduction), all under one rule for when forking is safe.

Forking costs milliseconds and shares the parent's memory (the text being read), so reading a
large file's second half in a helper while this process reads the first is nearly free. It is
used only on Linux and where this process runs no other thread (a fork copies only the calling
thread, and another's held locks would stay held in the helper).
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable
from typing import IO, Any


def can_fork() -> bool:
    """Whether a helper can be forked safely here: on Linux (elsewhere system libraries may not
    survive a fork without exec), with no other thread running."""
    return sys.platform.startswith("linux") and hasattr(os, "fork") and threading.active_count() == 1


def fork_context() -> Any:
    """The ``multiprocessing`` context that forks, for a pool of helpers, under the same rule as
    :func:`start` (``None`` where a helper cannot be forked safely: then work in this process)."""
    if not can_fork():
        return None
    import multiprocessing  # only long work pays for it

    return multiprocessing.get_context("fork")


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
