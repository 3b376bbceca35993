"""Sample times: the default grid, ``--fps``, ``--step``, ``--samples`` and ``--times``."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


class TimeGrid:
    """Sample times from ``start`` to ``end``, generated in chunks without drift.

    A step grid is ``start + step * k`` with the last sample pinned to ``end`` exactly (added
    when ``end`` is not on the grid). ``samples`` gives that many evenly spaced times including
    both ends; ``explicit`` is a given list.
    """

    def __init__(self, start: float, end: float, *, step: float | None = None, samples: int | None = None,
                 explicit: Array | None = None) -> None:  # fmt: skip
        self.start, self.end = float(start), float(end)
        self.explicit = explicit
        self.samples = samples
        self.step = step
        if explicit is not None:
            self.count = len(explicit)
        elif samples is not None:
            self.count = samples
        else:
            assert step is not None and step > 0
            span = self.end - self.start
            if not math.isfinite(step):  # a rate so low that one step spans everything
                self.step = step = max(span, 1.0)
            steps = span / step
            if not math.isfinite(steps) or steps > 1e15:
                self.count = 10**18  # absurd; callers refuse it by their sample limit
                return
            whole = math.floor(steps + 1e-9)
            on_grid = abs(steps - round(steps)) < 1e-9 * max(1.0, steps)
            self.count = whole + 1 if on_grid or span == 0 else whole + 2
            if span > 0:
                self.count = max(self.count, 2)  # both ends, however long the step

    def __len__(self) -> int:
        return self.count

    def chunk(self, a: int, b: int) -> Array:
        """Times ``a..b-1`` of the grid."""
        if self.explicit is not None:
            return self.explicit[a:b]
        k = np.arange(a, b, dtype=np.float64)
        if self.samples is not None:
            n = self.samples
            t = self.start + (self.end - self.start) * (k / (n - 1)) if n > 1 else np.full(len(k), self.start)
        else:
            assert self.step is not None
            t = self.start + self.step * k
        if b == self.count and b > a and self.count > 1:
            t[-1] = self.end
        return t

    def all(self) -> Array:
        return self.chunk(0, self.count)
