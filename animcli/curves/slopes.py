"""Per-key slopes (value units per second) of the cubic Hermite scalar modes.

Each function takes key times ``t (K,)`` and values ``p (K, D)`` and returns slopes ``(K, D)``.
With the slopes fixed, every cubic mode (catmull-rom, natural, pchip, akima, hermite, tcb)
is the same piecewise cubic Hermite curve, so the modes differ only here.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def _chords(t: Array, p: Array) -> tuple[Array, Array]:
    h = np.diff(t)
    return h, np.diff(p, axis=0) / h[:, None]


def catmull_rom(t: Array, p: Array) -> Array:
    """``m_i = (p_{i+1} - p_{i-1}) / (t_{i+1} - t_{i-1})``; the ends are one-sided chords."""
    m = np.empty_like(p)
    if len(t) < 2:
        m[:] = 0.0
        return m
    _, delta = _chords(t, p)
    m[0] = delta[0]
    m[-1] = delta[-1]
    if len(t) > 2:
        m[1:-1] = (p[2:] - p[:-2]) / (t[2:] - t[:-2])[:, None]
    return m


def natural(t: Array, p: Array) -> Array:
    """Slopes of the C2 natural cubic spline (second derivative 0 at both ends).

    Solves the tridiagonal system
    ``h_i m_{i-1} + 2(h_{i-1} + h_i) m_i + h_{i-1} m_{i+1} = 3(h_i δ_{i-1} + h_{i-1} δ_i)``
    with ``2 m_0 + m_1 = 3 δ_0`` and ``m_{n-1} + 2 m_n = 3 δ_{n-1}`` by the Thomas algorithm.
    """
    k = len(t)
    if k < 3:
        return catmull_rom(t, p)
    h, delta = _chords(t, p)
    sub = np.empty(k)
    diag = np.empty(k)
    sup = np.empty(k)
    rhs = np.empty_like(p)
    diag[0], sup[0], rhs[0] = 2.0, 1.0, 3.0 * delta[0]
    sub[-1], diag[-1], rhs[-1] = 1.0, 2.0, 3.0 * delta[-1]
    sub[1:-1] = h[1:]
    diag[1:-1] = 2.0 * (h[:-1] + h[1:])
    sup[1:-1] = h[:-1]
    rhs[1:-1] = 3.0 * (h[1:, None] * delta[:-1] + h[:-1, None] * delta[1:])
    return solve_tridiagonal(sub, diag, sup, rhs)


def solve_tridiagonal(sub: Array, diag: Array, sup: Array, rhs: Array) -> Array:
    """Solve a diagonally dominant tridiagonal system for ``rhs (K, D)`` (Thomas algorithm).

    The elimination factors depend only on the matrix and are computed on plain floats;
    the right-hand side is carried for all ``D`` columns at once.
    """
    k = len(diag)
    cp = [0.0] * k
    dp = np.empty_like(rhs)
    sub_l, diag_l, sup_l = sub.tolist(), diag.tolist(), sup.tolist()
    denom = diag_l[0]
    cp[0] = sup_l[0] / denom
    dp[0] = rhs[0] / denom
    for i in range(1, k):
        denom = diag_l[i] - sub_l[i] * cp[i - 1]
        cp[i] = sup_l[i] / denom
        dp[i] = (rhs[i] - sub_l[i] * dp[i - 1]) / denom
    x = np.empty_like(rhs)
    x[-1] = dp[-1]
    for i in range(k - 2, -1, -1):
        x[i] = dp[i] - cp[i] * x[i + 1]
    return x


def _pchip_edge(h0: float, h1: float, m0: Array, m1: Array) -> Array:
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    d = np.where(np.sign(d) != np.sign(m0), 0.0, d)
    return np.where((np.sign(m0) != np.sign(m1)) & (np.abs(d) > 3 * np.abs(m0)), 3 * m0, d)


def pchip(t: Array, p: Array) -> Array:
    """Fritsch–Carlson monotone slopes (weighted harmonic mean; 0 at local extrema), as SciPy."""
    if len(t) < 3:
        return catmull_rom(t, p)
    h, m = _chords(t, p)
    w1 = (2 * h[1:] + h[:-1])[:, None]
    w2 = (h[1:] + 2 * h[:-1])[:, None]
    flat = (np.sign(m[1:]) != np.sign(m[:-1])) | (m[1:] == 0) | (m[:-1] == 0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        whmean = (w1 / m[:-1] + w2 / m[1:]) / (w1 + w2)
        inner = np.where(flat, 0.0, 1.0 / whmean)
    d = np.empty_like(p)
    d[1:-1] = inner
    d[0] = _pchip_edge(h[0], h[1], m[0], m[1])
    d[-1] = _pchip_edge(h[-1], h[-2], m[-1], m[-2])
    return d


def akima(t: Array, p: Array) -> Array:
    """Akima (1970) slopes with two extrapolated chords at each end, as SciPy's default method."""
    if len(t) < 3:
        return catmull_rom(t, p)
    _, chords = _chords(t, p)
    m = np.empty((len(t) + 3, p.shape[1]))
    m[2:-2] = chords
    m[1] = 2 * m[2] - m[3]
    m[0] = 2 * m[1] - m[2]
    m[-2] = 2 * m[-3] - m[-4]
    m[-1] = 2 * m[-2] - m[-3]
    slopes = 0.5 * (m[3:] + m[:-3])
    dm = np.abs(np.diff(m, axis=0))
    f1, f2 = dm[2:], dm[:-2]
    f12 = f1 + f2
    defined = f12 > 1e-9 * np.max(f12)
    with np.errstate(divide="ignore", invalid="ignore"):
        weighted = m[1:-2] + (f2 / f12) * (m[2:-1] - m[1:-2])
    return np.where(defined, weighted, slopes)


def tcb(t: Array, p: Array, tension: Array, continuity: Array, bias: Array) -> tuple[Array, Array]:
    """Kochanek–Bartels incoming and outgoing slopes ``(K, D)`` from per-key ``T, C, B (K,)``.

    At the first and last key the missing neighbour difference is taken equal to the
    present one (and the missing interval equal to the present interval).
    """
    k = len(t)
    if k < 2:
        z = np.zeros_like(p)
        return z, z
    d = np.diff(p, axis=0)
    h = np.diff(t)
    back = np.concatenate((d[:1], d))  # p_i - p_{i-1}
    fwd = np.concatenate((d, d[-1:]))  # p_{i+1} - p_i
    h_back = np.concatenate((h[:1], h))
    h_fwd = np.concatenate((h, h[-1:]))
    tt, cc, bb = (np.asarray(a, dtype=np.float64)[:, None] for a in (tension, continuity, bias))
    out_t = ((1 - tt) * (1 + cc) * (1 + bb) / 2) * back + ((1 - tt) * (1 - cc) * (1 - bb) / 2) * fwd
    in_t = ((1 - tt) * (1 - cc) * (1 + bb) / 2) * back + ((1 - tt) * (1 + cc) * (1 - bb) / 2) * fwd
    total = (h_back + h_fwd)[:, None]
    # tangents are per unit segment parameter; dividing by the segment length gives per second
    out_slope = out_t * (2 * h_fwd[:, None] / total) / h_fwd[:, None]
    in_slope = in_t * (2 * h_back[:, None] / total) / h_back[:, None]
    return in_slope, out_slope
