"""What every channel shares: the segment search and the extrapolation of time.

A channel with keys at ``t_0 < ... < t_n`` evaluates a sample time in three steps:
fold the time into ``[t_0, t_n]`` by the extrapolation mode (``fold``), find each time's
segment (``locate``), then evaluate that segment's math. Only the last step differs per mode.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

SCALAR_EXTRAPOLATION = ("constant", "linear", "cycle", "cycle-offset", "pingpong")
ROTATION_EXTRAPOLATION = ("constant", "cycle", "cycle-offset", "pingpong")


class Segments:
    """Which segment each sample falls in, and per-segment data spread over the samples.

    For sorted sample times (the usual grid) the segment boundaries are found with one search
    per key and kept as ``counts`` per segment; spreading per-segment data is then a
    ``np.repeat``, far cheaper than a gather. Otherwise ``index`` holds each sample's segment.
    """

    def __init__(self, nseg: int, index: NDArray[np.intp] | None = None, counts: NDArray[np.intp] | None = None):
        self.nseg = nseg
        self._index = index
        self.counts = counts

    @property
    def index(self) -> NDArray[np.intp]:
        """Each sample's segment ``(M,)`` (made from the counts on first use)."""
        if self._index is None:
            assert self.counts is not None
            self._index = np.repeat(np.arange(self.nseg), self.counts)
        return self._index

    def take(self, per_segment: Array) -> Array:
        """``per_segment (S, ...)`` spread to the samples ``(M, ...)``."""
        if self.counts is not None:
            return np.repeat(per_segment, self.counts, axis=0)
        return per_segment[self.index]

    def subset(self, rows: NDArray[np.intp]) -> Segments:
        """The segments of the samples ``rows`` only."""
        return Segments(self.nseg, index=self.index[rows])


# every segment search goes through this one name, so a test can count the searches
search = np.searchsorted


def segments(times: Array, t: Array) -> Segments:
    """The segments ``[times[i], times[i+1])`` of samples ``t``, clipped to ``[0, K-2]``."""
    nseg = max(len(times) - 1, 1)
    if len(t) > 2 * len(times) and is_sorted(t):
        bounds = search(t, times[1:-1], side="left")
        counts = np.diff(np.concatenate(([0], bounds, [len(t)]))).astype(np.intp)
        return Segments(nseg, counts=counts)
    return Segments(nseg, index=locate(times, t))


def is_sorted(t: Array) -> bool:
    """Whether ``t`` never decreases."""
    return bool(np.all(t[1:] >= t[:-1]))


def locate(times: Array, t: Array) -> NDArray[np.intp]:
    """Segment index ``i`` with ``times[i] <= t < times[i+1]``, clipped to ``[0, K-2]``."""
    n = len(times)
    if n < 2:
        return np.zeros(t.shape, dtype=np.intp)
    i = search(times, t, side="right") - 1
    return np.clip(i, 0, n - 2, out=i)


def fold(t: Array, t0: float, tn: float, mode: str) -> tuple[Array, Array, Array]:
    """Fold sample times into ``[t0, tn]`` for the repeating extrapolation modes.

    Returns ``(t_in, k, direction)``: the time inside the key range, the repetition index
    ``k = ⌊(t - t0)/T⌋`` (0 inside the range, negative before it) and ``±1``, the sign of
    ``d t_in / d t`` (-1 on the backward legs of ``pingpong``). ``constant`` and ``linear``
    clamp, with ``direction`` 0 outside the range.
    """
    t = np.asarray(t, dtype=np.float64)
    inside = (t >= t0) & (t <= tn)
    k = np.zeros_like(t)
    direction = np.ones_like(t)
    period = tn - t0
    if mode in ("constant", "linear") or period <= 0:
        direction = np.where(inside, 1.0, 0.0)
        return np.clip(t, t0, tn), k, direction
    rel = t - t0
    reps = np.floor(rel / period)
    rem = rel - reps * period
    rem = np.clip(rem, 0.0, period)
    if mode == "pingpong":
        odd = np.mod(reps, 2) == 1
        folded = np.where(odd, tn - rem, t0 + rem)
        direction = np.where(inside | ~odd, 1.0, -1.0)
    else:
        folded = t0 + rem
    t_in = np.where(inside, t, folded)
    k = np.where(inside, 0.0, reps)
    return t_in, k, direction


def pin_ends(out: Array, t: Array, times: Array, first: Array, last: Array, seg: Segments, derivative: bool,
             hold: bool) -> Array:  # fmt: skip
    """Set the samples the segment math does not own: at ``t_n`` exactly the last key's own value
    (a step segment ends just before it), and with ``hold`` the end values outside the keys
    (derivative 0 there). ``first``/``last`` are the end keys' values."""
    t0, tn = times[0], times[-1]
    if seg.counts is not None:  # sorted: the ranges are slices
        a = int(np.searchsorted(t, t0, side="left")) if hold else 0
        b = int(np.searchsorted(t, tn, side="right" if derivative else "left"))
        if derivative:
            out[:a] = 0.0
            if hold:
                out[b:] = 0.0
        else:
            out[:a] = first
            out[b:] = last
        return out
    if derivative:
        if hold:
            out[(t < t0) | (t > tn)] = 0.0
        return out
    out[t >= tn] = last
    if hold:
        out[t < t0] = first
    return out
