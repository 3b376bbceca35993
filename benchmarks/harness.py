"""Timing: one warm-up, then the median of several repeats; cases print as table rows."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass

REPEATS = 5


@dataclass
class Case:
    name: str
    peer: str
    ours: Callable[[], object]
    theirs: Callable[[], object]
    target: float  # the ratio (peer time / our time) to reach; < 1 means "at most 1/target slower"
    warmup_theirs: Callable[[], object] | None = None  # a cheaper warm-up for slow peers
    repeats: int = REPEATS


def header() -> str:
    return (f"| {'case':<34} | {'peer':<44} | {'ours (ms)':>10} | {'peer (ms)':>10} | {'ratio':>7} | target |\n"
            f"|{'-' * 36}|{'-' * 46}|{'-' * 12}|{'-' * 12}|{'-' * 9}|--------|")  # fmt: skip


def interleaved(case: Case) -> tuple[float, float]:
    """Medians of ours and the peer's times, run alternately so that drift in the machine's
    speed touches both alike."""
    case.ours()
    (case.warmup_theirs or case.theirs)()
    ours, theirs = [], []
    for _ in range(case.repeats):
        t0 = time.perf_counter()
        case.ours()
        ours.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        case.theirs()
        theirs.append(time.perf_counter() - t0)
    return statistics.median(ours), statistics.median(theirs)


def row(case: Case) -> tuple[str, bool]:
    a, b = interleaved(case)
    ratio = b / a
    ok = ratio >= case.target
    line = (f"| {case.name:<34} | {case.peer:<44} | {a * 1e3:10.1f} | {b * 1e3:10.1f} | {ratio:6.2f}x | "
            f">={case.target:.3g}x {'ok' if ok else 'MISS'} |")  # fmt: skip
    return line, ok
