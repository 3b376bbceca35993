"""Cubic Hermite keys with fitted in/out slopes, within a bound of dense samples.

Schneider's scheme for curve fitting, vectorised over every span at once: each span between two
keys gets the cubic Hermite through its end samples whose leaving and arriving slopes are the
least-squares fit to the samples inside; a span that misses a sample by more than the bound is
split at its worst sample (kept in the span's middle half, and moved to the nearest keyable
sample inside when there is one) and
both halves are fitted again, until every span holds. Passes then merge neighbouring spans
wherever one cubic over both still holds (not when refining keys given to start from).

Scalars and vectors are fitted per component and held per component; rotations are fitted on the
four quaternion components (sign-continuous samples) and held by the geodesic angle of the
normalised cubic, as glTF's CUBICSPLINE and animcli's rotation ``hermite`` play them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Index = NDArray[np.intp]
RIDGE = 1e-9  # pulls an under-determined span (0 or 1 sample inside) toward the straight line


class CubicKeys(NamedTuple):
    """Key indices ``(K,)`` into the samples and, per key, the arriving and leaving slopes
    ``(K, D)`` (value units per second; the first key's ``in`` and the last's ``out`` are unused)."""

    keys: Index
    slope_in: Array
    slope_out: Array


def fit_cubic_keys(t: Array, v: Array, bound: float, keyable: NDArray[np.bool_], rotation: bool,
                   start: Index | None = None, merge: bool | None = None) -> CubicKeys:  # fmt: skip
    """Cubic Hermite keys for samples ``t (N,)``, ``v (N, D)`` (rotations: ``(N, 4)`` unit
    quaternions w, x, y, z, sign-continuous) within ``bound`` (value units, or radians).

    Keys fall on samples where ``keyable`` is true, except where a span between two neighbouring
    keyable samples needs one more key inside it. ``start``: keys to begin from (increasing,
    first and last sample included), e.g. a fit to fewer samples; by default the two ends.
    ``merge``: whether to merge spans at the end (default: only when starting from the ends)."""
    v = v.reshape(len(t), -1)
    n = len(t)
    if n < 2:
        z = np.zeros((n, v.shape[1]))
        return CubicKeys(np.arange(n, dtype=np.intp), z, z)
    keyable = keyable.copy()
    keyable[[0, -1]] = True
    begin = np.array([0, n - 1], dtype=np.intp) if start is None else np.asarray(start, dtype=np.intp)
    spans_a, spans_b = begin[:-1], begin[1:]
    held: list[tuple[Index, Array, Array]] = []  # spans that hold: their starts and slopes
    while len(spans_a):
        m0, m1, worst, where = _fit(t, v, spans_a, spans_b, rotation)
        ok = worst <= bound
        held.append((spans_a[ok], m0[ok], m1[ok]))
        a, b, w = spans_a[~ok], spans_b[~ok], where[~ok]
        quarter = (b - a) // 4  # kept off the ends, so every round shortens spans by a quarter at least
        w = np.clip(w, a + quarter, b - quarter)
        split = split_points(a, b, w, keyable)
        spans_a = np.concatenate([a, split])
        spans_b = np.concatenate([split, b])
    firsts = np.concatenate([h[0] for h in held])
    order = np.argsort(firsts)
    keys = np.append(firsts[order], n - 1)
    m0 = np.concatenate([h[1] for h in held])[order]
    m1 = np.concatenate([h[2] for h in held])[order]
    if merge or (merge is None and start is None):  # a refinement of a fit keeps its keys
        keys, m0, m1 = _merge(t, v, keys, m0, m1, bound, rotation)
    d = v.shape[1]
    slope_in = np.zeros((len(keys), d))
    slope_out = np.zeros((len(keys), d))
    slope_out[:-1], slope_in[1:] = m0, m1
    return CubicKeys(keys, slope_in, slope_out)


def split_points(a: Index, b: Index, worst: Index, keyable: NDArray[np.bool_]) -> Index:
    """Per span, where to split: the keyable sample strictly inside nearest its worst sample, or
    the worst sample itself when none is keyable."""
    positions = np.flatnonzero(keyable)
    right = np.searchsorted(positions, worst)  # first keyable >= worst
    cand_r = positions[np.minimum(right, len(positions) - 1)]
    cand_l = positions[np.maximum(right - 1, 0)]
    ok_r = (cand_r > a) & (cand_r < b)
    ok_l = (cand_l > a) & (cand_l < b)
    pick_l = ok_l & (~ok_r | (worst - cand_l <= cand_r - worst))
    return np.where(pick_l, cand_l, np.where(ok_r, cand_r, worst))  # type: ignore[no-any-return]


def _merge(t: Array, v: Array, keys: Index, m0: Array, m1: Array, bound: float,
           rotation: bool) -> tuple[Index, Array, Array]:  # fmt: skip
    """Drop interior keys wherever one cubic over both spans beside it still holds: each pass
    tries every other key (so the tried merges do not overlap); the spans' slopes follow."""
    for parity in (1, 2, 1, 2):
        if len(keys) <= 2:
            break
        inner = np.arange(parity, len(keys) - 1, 2)
        f0, f1, worst, _ = _fit(t, v, keys[inner - 1], keys[inner + 1], rotation)
        ok = worst <= bound
        drop = inner[ok]
        if len(drop):
            m0[drop - 1], m1[drop - 1] = f0[ok], f1[ok]  # span drop-1 now reaches past the dropped key
            keys = np.delete(keys, drop)
            m0, m1 = np.delete(m0, drop, axis=0), np.delete(m1, drop, axis=0)
    return keys, m0, m1


def _fit(t: Array, v: Array, a: Index, b: Index, rotation: bool) -> tuple[Array, Array, Array, Index]:
    """Least-squares slopes of the spans ``a[i] .. b[i]``: leaving ``m0 (S, D)`` and arriving
    ``m1 (S, D)`` per second, each span's worst error and the sample where it is."""
    s = len(a)
    d = v.shape[1]
    gaps = b - a - 1
    pair = np.repeat(np.arange(s), gaps)
    inner = np.arange(len(pair)) - np.repeat(np.cumsum(gaps) - gaps, gaps) + np.repeat(a + 1, gaps)
    h = t[b] - t[a]
    chord = (v[b] - v[a]) / h[:, None]
    u = (t[inner] - t[a][pair]) / h[pair]
    u2 = u * u
    u3 = u2 * u
    f0 = (u3 - 2 * u2 + u) * h[pair]  # the leaving slope's weight
    f1 = (u3 - u2) * h[pair]  # the arriving slope's weight
    line = v[a][pair] + chord[pair] * (u * h[pair])[:, None]
    r = v[inner] - line
    s00 = np.bincount(pair, f0 * f0, minlength=s)
    s01 = np.bincount(pair, f0 * f1, minlength=s)
    s11 = np.bincount(pair, f1 * f1, minlength=s)
    ridge = RIDGE * (s00 + s11)
    s00, s11 = s00 + ridge, s11 + ridge
    det = s00 * s11 - s01 * s01
    det = np.where(det > 0, det, np.inf)  # nothing inside the span: the straight line
    r0 = np.stack([np.bincount(pair, f0 * r[:, j], minlength=s) for j in range(d)], axis=1)
    r1 = np.stack([np.bincount(pair, f1 * r[:, j], minlength=s) for j in range(d)], axis=1)
    d0 = (s11[:, None] * r0 - s01[:, None] * r1) / det[:, None]
    d1 = (s00[:, None] * r1 - s01[:, None] * r0) / det[:, None]
    fitted = line + f0[:, None] * d0[pair] + f1[:, None] * d1[pair]
    if rotation:
        fitted /= np.linalg.norm(fitted, axis=1, keepdims=True)
        off = 2 * np.arccos(np.minimum(np.abs(np.einsum("ij,ij->i", fitted, v[inner])), 1.0))
    else:
        off = np.max(np.abs(fitted - v[inner]), axis=1)
    worst = np.zeros(s)
    np.maximum.at(worst, pair, off)
    where = a + 1  # the worst sample of each span (spans with nothing inside: unused)
    if len(off):
        at_worst = off >= worst[pair]
        first = np.full(s, -1, dtype=np.intp)
        hits = np.flatnonzero(at_worst)
        first[pair[hits[::-1]]] = inner[hits[::-1]]  # the earliest worst sample wins
        where = np.where(first >= 0, first, a + 1)
    return chord + d0, chord + d1, worst, where
