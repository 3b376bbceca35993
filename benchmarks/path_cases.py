"""Path sampling: animcli's arc-length inverse against three.js's lookup table and SciPy's
``quad`` + ``brentq``, on the same 100-point centripetal Catmull–Rom path with eased timing.

three.js (``Curve.getUtoTmapping``) samples the curve at 200 divisions, sums chord lengths and
interpolates the parameter linearly between table entries; here it is the same algorithm in
numpy on animcli's own segment polynomials, so only the mapping differs. SciPy integrates the
speed with ``quad`` and inverts with ``brentq`` per sample, the textbook exact method.
"""

from __future__ import annotations

import time
from collections.abc import Iterator

import numpy as np

from .harness import Case

SAMPLES = 1_000_000
POINTS = 100
DIVISIONS = 200  # three.js's default arcLengthDivisions


def _path():  # type: ignore[no-untyped-def]
    from animcli.curves.path import PathChannel
    from animcli.curves.scalar import ScalarChannel

    rng = np.random.default_rng(16)
    pts = np.cumsum(rng.normal(size=(POINTS, 3)) * rng.uniform(0.05, 3.0, (POINTS, 1)), axis=0)  # uneven spacing
    return PathChannel(pts, ScalarChannel([0.0, 10.0], [0.0, 1.0], "sine-in-out"), "catmull-rom")


class LookupTable:
    """three.js's arc-length table over the whole curve's parameter ``x ∈ [0, segments]``."""

    def __init__(self, path, divisions: int = DIVISIONS) -> None:  # type: ignore[no-untyped-def]
        from animcli.curves.path import _poly

        self.path, self.poly = path, _poly
        self.nseg = len(path.coef)
        x = np.linspace(0, self.nseg, divisions + 1)
        pts = self._at(x)
        self.x = x
        self.lengths = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])

    def _split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        seg = np.clip(np.floor(x).astype(np.intp), 0, self.nseg - 1)
        return seg, x - seg

    def _at(self, x: np.ndarray) -> np.ndarray:
        seg, u = self._split(x)
        return self.poly(self.path.coef, seg, u, 0)  # type: ignore[no-any-return]

    def parameter(self, s: np.ndarray) -> np.ndarray:
        """The curve parameter whose tabled arc length is ``s`` (linear between entries)."""
        target = s / self.path.length * self.lengths[-1]
        i = np.clip(np.searchsorted(self.lengths, target, side="right") - 1, 0, len(self.lengths) - 2)
        frac = (target - self.lengths[i]) / (self.lengths[i + 1] - self.lengths[i])
        return self.x[i] + frac * (self.x[i + 1] - self.x[i])  # type: ignore[no-any-return]

    def sample(self, t: np.ndarray) -> np.ndarray:
        return self._at(self.parameter(self.path.distance(t)))


def cases() -> list[Case]:
    path = _path()
    lut = LookupTable(path)
    t = np.sort(np.random.default_rng(1).uniform(0, 10, SAMPLES))
    peer = "three.js lookup table (200 divisions), numpy"
    return [Case("path, 100 points, 1e6 samples, eased", peer, lambda: path.sample(t), lambda: lut.sample(t), 1.0)]


def checks() -> Iterator[str]:
    """Accuracy of both mappings, SciPy's per-sample cost, and the table's build time."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    from animcli.curves.path import _poly, _speed

    t0 = time.perf_counter()
    path = _path()
    build = time.perf_counter() - t0
    lut = LookupTable(path)
    rng = np.random.default_rng(2)
    t = np.sort(rng.uniform(0, 10, 2000))
    s = path.distance(t)
    seg, u = path.locate(s)
    ours = np.abs(path.arc_length_of(seg, u) - s).max() / path.length
    lseg, lu = lut._split(lut.parameter(s))
    theirs = np.abs(path.arc_length_of(lseg, lu) - s).max() / path.length
    yield (f"path arc-length error, max over 2,000 samples (fraction of the length): ours {ours:.2g}, "
           f"three.js table {theirs:.2g} ({theirs / max(ours, 1e-300):.3g}x ours; target >= 1e4x)")  # fmt: skip

    coef = path.coef
    seg_lengths = np.array([quad(lambda x, k=k: _speed(coef, np.array([k]), np.array([x]))[0], 0, 1)[0]
                            for k in range(len(coef))])  # fmt: skip
    starts = np.concatenate([[0.0], np.cumsum(seg_lengths)])
    few = t[:: len(t) // 200][:200]

    def scipy_positions() -> np.ndarray:
        out = []
        for target in path.distance(few):
            k = int(np.clip(np.searchsorted(starts, target, side="right") - 1, 0, len(coef) - 1))

            def missing(x: float, k: int = k, target: float = target) -> float:
                return starts[k] + quad(lambda y: _speed(coef, np.array([k]), np.array([y]))[0], 0, x)[0] - target

            x = brentq(missing, 0, 1, xtol=1e-14)
            out.append(_poly(coef, np.array([k]), np.array([x]), 0)[0])
        return np.array(out)

    t0 = time.perf_counter()
    scipy_positions()
    per_scipy = (time.perf_counter() - t0) / len(few)
    tt = np.sort(rng.uniform(0, 10, SAMPLES))
    t0 = time.perf_counter()
    path.sample(tt)
    per_ours = (time.perf_counter() - t0) / SAMPLES
    yield (f"path sampling against SciPy quad + brentq per sample (the same segment polynomials): "
           f"{per_scipy * 1e6:.0f} us against ours {per_ours * 1e6:.3f} us: {per_scipy / per_ours:,.0f}x "
           f"(target >= 50x); building the path's tables once: {build * 1e3:.0f} ms")  # fmt: skip
