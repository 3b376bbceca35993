"""Path channels: a space curve through points, travelled at a timing given along its arc length,
with an optional frame that follows it.

The curve is piecewise cubic, one polynomial per segment in local ``u ∈ [0, 1]`` (power form,
coefficients ``(S, 4, D)``):

- ``linear``: straight segments;
- ``catmull-rom``: Barry–Goldman's form with knots ``t_{i+1} = t_i + |P_{i+1} − P_i|^alpha``
  (``alpha`` 0 uniform, 0.5 centripetal, 1 chordal); an open path's missing end neighbours are the
  reflections ``2P_0 − P_1`` and ``2P_n − P_{n−1}``;
- ``natural``: the natural cubic spline through the points parametrised by cumulative chord
  length (periodic when closed);
- ``bezier``: cubic Bézier segments from each point's ``out`` and the next one's ``in`` handle
  offsets (in space).

Arc length ``s`` is found by Gauss–Legendre quadrature (16 nodes) on intervals subdivided until
halving changes nothing at 1e-14 of the length; the inverse ``u(s)`` is a cubic Hermite in ``s`` on
each interval (slopes ``1/|P'|``), its intervals split until it is within ``1e-11 · L`` of the exact
arc length at three points each. Sampling is then one search and one cubic per sample, as a lookup
table would be, but exact to that tolerance.

Frames (``orient``): ``tangent`` (forward along the travel direction, up the given ``up`` made
perpendicular), ``frenet`` (up along the binormal, the side toward the curvature; carried over
where the curve is straight) and ``rmf`` (rotation-minimising: Wang et al.'s double reflection on
a table of 4096 steps, and one reflection step from the table to each sample; a closed path spreads
the leftover twist evenly over the loop). The body's ``forward`` axis goes along the tangent; its up
axis is ``up`` made perpendicular to ``forward``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot
from .scalar import ScalarChannel

Array = NDArray[np.float64]
Index = NDArray[np.intp]
PATH_INTERPS = ("linear", "catmull-rom", "natural", "bezier")
PATH_ORIENTS = ("none", "tangent", "frenet", "rmf")
AXES = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1), "-x": (-1, 0, 0), "-y": (0, -1, 0), "-z": (0, 0, -1)}
GL_X, GL_W = np.polynomial.legendre.leggauss(16)
RMF_STEPS = 4096
ARC_TOL = 1e-14  # relative: quadrature intervals are split until halving changes less than this
INVERSE_TOL = 1e-11  # relative: the inverse u(s) is within this much arc length of exact
MAX_INTERVALS = 2_000_000  # arc-length intervals a path may need before it is refused
STRAIGHT = 1e-9  # curvature (1/length units) below which a Frenet frame is undefined


# -- the space curve --------------------------------------------------------------------------


def _hermite_coef(p0: Array, p1: Array, m0: Array, m1: Array) -> Array:
    """Power-form coefficients ``(S, 4, D)`` of cubic Hermite segments (tangents per unit u)."""
    return np.stack([p0, m0, 3 * (p1 - p0) - 2 * m0 - m1, 2 * (p0 - p1) + m0 + m1], axis=1)


def _bezier_coef(b0: Array, b1: Array, b2: Array, b3: Array) -> Array:
    return np.stack([b0, 3 * (b1 - b0), 3 * (b0 - 2 * b1 + b2), b3 - b0 + 3 * (b1 - b2)], axis=1)


def linear_coef(points: Array, closed: bool) -> Array:
    """Straight segments between the points (and back to the first when ``closed``)."""
    p = np.vstack([points, points[:1]]) if closed else points
    d = p[1:] - p[:-1]
    z = np.zeros_like(d)
    return np.stack([p[:-1], d, z, z], axis=1)


def catmull_rom_coef(points: Array, alpha: float, closed: bool) -> Array:
    """Barry–Goldman Catmull–Rom segments with knot spacing ``|ΔP|^alpha``."""
    n = len(points)
    if closed:
        ext = np.vstack([points[-1:], points, points[:2]])
    else:
        ext = np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])
    dt = np.linalg.norm(np.diff(ext, axis=0), axis=1) ** alpha
    dt = np.where(dt > 0, dt, 1.0)  # only the reflected ends of a 2-point path can meet here
    seg = n if closed else n - 1
    i = np.arange(seg)
    p0, p1, p2, p3 = ext[i], ext[i + 1], ext[i + 2], ext[i + 3]
    d0, d1, d2 = dt[i][:, None], dt[i + 1][:, None], dt[i + 2][:, None]
    m1 = (p1 - p0) / d0 - (p2 - p0) / (d0 + d1) + (p2 - p1) / d1
    m2 = (p2 - p1) / d1 - (p3 - p1) / (d1 + d2) + (p3 - p2) / d2
    return _hermite_coef(p1, p2, m1 * d1, m2 * d1)


def natural_coef(points: Array, closed: bool) -> Array:
    """The natural (closed: periodic) cubic spline through the points, parametrised by chord length."""
    p = np.vstack([points, points[:1]]) if closed else points
    h = np.linalg.norm(np.diff(p, axis=0), axis=1)
    m = len(h)  # segments
    k = len(p)
    if closed:  # second derivatives M_0 .. M_{m-1}, periodic
        a = np.zeros((m, m))
        rhs = np.zeros((m, p.shape[1]))
        for j in range(m):
            hp, hn = h[j - 1], h[j]
            a[j, (j - 1) % m] += hp
            a[j, j] += 2 * (hp + hn)
            a[j, (j + 1) % m] += hn
            rhs[j] = 6 * ((p[j + 1] - p[j]) / hn - (p[j] - p[j - 1 if j else m - 1]) / hp)
        second = np.linalg.solve(a, rhs)
        second = np.vstack([second, second[:1]])
    else:
        second = np.zeros((k, p.shape[1]))
        if k > 2:
            a = np.zeros((k - 2, k - 2))
            rhs = np.zeros((k - 2, p.shape[1]))
            for j in range(1, k - 1):
                a[j - 1, j - 1] = 2 * (h[j - 1] + h[j])
                if j > 1:
                    a[j - 1, j - 2] = h[j - 1]
                if j < k - 2:
                    a[j - 1, j] = h[j]
                rhs[j - 1] = 6 * ((p[j + 1] - p[j]) / h[j] - (p[j] - p[j - 1]) / h[j - 1])
            second[1:-1] = np.linalg.solve(a, rhs)
    hh = h[:, None]
    slope0 = (p[1:] - p[:-1]) / hh - hh * (2 * second[:-1] + second[1:]) / 6
    slope1 = (p[1:] - p[:-1]) / hh + hh * (second[:-1] + 2 * second[1:]) / 6
    return _hermite_coef(p[:-1], p[1:], slope0 * hh, slope1 * hh)


def bezier_coef(points: Array, ins: Array, outs: Array, closed: bool) -> Array:
    """Bézier segments ``P_i, P_i + out_i, P_{i+1} + in_{i+1}, P_{i+1}``."""
    idx = np.arange(len(points))
    nxt = np.roll(idx, -1) if closed else idx[1:]
    cur = idx if closed else idx[:-1]
    return _bezier_coef(points[cur], points[cur] + outs[cur], points[nxt] + ins[nxt], points[nxt])


def default_handles(points: Array, closed: bool) -> tuple[Array, Array]:
    """``in`` and ``out`` offsets of uniform Catmull–Rom (a sixth of the neighbours' chord)."""
    if closed:
        chord = np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0)
    else:
        ext = np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])
        chord = ext[2:] - ext[:-2]
    return -chord / 6, chord / 6


def _poly(coef: Array, seg: Index, u: Array, order: int) -> Array:
    """The ``order``-th derivative (0–2, per unit u) of segments ``seg`` at ``u``: ``(M, D)``."""
    c = coef[seg]
    uu = u[:, None]
    if order == 0:
        return c[:, 0] + uu * (c[:, 1] + uu * (c[:, 2] + uu * c[:, 3]))  # type: ignore[no-any-return]
    if order == 1:
        return c[:, 1] + uu * (2 * c[:, 2] + uu * 3 * c[:, 3])  # type: ignore[no-any-return]
    return 2 * c[:, 2] + 6 * uu * c[:, 3]  # type: ignore[no-any-return]


def _speed(coef: Array, seg: Index, u: Array) -> Array:
    return np.linalg.norm(_poly(coef, seg, u, 1), axis=1)  # type: ignore[no-any-return]


def _integral(coef: Array, seg: Index, u0: Array, u1: Array) -> Array:
    """Arc length from ``u0`` to ``u1`` on segments ``seg``, by 16-node Gauss–Legendre."""
    mid, half = (u0 + u1) / 2, (u1 - u0) / 2
    nodes = mid[:, None] + half[:, None] * GL_X
    speed = _speed(coef, np.repeat(seg, len(GL_X)), nodes.ravel()).reshape(nodes.shape)
    return half * (speed @ GL_W)  # type: ignore[no-any-return]


@dataclass
class ArcTable:
    """Breakpoints of the inverse ``u(s)``: per interval its segment, ``u`` and ``s`` at both ends
    and ``du/ds`` there; ``length`` the whole arc length."""

    seg: Index
    u0: Array
    u1: Array
    s0: Array
    s1: Array
    d0: Array
    d1: Array
    length: float


def arc_table(coef: Array) -> ArcTable:
    """The arc-length table of a curve (see the module docstring)."""
    nseg = len(coef)
    seg = np.arange(nseg)
    u0, u1 = np.zeros(nseg), np.ones(nseg)
    # 1. quadrature intervals: split until halving changes less than ARC_TOL of the total
    whole = _integral(coef, seg, u0, u1)
    total = float(whole.sum()) or 1.0
    done: list[tuple[Index, Array, Array, Array]] = []
    for _ in range(40):
        if len(seg) > MAX_INTERVALS:
            raise ValueError("the path is too irregular to measure its arc length (a near-cusp or extreme spacing)")
        mid = (u0 + u1) / 2
        left, right = _integral(coef, seg, u0, mid), _integral(coef, seg, mid, u1)
        ok = np.abs(left + right - whole) <= ARC_TOL * total
        done.append((seg[ok], u0[ok], u1[ok], (left + right)[ok]))
        seg, u0, u1, mid = seg[~ok], u0[~ok], u1[~ok], mid[~ok]
        if not len(seg):
            break
        lw, rw = left[~ok], right[~ok]
        seg, u0, u1, whole = np.concatenate([seg, seg]), np.concatenate([u0, mid]), np.concatenate([mid, u1]), \
            np.concatenate([lw, rw])  # fmt: skip
    if len(seg):
        done.append((seg, u0, u1, whole))
    seg = np.concatenate([d[0] for d in done])
    u0 = np.concatenate([d[1] for d in done])
    u1 = np.concatenate([d[2] for d in done])
    piece = np.concatenate([d[3] for d in done])
    order = np.lexsort((u0, seg))
    seg, u0, u1, piece = seg[order], u0[order], u1[order], piece[order]
    # 2. the inverse: split intervals until the Hermite u(s) is within INVERSE_TOL · L
    s1 = np.cumsum(piece)
    s0 = s1 - piece
    length = float(s1[-1]) if len(s1) else 0.0
    tol = INVERSE_TOL * max(length, 1e-300)
    final: list[tuple[Index, Array, Array, Array, Array]] = []
    for _ in range(60):
        if len(seg) > MAX_INTERVALS:
            raise ValueError("the path is too irregular to invert its arc length (a near-cusp or extreme spacing)")
        bad = _inverse_misses(coef, seg, u0, u1, s0, s1, tol)
        final.append((seg[~bad], u0[~bad], u1[~bad], s0[~bad], s1[~bad]))
        if not bad.any():
            break
        seg, u0, u1, s0, s1 = seg[bad], u0[bad], u1[bad], s0[bad], s1[bad]
        mid = (u0 + u1) / 2
        sm = s0 + _integral(coef, seg, u0, mid)
        seg, u0, u1, s0, s1 = (np.concatenate([seg, seg]), np.concatenate([u0, mid]), np.concatenate([mid, u1]),
                               np.concatenate([s0, sm]), np.concatenate([sm, s1]))  # fmt: skip
    else:
        final.append((seg, u0, u1, s0, s1))
    seg = np.concatenate([f[0] for f in final])
    u0 = np.concatenate([f[1] for f in final])
    u1 = np.concatenate([f[2] for f in final])
    s0 = np.concatenate([f[3] for f in final])
    s1 = np.concatenate([f[4] for f in final])
    order = np.argsort(s0, kind="stable")
    seg, u0, u1, s0, s1 = seg[order], u0[order], u1[order], s0[order], s1[order]
    d0, d1 = _slopes(coef, seg, u0, u1, s0, s1)
    return ArcTable(seg, u0, u1, s0, s1, d0, d1, length)


def _packed(coef: Array, tab: ArcTable) -> Array:
    """Per inverse interval ``(K, 17)``: its start ``s0``, the power-form coefficients of its
    Hermite ``u(x)`` in ``x = s − s0``, and its segment's 12 polynomial coefficients."""
    h = tab.s1 - tab.s0
    safe = np.where(h > 0, h, 1.0)
    du = tab.u1 - tab.u0
    a0, a1 = tab.u0, tab.d0
    a2 = np.where(h > 0, (3 * du / safe - 2 * tab.d0 - tab.d1) / safe, 0.0)
    a3 = np.where(h > 0, (tab.d0 + tab.d1 - 2 * du / safe) / safe**2, 0.0)
    return np.column_stack([tab.s0, a0, a1, a2, a3, coef[tab.seg].reshape(len(tab.seg), 12)])


def _slopes(coef: Array, seg: Index, u0: Array, u1: Array, s0: Array, s1: Array) -> tuple[Array, Array]:
    """``du/ds`` at both ends of each interval (the chord's where the curve stops, at a cusp)."""
    chord = (u1 - u0) / np.maximum(s1 - s0, 1e-300)
    v0, v1 = _speed(coef, seg, u0), _speed(coef, seg, u1)
    d0 = np.where(v0 > 1e-12 * np.maximum(v1, 1e-300), 1 / np.maximum(v0, 1e-300), chord)
    d1 = np.where(v1 > 1e-12 * np.maximum(v0, 1e-300), 1 / np.maximum(v1, 1e-300), chord)
    return d0, d1


def _hermite_u(s: Array, u0: Array, u1: Array, s0: Array, s1: Array, d0: Array, d1: Array) -> Array:
    h = s1 - s0
    x = np.where(h > 0, (s - s0) / np.where(h > 0, h, 1.0), 0.0)
    x2 = x * x
    x3 = x2 * x
    return (2 * x3 - 3 * x2 + 1) * u0 + (x3 - 2 * x2 + x) * h * d0 + (3 * x2 - 2 * x3) * u1 + (x3 - x2) * h * d1  # type: ignore[no-any-return]


def _inverse_misses(coef: Array, seg: Index, u0: Array, u1: Array, s0: Array, s1: Array,
                    tol: float) -> NDArray[np.bool_]:  # fmt: skip
    """Which intervals' Hermite inverse misses the exact arc length by more than ``tol`` at a
    quarter, half or three quarters of the way (or leaves the interval)."""
    d0, d1 = _slopes(coef, seg, u0, u1, s0, s1)
    bad = np.zeros(len(seg), dtype=bool)
    for frac in (0.25, 0.5, 0.75):
        target = s0 + frac * (s1 - s0)
        u = _hermite_u(target, u0, u1, s0, s1, d0, d1)
        inside = (u >= u0) & (u <= u1)
        got = s0 + _integral(coef, seg, u0, np.clip(u, u0, u1))
        bad |= ~inside | (np.abs(got - target) > tol)
    return bad


# -- the channel ------------------------------------------------------------------------------


class PathChannel:
    """A path: positions ``(M, D)`` (D = 2 or 3) at times, from ``points (K, D)``, an ``interp``,
    ``closed``, a ``timing`` :class:`ScalarChannel` giving the fraction of the arc length travelled
    (``units="fraction"``) or the distance (``units="length"``), and an optional frame.

    ``sample(t)`` gives positions; ``orientation(t)`` unit quaternions ``(M, 4)`` w, x, y, z (3D,
    or about z in 2D); ``heading(t)`` the 2D turn about z (radians); ``distance(t)`` the arc-length
    position (clamped to ``[0, L]`` on an open path); ``sample(t, derivative=True)`` the velocity.
    """

    kind = "path"

    def __init__(self, points: Any, timing: ScalarChannel, interp: str = "catmull-rom", closed: bool = False,
                 alpha: float = 0.5, handles: tuple[Array, Array] | None = None, units: str = "fraction",
                 orient: str = "none", forward: str = "x", up: Any = (0.0, 0.0, 1.0)) -> None:  # fmt: skip
        p = np.asarray(points, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] not in (2, 3) or len(p) < 2:
            raise ValueError("a path needs at least 2 points of 2 or 3 coordinates")
        if not np.all(np.isfinite(p)):
            raise ValueError("path points must be finite")
        with np.errstate(all="ignore"):
            gaps = np.linalg.norm(np.diff(np.vstack([p, p[:1]]) if closed else p, axis=0), axis=1)
        if np.any(gaps == 0):
            i = int(np.flatnonzero(gaps == 0)[0])
            raise ValueError(f"points {i} and {(i + 1) % len(p)} are the same point (a path needs distinct neighbours)")
        if closed and len(p) < 3:
            raise ValueError("a closed path needs at least 3 points")
        if interp not in PATH_INTERPS:
            raise ValueError(f"interp must be one of {', '.join(PATH_INTERPS)}")
        if orient not in PATH_ORIENTS:
            raise ValueError(f"orient must be one of {', '.join(PATH_ORIENTS)}")
        self.points, self.dim, self.closed, self.interp, self.alpha = p, p.shape[1], closed, interp, float(alpha)
        self.timing, self.units, self.orient = timing, units, orient
        self.forward = np.array(AXES[forward], dtype=np.float64)
        self.forward_name = forward
        self.up = np.asarray(up, dtype=np.float64)
        if self.up.shape != (3,) or not np.linalg.norm(self.up) > 0:
            raise ValueError("up must be a non-zero 3-vector")
        self.up = self.up / np.linalg.norm(self.up)
        if self.dim == 3 and abs(self.up @ self.forward) > 1 - 1e-12:
            raise ValueError(f"up {self.up.tolist()} is along the forward axis {forward}; choose another")
        self.handles = handles
        with np.errstate(all="ignore"):  # overflowing points are refused just below, not warned about
            if interp == "linear":
                coef = linear_coef(p, closed)
            elif interp == "catmull-rom":
                coef = catmull_rom_coef(p, self.alpha, closed)
            elif interp == "natural":
                coef = natural_coef(p, closed)
            else:
                ins, outs = handles if handles is not None else default_handles(p, closed)
                coef = bezier_coef(p, ins, outs, closed)
        self.coef = np.concatenate([coef, np.zeros((len(coef), 4, 3 - self.dim))], axis=2)  # always 3D inside
        nseg = len(self.coef)
        with np.errstate(all="ignore"):
            whole = _integral(self.coef, np.arange(nseg), np.zeros(nseg), np.ones(nseg))
            finite = bool(np.all(np.isfinite(self.coef))) and bool(np.all(np.isfinite(whole)))
        if not finite:
            raise ValueError("the path's points are too far apart to measure: its length overflows")
        self.table = arc_table(self.coef)
        self.length = self.table.length
        self._packed = np.ascontiguousarray(_packed(self.coef, self.table).T)  # (17, K): gathered per row
        self.times = timing.times
        self.extrapolate = timing.extrapolate
        self.modes = list(timing.modes)
        self._rmf: tuple[Array, Array, Array, Array, float] | None = None

    # -- arc length ------------------------------------------------------------------------

    def distance(self, t: Any) -> Array:
        """The arc-length position ``s(t)`` (length units): the timing's fraction times the length
        (or its distance), clamped to ``[0, L]`` on an open path and unwrapped on a closed one."""
        u = np.asarray(self.timing.sample(np.asarray(t, dtype=np.float64)), dtype=np.float64)
        s = u * self.length if self.units == "fraction" else u
        return s if self.closed else np.clip(s, 0.0, self.length)  # type: ignore[no-any-return]

    def distance_rate(self, t: Any) -> Array:
        """``ds/dt`` (zero where an open path's position is clamped at an end)."""
        t = np.asarray(t, dtype=np.float64)
        rate = np.asarray(self.timing.sample(t, derivative=True), dtype=np.float64)
        rate = rate * self.length if self.units == "fraction" else rate
        if not self.closed:
            u = np.asarray(self.timing.sample(t), dtype=np.float64)
            s = u * self.length if self.units == "fraction" else u
            rate = np.where((s < 0) | (s > self.length), 0.0, rate)
        return rate  # type: ignore[no-any-return]

    def locate(self, s: Array) -> tuple[Index, Array]:
        """Segment and local ``u`` of arc-length positions ``s``."""
        tab = self.table
        s = np.mod(s, self.length) if self.closed else np.clip(s, 0.0, self.length)
        k = np.clip(np.searchsorted(tab.s0, s, side="right") - 1, 0, len(tab.s0) - 1)
        u = _hermite_u(s, tab.u0[k], tab.u1[k], tab.s0[k], tab.s1[k], tab.d0[k], tab.d1[k])
        return tab.seg[k], np.clip(u, tab.u0[k], tab.u1[k])

    def at_distance(self, s: Any, order: int = 0) -> Array:
        """The curve (or its ``order``-th derivative per unit u) at arc-length positions ``s``: ``(M, 3)``."""
        s = np.asarray(s, dtype=np.float64).reshape(-1)
        if order:
            seg, u = self.locate(s)
            return _poly(self.coef, seg, u, order)
        s = np.mod(s, self.length) if self.closed else np.clip(s, 0.0, self.length)
        k = np.clip(np.searchsorted(self.table.s0, s, side="right") - 1, 0, len(self.table.s0) - 1)
        row = np.take(self._packed, k, axis=1)  # (17, M): the interval's inverse and its segment's polynomial
        x = s - row[0]
        u = row[1] + x * (row[2] + x * (row[3] + x * row[4]))
        out = np.empty((3, len(s)))
        for d in range(3):
            out[d] = row[5 + d] + u * (row[8 + d] + u * (row[11 + d] + u * row[14 + d]))
        return out.T

    def arc_length_of(self, seg: Index, u: Array) -> Array:
        """The exact arc length from the start to ``(seg, u)`` (quadrature from the table)."""
        tab = self.table
        key = seg.astype(np.float64) + u
        starts = tab.seg.astype(np.float64) + tab.u0
        k = np.clip(np.searchsorted(starts, key, side="right") - 1, 0, len(starts) - 1)
        return tab.s0[k] + _integral(self.coef, seg, tab.u0[k], u)  # type: ignore[no-any-return]

    # -- sampling --------------------------------------------------------------------------

    def sample(self, t: Any, order: int = 0, derivative: bool = False) -> Array:
        """Positions ``(M, D)`` at times ``t``; with ``derivative`` the velocity (units per second)."""
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        if derivative or order == 1:
            tangent = self.tangent(t)
            return (tangent * self.distance_rate(t)[:, None])[:, : self.dim]  # type: ignore[no-any-return]
        return self.at_distance(self.distance(t))[:, : self.dim]

    def tangent(self, t: Any) -> Array:
        """Unit tangents ``(M, 3)`` along the direction of increasing arc length."""
        d = self.at_distance(self.distance(np.asarray(t, dtype=np.float64).reshape(-1)), 1)
        n = np.linalg.norm(d, axis=1, keepdims=True)
        return d / np.where(n > 0, n, 1.0)  # type: ignore[no-any-return]

    def heading(self, t: Any) -> Array:
        """2D: the turn about z (radians) that takes the ``forward`` axis onto the tangent."""
        tan = self.tangent(t)
        return np.arctan2(tan[:, 1], tan[:, 0]) - np.arctan2(self.forward[1], self.forward[0])  # type: ignore[no-any-return]

    def orientation(self, t: Any) -> Array:
        """Unit quaternions ``(M, 4)`` w, x, y, z of the frame that follows the path."""
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        if self.dim == 2:
            return rot.quat_from_axis_angle(np.array([0.0, 0.0, 1.0]), self.heading(t))
        s = self.distance(t)
        tan = self.at_distance(s, 1)
        tan /= np.maximum(np.linalg.norm(tan, axis=1, keepdims=True), 1e-300)
        if self.orient == "frenet":
            up = self._frenet_up(s, tan)
        elif self.orient == "rmf":
            up = self._rmf_up(s, tan)
        else:
            up = self.up - (tan @ self.up)[:, None] * tan
            n = np.linalg.norm(up, axis=1, keepdims=True)
            fallback = _perpendicular(tan)
            up = np.where(n > 1e-12, up / np.maximum(n, 1e-300), fallback)
        return self._frame_quats(tan, up)

    def _frame_quats(self, tan: Array, up: Array) -> Array:
        """The rotation taking the body's forward axis to ``tan`` and its up axis to ``up``."""
        body_up = self.up - (self.up @ self.forward) * self.forward
        body_up /= np.linalg.norm(body_up)
        body = np.stack([self.forward, body_up, np.cross(self.forward, body_up)], axis=1)  # columns
        world = np.stack([tan, up, np.cross(tan, up)], axis=2)  # (M, 3, 3) columns
        return rot.quat_from_matrix(world @ body.T)

    def _frenet_up(self, s: Array, tan: Array) -> Array:
        """The binormal ``T × N`` (N toward the curvature), carried over where the curve is straight."""
        d1 = self.at_distance(s, 1)
        d2 = self.at_distance(s, 2)
        speed = np.linalg.norm(d1, axis=1)
        normal = d2 - (np.einsum("ij,ij->i", d2, tan))[:, None] * tan
        curv = np.linalg.norm(normal, axis=1) / np.maximum(speed**2, 1e-300)
        defined = curv > STRAIGHT
        binormal = np.cross(tan, normal / np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300))
        if defined.all():
            return binormal  # type: ignore[no-any-return]
        order = np.argsort(s, kind="stable")
        idx = np.where(defined[order], np.arange(len(s)), -1)
        np.maximum.accumulate(idx, out=idx)
        first = int(np.argmax(defined[order])) if defined.any() else -1
        idx = np.where(idx < 0, first, idx)
        carried = np.empty_like(binormal)
        if first < 0:  # straight everywhere: the tangent frame's up
            up = self.up - (tan @ self.up)[:, None] * tan
            return up / np.maximum(np.linalg.norm(up, axis=1, keepdims=True), 1e-300)  # type: ignore[no-any-return]
        carried[order] = binormal[order][idx]
        # keep the carried up perpendicular to this sample's tangent
        carried -= np.einsum("ij,ij->i", carried, tan)[:, None] * tan
        carried /= np.maximum(np.linalg.norm(carried, axis=1, keepdims=True), 1e-300)
        return np.where(defined[:, None], binormal, carried)  # type: ignore[no-any-return]

    def straight_fraction(self) -> float:
        """The fraction of the arc length where the Frenet frame is undefined (``check`` reports it)."""
        s = np.linspace(0, self.length, 2001)
        d1, d2 = self.at_distance(s, 1), self.at_distance(s, 2)
        speed = np.linalg.norm(d1, axis=1)
        tan = d1 / np.maximum(speed[:, None], 1e-300)
        normal = d2 - (np.einsum("ij,ij->i", d2, tan))[:, None] * tan
        curv = np.linalg.norm(normal, axis=1) / np.maximum(speed**2, 1e-300)
        return float(np.mean(curv <= STRAIGHT))

    def _rmf_table(self) -> tuple[Array, Array, Array, Array, float]:
        """Positions, tangents and up vectors at ``RMF_STEPS + 1`` even arc-length steps by double
        reflection, and the closed loop's leftover twist (radians, to spread over the loop)."""
        if self._rmf is not None:
            return self._rmf
        s = np.linspace(0.0, self.length, RMF_STEPS + 1)
        x = self.at_distance(s)
        tan = self.at_distance(s, 1)
        tan /= np.maximum(np.linalg.norm(tan, axis=1, keepdims=True), 1e-300)
        if self.closed:
            x[-1], tan[-1] = x[0], tan[0]
        r = np.empty_like(tan)
        r0 = self.up - (tan[0] @ self.up) * tan[0]
        r[0] = r0 / np.linalg.norm(r0) if np.linalg.norm(r0) > 1e-12 else _perpendicular(tan[:1])[0]
        xs, ts = x.tolist(), tan.tolist()
        cur = r[0].tolist()
        out = [cur]
        for i in range(RMF_STEPS):
            cur = _reflect_twice(xs[i], ts[i], cur, xs[i + 1], ts[i + 1])
            out.append(cur)
        r = np.array(out)
        twist = 0.0
        if self.closed:  # the angle about the tangent from where the frame came back to where it began
            twist = float(np.arctan2(np.cross(r[-1], r[0]) @ tan[0], r[-1] @ r[0]))
        self._rmf = (s, x, tan, r, twist)
        return self._rmf

    def _rmf_up(self, s: Array, tan: Array) -> Array:
        table_s, x, ttab, r, twist = self._rmf_table()
        ss = np.mod(s, self.length) if self.closed else np.clip(s, 0.0, self.length)
        k = np.clip(np.searchsorted(table_s, ss, side="right") - 1, 0, RMF_STEPS - 1)
        pos = self.at_distance(ss)
        up = _reflect_twice_rows(x[k], ttab[k], r[k], pos, tan)
        if twist:
            angle = twist * ss / self.length
            c, sn = np.cos(angle)[:, None], np.sin(angle)[:, None]
            up = up * c + np.cross(tan, up) * sn
        up -= np.einsum("ij,ij->i", up, tan)[:, None] * tan
        return up / np.maximum(np.linalg.norm(up, axis=1, keepdims=True), 1e-300)  # type: ignore[no-any-return]

    def angular_velocity(self, t: Any) -> Array:
        """World angular velocity ``(M, 3)`` (radians per second) of the frame, by central
        differences of the orientation over 1e-6 s."""
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        h = 1e-6 * np.maximum(1.0, np.abs(t))
        qa, qb = self.orientation(t - h), self.orientation(t + h)
        qb = qb * np.copysign(1.0, np.einsum("ij,ij->i", qa, qb))[:, None]
        rel = rot.quat_multiply(qb, rot.quat_conjugate(qa))  # world-frame change
        return rot.rotvec_from_quat(rel) / (2 * h)[:, None]  # type: ignore[no-any-return]


def _perpendicular(tan: Array) -> Array:
    """Some unit vector perpendicular to each tangent."""
    helper = np.where(np.abs(tan[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    p = np.cross(tan, helper)
    return p / np.linalg.norm(p, axis=1, keepdims=True)  # type: ignore[no-any-return]


def _reflect_twice(x0: list[float], t0: list[float], r0: list[float], x1: list[float], t1: list[float]) -> list[float]:
    """One step of Wang et al.'s double reflection (plain floats: the table is sequential)."""
    v1 = [x1[0] - x0[0], x1[1] - x0[1], x1[2] - x0[2]]
    c1 = v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2]
    if c1 == 0:
        return r0
    a = 2 * (v1[0] * r0[0] + v1[1] * r0[1] + v1[2] * r0[2]) / c1
    b = 2 * (v1[0] * t0[0] + v1[1] * t0[1] + v1[2] * t0[2]) / c1
    rl = [r0[i] - a * v1[i] for i in range(3)]
    tl = [t0[i] - b * v1[i] for i in range(3)]
    v2 = [t1[i] - tl[i] for i in range(3)]
    c2 = v2[0] * v2[0] + v2[1] * v2[1] + v2[2] * v2[2]
    if c2 == 0:
        return rl
    d = 2 * (v2[0] * rl[0] + v2[1] * rl[1] + v2[2] * rl[2]) / c2
    return [rl[i] - d * v2[i] for i in range(3)]


def _reflect_twice_rows(x0: Array, t0: Array, r0: Array, x1: Array, t1: Array) -> Array:
    """The double reflection from each row's table point to its sample (vectorised)."""
    v1 = x1 - x0
    c1 = np.einsum("ij,ij->i", v1, v1)
    safe1 = np.where(c1 > 0, c1, 1.0)
    rl = r0 - (2 * np.einsum("ij,ij->i", v1, r0) / safe1 * (c1 > 0))[:, None] * v1
    tl = t0 - (2 * np.einsum("ij,ij->i", v1, t0) / safe1 * (c1 > 0))[:, None] * v1
    v2 = t1 - tl
    c2 = np.einsum("ij,ij->i", v2, v2)
    safe2 = np.where(c2 > 0, c2, 1.0)
    return rl - (2 * np.einsum("ij,ij->i", v2, rl) / safe2 * (c2 > 0))[:, None] * v2  # type: ignore[no-any-return]
