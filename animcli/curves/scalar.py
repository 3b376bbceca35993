"""Scalar and vector channels: every interpolation mode of SPEC §1 for numbers and lists.

A key's mode governs the segment from that key to the next. Step, linear and all the cubic
Hermite modes (the ``cubic`` family of ``scalar_modes``) become one polynomial per segment in
local time ``s = t - t_i``, computed once when the channel is built; sampling is then a segment
search and a Horner evaluation. Easing, CSS cubic-bezier and Bézier-handle segments are
evaluated on just the samples that fall into them. Validation of times, chunking, extrapolation
folding and end pinning are :class:`KeyframeCurve`'s.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import slopes as slope_rules
from .easing import css_cubic_bezier, ease
from .keyframe_curve import KeyframeCurve, checked_modes, codes_of, distinct, own_options
from .scalar_modes import CUBIC_MODES, SCALAR_MODE_TABLE, SCALAR_MODES
from .timeline import SCALAR_EXTRAPOLATION, Segments, pin_ends, segments

if TYPE_CHECKING:
    from .bezier import BezierSegments

Array = NDArray[np.float64]


class ScalarChannel(KeyframeCurve):
    """A scalar ``(K,)`` or vector ``(K, D)`` channel, sampled with ``sample(t)``.

    ``interp`` is one mode for every key or a list with one per key; ``options`` is an optional
    list (one mapping per key) of the per-key fields of SPEC §1: ``in``, ``out``, ``slope``
    (hermite: value units per second; bezier: ``[dt, dv]`` handles), ``tension``,
    ``continuity``, ``bias`` (tcb) and ``bezier: [x1, y1, x2, y2]`` (cubic-bezier).
    ``sample(t)`` has shape ``t.shape`` (scalar) or ``t.shape + (D,)`` (vector);
    ``sample(t, order=1)`` (or ``derivative=True``) the time derivative in value units per second.

    >>> ch = ScalarChannel([0, 1, 2], [0.0, 10.0, 0.0], interp="catmull-rom")
    >>> float(ch.sample(0.5))
    6.25
    """

    EXTRAPOLATION = SCALAR_EXTRAPOLATION
    CHUNK = 65536

    def __init__(
        self,
        times: ArrayLike,
        values: ArrayLike,
        interp: str | Sequence[str] = "linear",
        extrapolate: str = "constant",
        options: Sequence[Mapping[str, Any]] | None = None,
    ) -> None:
        super().__init__(times, extrapolate)
        t = self.times
        v = np.asarray(values, dtype=np.float64)
        if v.shape[:1] != t.shape or v.ndim > 2:
            raise ValueError(f"values must have shape ({len(t)},) or ({len(t)}, D), got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise ValueError("values must be finite")
        self.vector = v.ndim == 2
        self.values = v.reshape(len(t), -1)
        self.width0 = self.width1 = self.values.shape[1]
        self.modes = checked_modes(interp, len(t), SCALAR_MODE_TABLE, "scalar interpolation")
        self.options = own_options(options, len(t))
        if len(self.options) != len(t):
            raise ValueError("options must have one mapping per key")
        self._build()

    # -- construction (per-key work, done once) -----------------------------------------------

    def _build(self) -> None:
        t, p = self.times, self.values
        k, dim = p.shape
        nseg = max(k - 1, 0)
        seg_modes = self.modes[:nseg]
        names = distinct(seg_modes)
        self._mode_code = np.array([SCALAR_MODES.index(m) for m in names], dtype=np.intp)[codes_of(seg_modes, names)]
        families = _FAMILIES[self._mode_code]
        h = np.diff(t)
        self._coef = np.zeros((nseg, 4, dim))  # c0 + c1 s + c2 s² + c3 s³
        self._coef[:, 0] = p[:-1]
        linear = families == "linear"
        if np.any(linear):
            self._coef[linear, 1] = (p[1:] - p[:-1])[linear] / h[linear, None]
        cubic = families == "cubic"
        if np.any(cubic):
            slopes_in, slopes_out = self._cubic_slopes(seg_modes)
            hh = h[cubic, None]
            delta = (p[1:] - p[:-1])[cubic] / hh
            m0 = slopes_out[:-1][cubic]
            m1 = slopes_in[1:][cubic]
            self._coef[cubic, 1] = m0
            self._coef[cubic, 2] = (3 * delta - 2 * m0 - m1) / hh
            self._coef[cubic, 3] = (m0 + m1 - 2 * delta) / (hh * hh)
        self._special = ~np.isin(families, ("step", "linear", "cubic"))
        self._css_source, self._css_cache = self.options, None
        self._any_special = bool(np.any(self._special))
        self._all_linear = bool(np.all(families == "linear"))
        self._lengths = h
        self._spans = np.diff(p, axis=0)
        self._one_special = seg_modes[0] if len(names) == 1 and self._any_special else None
        self._bezier: BezierSegments | None = None
        if np.any(families == "bezier"):
            from .bezier import bezier_handles

            cr = slope_rules.catmull_rom(t, p)
            self._bezier = bezier_handles(t, p, cr, self.options, families == "bezier")

    def _cubic_slopes(self, seg_modes: Sequence[str]) -> tuple[Array, Array]:
        """Incoming and outgoing slopes per key, ``(K, D)`` each: segment i uses the outgoing slope
        of key i and the incoming slope of key i+1, both by segment i's own mode."""
        t, p = self.times, self.values
        s_in = np.zeros_like(p)
        s_out = np.zeros_like(p)
        for mode in sorted(set(distinct(seg_modes)) & set(CUBIC_MODES)):
            rule = SCALAR_MODE_TABLE[mode].slopes
            assert rule is not None
            mi, mo = rule(t, p, self.options, seg_modes)
            rows = self._mode_code == SCALAR_MODES.index(mode)
            s_out[:-1][rows] = mo[:-1][rows]
            s_in[1:][rows] = mi[1:][rows]
        return s_in, s_out

    def turning_times(self) -> Array | None:
        """The times ``(N,)`` strictly inside segments where some component turns (its cubic's
        derivative is zero), found per segment in closed form; with the keys they hold every
        extreme value of the curve between its ends. ``None`` when a segment is not a polynomial
        (easings, Bezier handles), whose shape only samples can show."""
        if self._any_special or len(self.times) < 2:
            return None
        a, b, c = 3 * self._coef[:, 3], 2 * self._coef[:, 2], self._coef[:, 1]  # (nseg, dim) each
        with np.errstate(divide="ignore", invalid="ignore"):
            root = np.sqrt(np.maximum(b * b - 4 * a * c, 0.0))
            real = b * b - 4 * a * c >= 0
            q = -0.5 * (b + np.where(b < 0, -root, root))  # the stable pair: q / a and c / q
            roots = np.stack((np.where(a != 0, q / a, -c / b), np.where(q != 0, c / q, np.nan)))
        h = self._lengths[:, None]
        inside = real & np.isfinite(roots) & (roots > 0) & (roots < h)
        seg = np.broadcast_to(np.arange(len(h))[:, None], a.shape)
        rows = np.broadcast_to(seg, roots.shape)[inside]
        return self._knots[rows] + roots[inside]  # type: ignore[no-any-return]

    def with_mode(self, interp: str) -> ScalarChannel:
        """The same keys, per-key options and extrapolation, interpolated by another mode."""
        values = self.values if self.vector else self.values[:, 0]
        return ScalarChannel(self.times, values, interp, self.extrapolate, self.options)

    # -- evaluation -------------------------------------------------------------------------

    def sample(self, t: ArrayLike, order: int = 0, derivative: bool = False) -> Array:
        """Values at times ``t`` (any shape), or with ``order=1`` (``derivative``) the analytic
        time derivative in value units per second, with ``order=2`` the second (units per s²):
        analytic for the polynomial segments (linear, the cubic families, hermite, the splines)
        and Bézier handles; for easings, a central difference of their analytic rate."""
        order = 1 if derivative else order
        if order not in (0, 1, 2):
            raise ValueError(f"order is 0, 1 or 2, not {order!r}")
        if self._all_linear and order == 0 and self.extrapolate == "constant" and len(self.times) > 1:
            t = np.asarray(t, dtype=np.float64)
            return self._shaped(self._inside(t.reshape(-1), 0, False), t.shape, 0)
        return super().sample(t, order)

    def _shaped(self, out: Array, shape: tuple[int, ...], order: int) -> Array:
        return out.reshape(shape + ((out.shape[1],) if self.vector else ()))

    def _constant(self, n: int, order: int) -> Array:
        return np.zeros((n, self.values.shape[1])) if order else np.repeat(self.values, n, axis=0)

    def _beyond(self, t: Array, out: Array, k: Array, order: int) -> Array:
        p = self.values
        if self.extrapolate == "cycle-offset" and not order:
            out += k[:, None] * (p[-1] - p[0])
        elif self.extrapolate == "linear" and order == 2:
            out[(t < self.times[0]) | (t > self.times[-1])] = 0.0  # straight lines
        elif self.extrapolate == "linear":
            out = self._extend_linearly(t, out, bool(order))
        return out

    def _extend_linearly(self, t: Array, out: Array, derivative: bool) -> Array:
        times = self.times
        t0, tn = float(times[0]), float(times[-1])
        ends = np.array([t0, tn])
        seg = Segments(len(times) - 1, index=np.array([0, len(times) - 2]))
        slope = self._end_slopes(self._segment_values(ends, seg, 1))
        before, after = t < t0, t > tn
        if derivative:
            out[before] = slope[0]
            out[after] = slope[1]
        else:
            out[before] += (t[before] - t0)[:, None] * slope[0]
            out[after] += (t[after] - tn)[:, None] * slope[1]
        return out

    def _end_slopes(self, curve_slopes: Array) -> Array:
        """The slopes ``(2, D)`` a linear extrapolation follows: the first key's ``in`` and the last
        key's ``out`` where given (a hermite slope, or a handle's ``dv / dt``: Blender extends along
        the end handles), else the curve's own slope at its ends."""
        out = curve_slopes.copy()
        for row, (k, side) in enumerate(((0, "in"), (len(self.times) - 1, "out"))):
            given = self.options[k].get(side)
            if given is None:
                continue
            if isinstance(given, tuple) and len(given) == 2 and np.ndim(given[0]) == 0:  # a handle (dt, dv)
                dt, dv = float(given[0]), np.asarray(given[1], dtype=np.float64)
                if dt != 0:
                    out[row] = dv / dt
            else:
                out[row] = np.asarray(given, dtype=np.float64)
        return out

    def _inside(self, t: Array, order: int, hold_ends: bool) -> Array:
        times, p = self.times, self.values
        if self._all_linear and not order:
            # numpy's own linear interpolation holds the ends and returns p_n at t_n
            if p.shape[1] == 1:
                return np.interp(t, times, p[:, 0])[:, None]
            return np.stack([np.interp(t, times, p[:, d]) for d in range(p.shape[1])], axis=1)
        seg = segments(times, t)
        out = self._segment_values(t, seg, order)
        return pin_ends(out, t, times, p[0], p[-1], seg, bool(order), hold_ends)

    def _segment_values(self, t: Array, seg: Segments, order: int) -> Array:
        if self._one_special is not None:  # no polynomial segments at all
            return self._special_mode(self._one_special, t, seg, order)
        s = t - seg.take(self._knots)
        s = s[:, None]
        c3, c2, c1 = seg.take(self._coef[:, 3]), seg.take(self._coef[:, 2]), seg.take(self._coef[:, 1])
        if order == 2:  # 6 c3 s + 2 c2
            c3 *= 6 * s
            c3 += 2 * c2
            out = c3
        elif order == 1:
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
            self._special_segments(t, seg, out, order)
        return out

    def _special_segments(self, t: Array, seg: Segments, out: Array, order: int) -> None:
        i = seg.index
        special = self._special[i]
        if not np.any(special):
            return
        idx = np.nonzero(special)[0]
        codes = self._mode_code[i[idx]]
        for code in np.unique(codes):
            rows = idx[codes == code]
            out[rows] = self._special_mode(SCALAR_MODES[code], t[rows], seg.subset(rows), order)

    def _special_mode(self, mode: str, t: Array, seg: Segments, order: int) -> Array:
        """Values ``(m, D)`` (or their ``order``-th time derivative) of easing, CSS cubic-bezier or
        Bezier-handle segments."""
        p = self.values
        family = SCALAR_MODE_TABLE[mode].family
        if family == "bezier":
            assert self._bezier is not None
            return self._bezier.evaluate(t, seg, order)
        h = seg.take(self._lengths)
        u = np.clip((t - seg.take(self._knots)) / h, 0.0, 1.0)
        span = seg.take(self._spans)
        if order == 2:  # the rate's central difference in u (one-sided at the segment's ends)
            du = 1e-5
            lo, hi = np.maximum(u - du, 0.0), np.minimum(u + du, 1.0)
            rate = [self._ease_rate(mode, family, seg, x) for x in (lo, hi)]
            return span * ((rate[1] - rate[0]) / ((hi - lo) * h * h))[:, None]  # type: ignore[no-any-return]
        if family == "css":
            c = seg.take(self._css)
            e, de = css_cubic_bezier(c[:, 0], c[:, 1], c[:, 2], c[:, 3], u)
        else:
            e, de = ease(mode, u)
        return span * (de / h)[:, None] if order else seg.take(p[:-1]) + span * e[:, None]

    def _ease_rate(self, mode: str, family: str, seg: Segments, u: Array) -> Array:
        """d e / d u of an easing or CSS cubic-bezier segment at ``u``."""
        if family == "css":
            c = seg.take(self._css)
            return css_cubic_bezier(c[:, 0], c[:, 1], c[:, 2], c[:, 3], u)[1]
        return ease(mode, u)[1]


__all__ = ["CUBIC_MODES", "SCALAR_MODES", "ScalarChannel"]


_FAMILIES = np.array([SCALAR_MODE_TABLE[m].family for m in SCALAR_MODES])  # by mode code
