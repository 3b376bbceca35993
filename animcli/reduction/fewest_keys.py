"""The fewest linear (rotations: slerp) keys at given samples that stay within a bound of them.

Dynamic programming over the samples (the Imai–Iri graph): key ``a`` may be followed by key
``b`` when the straight line (great arc) between samples ``a`` and ``b`` passes within the bound
of every sample in between; the fewest keys is the shortest path from the first sample to the
last in that graph. Unlike Douglas–Peucker's greedy split, this is the optimum among keys placed
at the samples.

How it stays fast (everything vectorised over the samples):

1. ``reach[a]``, the farthest ``b`` with an edge ``(a, b)``, for every ``a``. Scalars and vectors
   get it exactly from one sweep over the offset ``b - a`` that keeps, per ``a`` and component,
   the interval of slopes passing within the bound of every sample so far (a cone). Rotations get
   an upper limit from a necessary cone (the angle from ``a`` must stay within the bound of a
   constant rate), then test arcs from that limit down, exactly, until one holds.
2. The breadth-first search on the relaxation where ``a`` reaches every node up to ``reach[a]``:
   its layers are intervals, so it is one ``max`` per layer. The relaxation has every real edge,
   so its path is no longer than the optimum.
3. Walking back, each step picks a node of the previous layer whose edge to the current one holds
   (tested exactly). Then the path is real and as short as the relaxation's: optimal. Only where
   no such node exists (an edge set with holes that matter; rare) does the search run on the
   exact graph of every edge instead.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Index = NDArray[np.intp]
Holds = Callable[[Index, Index], NDArray[np.bool_]]
PROBES = np.array([0.5])  # where a candidate arc is screened before its full test
SAFETY = 1.0 - 1e-9  # the search works to a hair inside the bound, so rounding cannot cross it


def fewest_linear_keys(t: Array, v: Array, bound: float, beat: int | None = None) -> Index | None:
    """Indices into ``t (N,)`` (increasing) of the fewest keys whose linear interpolation stays
    within ``bound`` (each component) of every sample ``v (N,)`` or ``(N, D)``; always the first
    and the last sample. With ``beat``: ``None`` as soon as they are shown to be more than that
    many (so a caller comparing methods skips the rest of the search)."""
    v = v.reshape(len(t), -1)
    n = len(t)
    if n <= 2:
        return np.arange(n, dtype=np.intp)
    eps = bound * SAFETY
    reach = _cone_reach(t, lambda a, b: v[b] - v[a], eps, v.shape[1])
    if beat is not None and _layers(reach) > beat:
        return None
    return _fewest(reach, lambda a, b: lines_hold(t, v, a, b, eps))


def fewest_slerp_keys(t: Array, q: Array, bound: float, beat: int | None = None) -> Index | None:
    """Indices into ``t (N,)`` (increasing) of the fewest keys whose slerp stays within ``bound``
    radians (geodesic angle) of every sample ``q (N, 4)`` (unit, w, x, y, z, sign-continuous);
    always the first and the last sample. ``beat``: as for :func:`fewest_linear_keys`."""
    n = len(t)
    if n <= 2:
        return np.arange(n, dtype=np.intp)
    eps = bound * SAFETY
    near = np.cos(eps / 2)  # |<slerp, sample>| at least this

    def holds(a: Index, b: Index) -> NDArray[np.bool_]:
        return arcs_hold(t, q, a, b, near)

    def probe(a: Index, b: Index) -> NDArray[np.bool_]:
        return arcs_hold(t, q, a, b, near, PROBES)

    limit = _reach_limit(t, q, eps)
    if beat is not None and _layers(limit) > beat:  # even the necessary cone needs more
        return None
    return _fewest(_farthest(limit, holds, probe), holds)


def _reach_limit(t: Array, q: Array, eps: float) -> Index:
    """Per sample ``a``, a ``b`` beyond which no arc from ``a`` can hold: slerp turns at a constant
    rate, so the angle from ``a`` to each sample between must be within ``eps`` of rate × time."""

    def angle(a: Index, b: Index) -> Array:
        return (2 * np.arccos(np.minimum(np.abs(np.einsum("ij,ij->i", q[a], q[b])), 1.0)))[:, None]

    return _cone_reach(t, angle, eps, 1)


def _cone_reach(t: Array, rise: Callable[[Index, Index], Array], eps: float, width: int) -> Index:
    """Per sample ``a``, the farthest ``b`` whose rate ``rise(a, b) / (t_b - t_a)`` (``(P, width)``)
    lies, for every component, within the cone of rates that keeps ``rise`` within ``eps`` of a
    straight line at every sample between (the last sample reaches itself). One sweep over the
    offset ``b - a``, vectorised over every ``a``; an ``a`` leaves the sweep when its cone is empty."""
    n = len(t)
    bases = np.arange(n - 1, dtype=np.intp)
    reach = np.arange(1, n + 1, dtype=np.intp)
    reach[-1] = n - 1
    lo = np.full((n - 1, width), -np.inf)
    hi = np.full((n - 1, width), np.inf)
    offset = 1
    while len(bases):
        ends = bases + offset
        inside = ends < n
        if not inside.all():
            bases, lo, hi, ends = bases[inside], lo[inside], hi[inside], ends[inside]
            if not len(bases):
                break
        dt = (t[ends] - t[bases])[:, None]
        r = rise(bases, ends)
        slope = r / dt
        ok = np.all((slope >= lo) & (slope <= hi), axis=1)
        reach[bases[ok]] = ends[ok]
        np.maximum(lo, (r - eps) / dt, out=lo)
        np.minimum(hi, (r + eps) / dt, out=hi)
        alive = np.all(lo <= hi, axis=1)
        if not alive.all():
            bases, lo, hi = bases[alive], lo[alive], hi[alive]
        offset += 1
    return reach


def _farthest(limit: Index, holds: Holds, probe: Holds | None = None) -> Index:
    """Per node ``a``, the farthest ``b ≤ limit[a]`` whose edge holds (``a + 1`` always does),
    searched down from the limit for every node at once; ``probe``, a cheaper necessary test,
    screens each candidate before ``holds`` does."""
    n = len(limit)
    reach = limit.copy()
    todo = np.flatnonzero(reach > np.arange(n) + 1)
    while len(todo):
        ok = np.ones(len(todo), dtype=bool) if probe is None else probe(todo, reach[todo])
        ok[ok] = holds(todo[ok], reach[todo[ok]])
        todo = todo[~ok]
        reach[todo] -= 1
        todo = todo[reach[todo] > todo + 1]
    return reach


def lines_hold(t: Array, v: Array, a: Index, b: Index, eps: float) -> NDArray[np.bool_]:
    """For each pair of samples ``a[i] < b[i]``: whether the line between them passes within
    ``eps`` (each component) of every sample between them; ``v (N, D)``."""
    return worst_between(t, v, a, b, rotation=False)[0] <= eps  # type: ignore[no-any-return]


def worst_between(t: Array, v: Array, a: Index, b: Index, rotation: bool) -> tuple[Array, Index]:
    """For each pair of samples ``a[i] < b[i]``: the largest error of the line (rotations: the
    slerp, radians) between them at the samples strictly between, and where it is (``a[i] + 1``
    when nothing is between)."""
    pair, inner = _inside(a, b)
    u = (t[inner] - t[a][pair]) / (t[b] - t[a])[pair]
    if rotation:
        off = 2 * np.arccos(np.minimum(_arc_closeness(t, v, a, b, pair, inner, u), 1.0))
    else:
        va = v[a][pair]
        off = np.max(np.abs(va + (v[b][pair] - va) * u[:, None] - v[inner]), axis=1)
    worst = np.zeros(len(a))
    np.maximum.at(worst, pair, off)
    where = a + 1
    hits = np.flatnonzero(off >= worst[pair])[::-1]
    where[pair[hits]] = inner[hits]  # the earliest worst sample wins
    return worst, where


def arcs_hold(t: Array, q: Array, a: Index, b: Index, near: float, at: Array | None = None) -> NDArray[np.bool_]:
    """For each pair of samples ``a[i] < b[i]``: whether the slerp between them passes within the
    bound of every sample between them (``near`` = cos of half the bound; ``q (N, 4)``), or only
    of those nearest the fractions ``at`` of the way."""
    if at is None:
        pair, inner = _inside(a, b)
    else:
        pair = np.repeat(np.arange(len(a)), len(at))
        inner = np.clip(
            a[pair] + np.rint((b - a)[pair] * np.tile(at, len(a))).astype(np.intp), a[pair] + 1, b[pair] - 1
        )
    u = (t[inner] - t[a][pair]) / (t[b] - t[a])[pair]
    worst = np.ones(len(a))
    np.minimum.at(worst, pair, _arc_closeness(t, q, a, b, pair, inner, u))
    return worst >= near  # type: ignore[no-any-return]


def _arc_closeness(t: Array, q: Array, a: Index, b: Index, pair: Index, inner: Index, u: Array) -> Array:
    """``|<slerp(q[a], q[b], u), q[inner]>|`` (the cosine of half the angle between them) for the
    samples ``inner`` of the pairs ``pair`` at fractions ``u`` of the way (the shorter arc)."""
    qa, qb = q[a], q[b]
    qb = qb * np.copysign(1.0, np.einsum("ij,ij->i", qa, qb))[:, None]
    omega = np.arccos(np.clip(np.einsum("ij,ij->i", qa, qb), -1.0, 1.0))
    w = omega[pair]
    sin_w = np.sin(w)
    small = sin_w < 1e-9
    safe = np.where(small, 1.0, sin_w)
    wa = np.where(small, 1.0 - u, np.sin((1.0 - u) * w) / safe)
    wb = np.where(small, u, np.sin(u * w) / safe)
    qi = q[inner]
    return np.abs(wa * np.einsum("ij,ij->i", qa[pair], qi) + wb * np.einsum("ij,ij->i", qb[pair], qi))  # type: ignore[no-any-return]


def _inside(a: Index, b: Index) -> tuple[Index, Index]:
    """For every sample strictly between ``a[i]`` and ``b[i]``: its pair ``i`` and its index."""
    gaps = b - a - 1
    pair = np.repeat(np.arange(len(a)), gaps)
    inner = np.arange(len(pair)) - np.repeat(np.cumsum(gaps) - gaps, gaps) + np.repeat(a + 1, gaps)
    return pair, inner


def _layer_ends(reach: Index) -> list[int]:
    """The breadth-first layers of the relaxation where node ``a`` reaches every node up to
    ``reach[a]``: layer ``k`` is the nodes ``ends[k - 1] + 1 .. ends[k]``."""
    n = len(reach)
    ends = [0]
    while ends[-1] < n - 1:
        start = ends[-2] + 1 if len(ends) > 1 else 0
        ends.append(int(reach[start : ends[-1] + 1].max()))
    return ends


def _layers(reach: Index) -> int:
    """The fewest nodes on a path through the relaxation: a lower bound on any real path."""
    return len(_layer_ends(reach))


def _fewest(reach: Index, holds: Holds) -> Index:
    """The fewest-node path from node 0 to ``n - 1`` whose every edge holds, given each node's
    farthest edge ``reach`` (steps 2 and 3 of the module docstring)."""
    n = len(reach)
    ends = _layer_ends(reach)
    path = [n - 1]  # first try: each step back to the node whose farthest edge is nearest
    for layer in range(len(ends) - 2, -1, -1):
        lo = ends[layer - 1] + 1 if layer else 0
        r = reach[lo : ends[layer] + 1]
        ok = np.flatnonzero(r >= path[-1])
        path.append(lo + int(ok[np.argmin(r[ok])]))
    first = np.array(path[::-1], dtype=np.intp)
    if holds(first[:-1], first[1:]).all():
        return first
    found = _walk_back(reach, ends, holds)
    return found if found is not None else _exact_search(reach, holds)


def _walk_back(reach: Index, ends: list[int], holds: Holds) -> Index | None:
    """A path through the relaxation's layers from the last node back to node 0 whose every edge
    holds, trying each layer's candidates in turn (depth first); ``None`` when there is none."""
    n = len(reach)
    failed: set[tuple[int, int]] = set()  # (layer, node): no real path from node 0 to it in that many edges

    def options(layer: int, target: int) -> list[int]:
        lo = ends[layer - 1] + 1 if layer else 0
        cands = lo + np.flatnonzero(reach[lo : ends[layer] + 1] >= target)
        cands = cands[np.argsort(reach[cands], kind="stable")]  # a tested farthest edge first
        known = (reach[cands] == target) | (cands + 1 == target)
        unknown = cands[~known]
        ok = np.zeros(len(cands), dtype=bool)
        ok[known] = True
        if len(unknown):
            ok[~known] = holds(unknown, np.full(len(unknown), target, dtype=np.intp))
        return [int(c) for c in cands[ok] if (layer, int(c)) not in failed]

    path = [n - 1]
    stack = [options(len(ends) - 2, n - 1)]
    while stack:
        layer = len(ends) - 1 - len(stack)
        if not stack[-1]:
            stack.pop()
            failed.add((layer + 1, path.pop()))
            if not path:
                return None
            continue
        node = stack[-1].pop(0)
        path.append(node)
        if layer == 0:
            return np.array(path[::-1], dtype=np.intp)
        stack.append(options(layer - 1, node))
    return None


def _exact_search(reach: Index, holds: Holds) -> Index:
    """Breadth-first search on the graph of every edge that holds up to each node's ``reach``."""
    n = len(reach)
    edges: list[list[int]] = [[] for _ in range(n)]
    for offset in range(1, int((reach - np.arange(n)).max()) + 1):
        a = np.flatnonzero(reach - np.arange(n) >= offset)
        if offset > 1:
            a = a[holds(a, a + offset)]
        for i in a.tolist():
            edges[i].append(i + offset)
    parent = np.full(n, -1, dtype=np.intp)
    parent[0] = 0
    frontier = [0]
    while parent[n - 1] < 0:
        nxt = []
        for i in frontier:
            for j in edges[i]:
                if parent[j] < 0:
                    parent[j] = i
                    nxt.append(j)
        frontier = nxt
    path = [n - 1]
    while path[-1] != 0:
        path.append(int(parent[path[-1]]))
    return np.array(path[::-1], dtype=np.intp)
