"""Scalar and vector channels: every interpolation mode of SPEC §1 for numbers and lists.

A key's mode governs the segment from that key to the next. Step, linear and all the cubic
Hermite modes (catmull-rom, natural, pchip, akima, hermite, tcb) become one polynomial per
segment in local time ``s = t - t_i``, computed once when the channel is built; sampling is
then a segment search and a Horner evaluation. Easing, CSS cubic-bezier and Bézier-handle
segments are evaluated on just the samples that fall into them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import slopes as slope_rules
from .bezier import BezierSegments, bezier_handles
from .easing import EASING_NAMES, css_cubic_bezier, ease
from .timeline import SCALAR_EXTRAPOLATION, Segments, fold, pin_ends, segments

Array = NDArray[np.float64]

CUBIC_MODES = ("catmull-rom", "natural", "pchip", "akima", "hermite", "tcb")
SCALAR_MODES = ("step", "linear", *CUBIC_MODES, "bezier", *EASING_NAMES, "cubic-bezier")
CHUNK = 65536
KEY_OPTIONS = ("interp", "in", "out", "slope", "tension", "continuity", "bias", "bezier")


def _mode_list(interp: str | Sequence[str], k: int) -> list[str]:
    modes = [interp] * k if isinstance(interp, str) else list(interp)
    if len(modes) != k:
        raise ValueError(f"expected {k} per-key modes, got {len(modes)}")
    for m in modes:
        if m not in SCALAR_MODES:
            raise ValueError(f"unknown scalar interpolation mode {m!r}")
    return modes


class ScalarChannel:
    """A scalar ``(K,)`` or vector ``(K, D)`` channel, sampled with ``sample(t)``.

    ``interp`` is one mode for every key or a list with one per key; ``options`` is an optional
    list (one mapping per key) of the per-key fields of SPEC §1: ``in``, ``out``, ``slope``
    (hermite: value units per second; bezier: ``[dt, dv]`` handles), ``tension``,
    ``continuity``, ``bias`` (tcb) and ``bezier: [x1, y1, x2, y2]`` (cubic-bezier).

    >>> ch = ScalarChannel([0, 1, 2], [0.0, 10.0, 0.0], interp="catmull-rom")
    >>> float(ch.sample(0.5))
    6.25
    """

    def __init__(
        self,
        times: ArrayLike,
        values: ArrayLike,
        interp: str | Sequence[str] = "linear",
        extrapolate: str = "constant",
        options: Sequence[Mapping[str, Any]] | None = None,
    ) -> None:
        t = np.asarray(times, dtype=np.float64)
        v = np.asarray(values, dtype=np.float64)
        if t.ndim != 1 or len(t) == 0:
            raise ValueError("times must be a non-empty 1-D array")
        if v.shape[:1] != t.shape or v.ndim > 2:
            raise ValueError(f"values must have shape ({len(t)},) or ({len(t)}, D), got {v.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ValueError("times and values must be finite")
        if np.any(np.diff(t) <= 0):
            raise ValueError("key times must strictly increase")
        if extrapolate not in SCALAR_EXTRAPOLATION:
            raise ValueError(f"unknown extrapolation {extrapolate!r}")
        self.vector = v.ndim == 2
        self.times = t
        self.values = v.reshape(len(t), -1)
        self.modes = _mode_list(interp, len(t))
        self.options: list[Mapping[str, Any]] = [dict(o) for o in options] if options else [{} for _ in t]
        if len(self.options) != len(t):
            raise ValueError("options must have one mapping per key")
        self.extrapolate = extrapolate
        self._build()

    # -- construction (per-key work, done once) -----------------------------------------------

    def _build(self) -> None:
        t, p = self.times, self.values
        k, dim = p.shape
        nseg = max(k - 1, 0)
        seg_modes = self.modes[:nseg]
        h = np.diff(t)
        self._coef = np.zeros((nseg, 4, dim))  # c0 + c1 s + c2 s² + c3 s³
        self._coef[:, 0] = p[:-1]
        slopes_in, slopes_out = self._hermite_slopes(seg_modes)
        for i, mode in enumerate(seg_modes):
            if mode == "linear":
                self._coef[i, 1] = (p[i + 1] - p[i]) / h[i]
        cubic = np.array([m in CUBIC_MODES for m in seg_modes], dtype=bool)
        if np.any(cubic):
            hh = h[cubic, None]
            delta = (p[1:] - p[:-1])[cubic] / hh
            m0 = slopes_out[:-1][cubic]
            m1 = slopes_in[1:][cubic]
            self._coef[cubic, 1] = m0
            self._coef[cubic, 2] = (3 * delta - 2 * m0 - m1) / hh
            self._coef[cubic, 3] = (m0 + m1 - 2 * delta) / (hh * hh)
        self._special = np.array([m not in ("step", "linear", *CUBIC_MODES) for m in seg_modes], dtype=bool)
        self._mode_code = np.array([SCALAR_MODES.index(m) for m in seg_modes], dtype=np.intp)
        self._css = np.array([self._css_params(j) for j in range(nseg)]).reshape(nseg, 4)
        self._any_special = bool(np.any(self._special))
        self._all_linear = all(m == "linear" for m in seg_modes)
        self._knots = t[:-1].copy()
        self._lengths = h
        self._spans = np.diff(p, axis=0)
        one = set(seg_modes)
        self._one_special = seg_modes[0] if len(one) == 1 and self._any_special else None
        self._bezier: BezierSegments | None = None
        if "bezier" in seg_modes:
            cr = slope_rules.catmull_rom(t, p)
            self._bezier = bezier_handles(t, p, cr, self.options, [m == "bezier" for m in seg_modes])

    def _hermite_slopes(self, seg_modes: list[str]) -> tuple[Array, Array]:
        """Incoming and outgoing slopes per key, ``(K, D)`` each, for the cubic segments."""
        t, p = self.times, self.values
        s_in = np.zeros_like(p)
        s_out = np.zeros_like(p)
        if len(t) < 2:
            return s_in, s_out
        needed = set(seg_modes) & set(CUBIC_MODES)
        cr = slope_rules.catmull_rom(t, p)
        by_mode: dict[str, tuple[Array, Array]] = {}
        for mode in needed:
            if mode == "catmull-rom":
                by_mode[mode] = (cr, cr)
            elif mode in ("natural", "pchip", "akima"):
                m = {"natural": slope_rules.natural, "pchip": slope_rules.pchip, "akima": slope_rules.akima}[mode](t, p)
                by_mode[mode] = (m, m)
            elif mode == "tcb":
                opt = self.options
                tcb = [[float(o.get(f, 0.0)) for o in opt] for f in ("tension", "continuity", "bias")]
                by_mode[mode] = slope_rules.tcb(t, p, *(np.array(a) for a in tcb))
            else:  # hermite: explicit slopes, catmull-rom where missing
                # a key's 'out' belongs to the segment leaving it, its 'in' to the one arriving,
                # so only the sides that are hermite segments read them (a bezier neighbour's
                # handles are [dt, dv] pairs, not slopes)
                mi, mo = cr.copy(), cr.copy()
                for j, o in enumerate(self.options):
                    arriving = j > 0 and seg_modes[j - 1] == "hermite"
                    leaving = j < len(seg_modes) and seg_modes[j] == "hermite"
                    if arriving:
                        mi[j] = o.get("in", o.get("slope", mi[j]))
                    if leaving:
                        mo[j] = o.get("out", o.get("slope", mo[j]))
                by_mode[mode] = (mi, mo)
        # segment i uses the outgoing slope of key i and the incoming slope of key i+1,
        # both by segment i's mode
        for i, mode in enumerate(seg_modes):
            if mode in by_mode:
                mi, mo = by_mode[mode]
                s_out[i] = mo[i]
                s_in[i + 1] = mi[i + 1]
        return s_in, s_out

    def with_mode(self, interp: str) -> ScalarChannel:
        """The same keys, per-key options and extrapolation, interpolated by another mode."""
        values = self.values if self.vector else self.values[:, 0]
        return ScalarChannel(self.times, values, interp, self.extrapolate, self.options)

    # -- evaluation -------------------------------------------------------------------------

    def sample(self, t: ArrayLike, derivative: bool = False) -> Array:
        """Values at times ``t`` (any shape): shape ``t.shape`` for a scalar channel,
        ``t.shape + (D,)`` for a vector one. With ``derivative`` the analytic time
        derivative (value units per second) instead."""
        t = np.asarray(t, dtype=np.float64)
        flat = t.reshape(-1)
        if self._all_linear and not derivative and self.extrapolate == "constant" and len(self.times) > 1:
            out = self._inside(flat, False)
        elif len(flat) <= CHUNK:
            out = self._evaluate(flat, derivative)
        else:
            # cache-sized blocks: the temporaries stay in cache
            out = np.empty((len(flat), self.values.shape[1]))
            for a in range(0, len(flat), CHUNK):
                out[a : a + CHUNK] = self._evaluate(flat[a : a + CHUNK], derivative)
        shape = t.shape + ((out.shape[1],) if self.vector else ())
        return out.reshape(shape)

    def _evaluate(self, t: Array, derivative: bool) -> Array:
        times, p = self.times, self.values
        t0, tn = float(times[0]), float(times[-1])
        if len(times) == 1:
            return np.zeros((len(t), p.shape[1])) if derivative else np.repeat(p, len(t), axis=0)
        if self.extrapolate == "constant":
            # the segment math is evaluated as is and the ends are held afterwards: no folding
            return self._inside(t, derivative, hold_ends=True)
        t_in, k, direction = fold(t, t0, tn, self.extrapolate)
        out = self._inside(t_in, derivative)
        if derivative:
            out *= direction[:, None]
        if self.extrapolate == "cycle-offset" and not derivative:
            out += k[:, None] * (p[-1] - p[0])
        elif self.extrapolate == "linear":
            out = self._extend_linearly(t, out, derivative)
        return out

    def _extend_linearly(self, t: Array, out: Array, derivative: bool) -> Array:
        times = self.times
        t0, tn = float(times[0]), float(times[-1])
        ends = np.array([t0, tn])
        seg = Segments(len(times) - 1, index=np.array([0, len(times) - 2]))
        slope = self._segment_values(ends, seg, True)
        before, after = t < t0, t > tn
        if derivative:
            out[before] = slope[0]
            out[after] = slope[1]
        else:
            out[before] += (t[before] - t0)[:, None] * slope[0]
            out[after] += (t[after] - tn)[:, None] * slope[1]
        return out

    def _inside(self, t: Array, derivative: bool, hold_ends: bool = False) -> Array:
        """Values (or derivatives) at times inside ``[t_0, t_n]``; with ``hold_ends`` also
        outside, holding the end values (derivative 0)."""
        times, p = self.times, self.values
        if self._all_linear and not derivative:
            # numpy's own linear interpolation holds the ends and returns p_n at t_n
            if p.shape[1] == 1:
                return np.interp(t, times, p[:, 0])[:, None]
            return np.stack([np.interp(t, times, p[:, d]) for d in range(p.shape[1])], axis=1)
        seg = segments(times, t)
        out = self._segment_values(t, seg, derivative)
        return pin_ends(out, t, times, p[0], p[-1], seg, derivative, hold_ends)

    def _segment_values(self, t: Array, seg: Segments, derivative: bool) -> Array:
        if self._one_special is not None:  # no polynomial segments at all
            return self._special_mode(self._one_special, t, seg, derivative)
        s = t - seg.take(self._knots)
        s = s[:, None]
        c3, c2, c1 = seg.take(self._coef[:, 3]), seg.take(self._coef[:, 2]), seg.take(self._coef[:, 1])
        if derivative:
            c3 *= 3 * s
            c3 += 2 * c2
            c3 *= s
            c3 += c1
            out = c3
        else:
            c3 *= s
            c3 += c2
            c3 *= s
            c3 += c1
            c3 *= s
            c3 += seg.take(self._coef[:, 0])
            out = c3
        if self._any_special:
            self._special_segments(t, seg, out, derivative)
        return out

    def _special_segments(self, t: Array, seg: Segments, out: Array, derivative: bool) -> None:
        i = seg.index
        special = self._special[i]
        if not np.any(special):
            return
        idx = np.nonzero(special)[0]
        codes = self._mode_code[i[idx]]
        for code in np.unique(codes):
            rows = idx[codes == code]
            out[rows] = self._special_mode(SCALAR_MODES[code], t[rows], seg.subset(rows), derivative)

    def _special_mode(self, mode: str, t: Array, seg: Segments, derivative: bool) -> Array:
        """Values ``(m, D)`` of easing, CSS cubic-bezier or Bezier-handle segments."""
        p = self.values
        if mode == "bezier":
            assert self._bezier is not None
            return self._bezier.evaluate(t, seg, derivative)
        h = seg.take(self._lengths)
        u = np.clip((t - seg.take(self._knots)) / h, 0.0, 1.0)
        if mode == "cubic-bezier":
            c = seg.take(self._css)
            e, de = css_cubic_bezier(c[:, 0], c[:, 1], c[:, 2], c[:, 3], u)
        else:
            e, de = ease(mode, u)
        span = seg.take(self._spans)
        return span * (de / h)[:, None] if derivative else seg.take(p[:-1]) + span * e[:, None]

    def _css_params(self, j: int) -> tuple[float, float, float, float]:
        b = self.options[j].get("bezier", (0.25, 0.1, 0.25, 1.0))
        return (float(b[0]), float(b[1]), float(b[2]), float(b[3]))
