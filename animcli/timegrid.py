"""Sample times: the default grid, ``--fps``, ``--step``, ``--samples`` and ``--times``.

:meth:`TimeGrid.for_clip` is the one place where the sampling flags of every command are
checked, so ``interpolate`` and ``render`` agree on every edge (a bad flag is a
:class:`~animcli.errors.UsageError`, too many samples a :class:`~animcli.errors.LimitError`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
from numpy.typing import NDArray

from .errors import LimitError, UsageError

Array = NDArray[np.float64]
MAX_EXPLICIT_SAMPLES = 10**12  # --samples beyond this cannot finish; refused as usage


class TimeGrid:
    """Sample times from ``start`` to ``end`` (seconds), generated in chunks without drift.

    * ``fps``: ``t_k = start + k/fps`` (one rounding per time);
    * ``step``: ``t_k = start + k·step``;
    * ``samples``: that many evenly spaced times including both ends;
    * ``explicit``: exactly the given times.

    The last sample of an ``fps`` or ``step`` grid is ``end`` exactly (added when ``end`` is not
    on the grid).
    """

    def __init__(self, start: float, end: float, *, fps: float | None = None, step: float | None = None,
                 samples: int | None = None, explicit: Array | None = None) -> None:  # fmt: skip
        self.start, self.end = float(start), float(end)
        self.explicit = explicit
        self.samples = samples
        self.fps = fps
        self.step = step
        self.exact_count: int | None = None
        if explicit is not None:
            self.count = len(explicit)
        elif samples is not None:
            self.count = samples
        else:
            assert (fps is None) != (step is None)
            self.count = self._grid_count()

    def _grid_count(self) -> int:
        span = self.end - self.start
        if self.fps is not None:
            steps = span * self.fps
        else:
            assert self.step is not None and self.step > 0
            steps = span / self.step
        if not math.isfinite(steps) or steps > 1e15:
            # far too many to make; keep the true count for the message
            from fractions import Fraction

            per = Fraction(self.fps) if self.fps is not None else 1 / Fraction(self.step)  # type: ignore[arg-type]
            self.exact_count = int((Fraction(self.end) - Fraction(self.start)) * per) + 1
            return self.exact_count
        whole = math.floor(steps + 1e-9)
        on_grid = abs(steps - round(steps)) < 1e-9 * max(1.0, steps)
        count = whole + 1 if on_grid or span == 0 else whole + 2
        return max(count, 2) if span > 0 else count  # both ends, however long the step

    @classmethod
    def for_clip(
        cls,
        clip_start: float,
        clip_end: float,
        clip_fps: float,
        *,
        fps: float | None = None,
        step: float | None = None,
        samples: int | None = None,
        times: list[float] | None = None,
        start: float | None = None,
        end: float | None = None,
        max_samples: int | None = None,
        noun: str = "samples",
    ) -> TimeGrid:
        """The grid a command's flags ask for, over the clip's range unless ``start``/``end``.

        Raises :class:`UsageError` for contradictory or impossible flags and
        :class:`LimitError` when an ``fps``/``step`` grid has more than ``max_samples`` times
        (the message states the real count).
        """
        cls.check_flags(fps=fps, step=step, samples=samples, times=times, start=start, end=end)
        if times is not None:
            explicit = np.array(times, dtype=np.float64)
            if not np.all(np.isfinite(explicit)):
                raise UsageError("--times must be finite numbers of seconds")
            return cls(clip_start, clip_end, explicit=explicit)
        t0 = clip_start if start is None else float(start)
        t1 = clip_end if end is None else float(end)
        if t1 < t0:
            raise UsageError(f"--end ({t1:g}) is before --start ({t0:g})")
        if samples is not None:
            return cls(t0, t1, samples=samples)
        grid = cls(t0, t1, step=step) if step is not None else cls(t0, t1, fps=fps or clip_fps)
        if max_samples is not None and grid.count > max_samples:
            rate = f"every {step:g} s" if step is not None else f"at {fps or clip_fps:g} fps"
            raise LimitError(f"{grid.count_text()} {noun} from {t0:g} s to {t1:g} s {rate}; that is more than "
                             f"--max-{noun} {max_samples:,} (raise it, or give fewer)")  # fmt: skip
        return grid

    @staticmethod
    def check_flags(*, fps: float | None = None, step: float | None = None, samples: int | None = None,
                    times: list[float] | None = None, start: float | None = None,
                    end: float | None = None) -> None:  # fmt: skip
        """:class:`UsageError` for sampling flags that contradict each other or are out of range
        (what can be told before the clip is read)."""
        chosen = [n for n, v in (("--fps", fps), ("--step", step), ("--samples", samples), ("--times", times))
                  if v is not None]  # fmt: skip
        if len(chosen) > 1:
            raise UsageError(f"{' and '.join(chosen)} both choose the sample times; give one")
        if times is not None and (start is not None or end is not None):
            raise UsageError("--times gives the sample times; it does not go with --start or --end")
        for name, value in (("--fps", fps), ("--step", step)):
            if value is not None and not (value > 0 and math.isfinite(value)):
                raise UsageError(f"{name} must be a positive number, found {value:g}")
        if samples is not None and not 1 <= samples <= MAX_EXPLICIT_SAMPLES:
            raise UsageError(f"--samples must be 1 to {MAX_EXPLICIT_SAMPLES:,}, found {samples:,}")
        for name, value in (("--start", start), ("--end", end)):
            if value is not None and not math.isfinite(value):
                raise UsageError(f"{name} must be a finite number of seconds, found {value:g}")

    def count_text(self) -> str:
        """The number of times, in words fit for a message (``1,234`` or ``6.0e+309``)."""
        n = self.exact_count if self.exact_count is not None else self.count
        if n < 10**15:
            return f"{n:,}"
        from decimal import Decimal

        return f"{Decimal(n):.2e}"

    def __len__(self) -> int:
        return self.count

    def chunk(self, a: int, b: int) -> Array:
        """Times ``a..b-1`` of the grid."""
        if self.explicit is not None:
            return self.explicit[a:b]
        k = np.arange(a, b, dtype=np.float64)
        if self.samples is not None:
            n = self.samples
            if n == 1:
                t = np.full(len(k), self.start)
            else:
                f = k / (n - 1)
                span = self.end - self.start
                # a span beyond the float range (-1e308 to 1e308) is blended end by end
                t = self.start + span * f if math.isfinite(span) else self.start * (1 - f) + self.end * f
        elif self.fps is not None:
            t = self.start + k / self.fps
        else:
            assert self.step is not None
            t = self.start + self.step * k
        if b == self.count and b > a and self.count > 1:
            t[-1] = self.end
        return t

    def blocks(self, size: int = 8192) -> Iterator[Array]:
        """The times in blocks of ``size`` (the last one shorter), for streaming output."""
        for a in range(0, self.count, size):
            yield self.chunk(a, min(a + size, self.count))

    def all(self) -> Array:
        """Every time of the grid ``(count,)``."""
        return self.chunk(0, self.count)
