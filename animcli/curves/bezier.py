"""Bézier segments with time handles (Blender's F-curve keys).

Segment ``i`` runs through the control points, in (local seconds, value):
``P0 = (0, p_i)``, ``P1 = (a, p_i + dv_out)``, ``P2 = (L - b, p_{i+1} + dv_in)``,
``P3 = (L, p_{i+1})`` with ``L = t_{i+1} - t_i``, ``a = dt_out >= 0`` and ``b = -dt_in >= 0``.
Where the handles overlap in time (``a + b > L``) both are scaled by ``L / (a + b)``, so x(s)
is monotone and ``x(s) = t`` has exactly one root, found for all samples at once.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .easing import solve_unit_bezier, unit_cubic_bezier
from .timeline import Segments

Array = NDArray[np.float64]


@dataclass
class BezierSegments:
    """Per-segment control points: ``x1, x2 (S,)`` as fractions of the segment length and
    values ``y0, y1, y2, y3 (S, D)``."""

    times: Array
    x1: Array
    x2: Array
    y: Array  # (S, 4, D)

    def __post_init__(self) -> None:
        self.lengths = np.diff(self.times)

    def evaluate(self, t: Array, seg: Segments, order: int) -> Array:
        """Values ``(M, D)`` (``order`` 1: d/dt, 2: d²/dt²) at times ``t (M,)`` inside their
        segments; the derivatives from the parametric ones, ``y'/X'`` and ``(y''X' - y'X'')/X'³``
        with ``X = L·x``."""
        length = seg.take(self.lengths)
        u = t - seg.take(self.times[:-1])
        u /= length
        np.clip(u, 0.0, 1.0, out=u)
        x1, x2 = seg.take(self.x1), seg.take(self.x2)
        s = solve_unit_bezier(x1, x2, u)
        y = seg.take(self.y)
        r = (1.0 - s)[:, None]
        sc = s[:, None]
        if not order:
            return r**3 * y[:, 0] + 3 * r * r * sc * y[:, 1] + 3 * r * sc * sc * y[:, 2] + sc**3 * y[:, 3]
        dy = 3 * r * r * (y[:, 1] - y[:, 0]) + 6 * r * sc * (y[:, 2] - y[:, 1]) + 3 * sc * sc * (y[:, 3] - y[:, 2])
        _, dx = unit_cubic_bezier(x1, x2, s)
        dx = (dx * length)[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            if order == 1:
                return np.where(dx > 0, dy / np.where(dx > 0, dx, 1.0), np.where(dy == 0, 0.0, np.inf * np.sign(dy)))
            ddy = 6 * r * (y[:, 2] - 2 * y[:, 1] + y[:, 0]) + 6 * sc * (y[:, 3] - 2 * y[:, 2] + y[:, 1])
            ddx = (6 * (1.0 - s) * (x2 - 2 * x1) + 6 * s * (1.0 - 2 * x2 + x1)) * length
            safe = np.where(dx > 0, dx, 1.0)
            return np.where(dx > 0, (ddy * safe - dy * ddx[:, None]) / safe**3, np.inf)


def bezier_handles(
    times: Array,
    values: Array,
    default_slopes: Array,
    options: Sequence[Mapping[str, Any]],
    is_bezier: Sequence[bool],
) -> BezierSegments:
    """Control points of every segment from the keys' ``in``/``out`` handles ``[dt, dv]``.

    A missing handle lies one third of its segment along ``default_slopes`` (catmull-rom), so
    a key with no handles behaves as catmull-rom. Segments not marked ``is_bezier`` get
    placeholder control points that are never evaluated.
    """
    nseg = len(times) - 1
    dim = values.shape[1]
    h = np.diff(times)
    x1 = np.full(nseg, 1 / 3)
    x2 = np.full(nseg, 2 / 3)
    y = np.zeros((nseg, 4, dim))
    for i in range(nseg):
        if not is_bezier[i]:
            continue
        length = h[i]
        out = options[i].get("out")
        inn = options[i + 1].get("in")
        a, dv_out = (
            (float(out[0]), np.asarray(out[1], float))
            if out is not None
            else (length / 3, default_slopes[i] * length / 3)
        )
        b, dv_in = (-float(inn[0]), np.asarray(inn[1], float)) if inn is not None else (
            length / 3, -default_slopes[i + 1] * length / 3)  # fmt: skip
        if a + b > length:
            scale = length / (a + b)
            a, b, dv_out, dv_in = a * scale, b * scale, dv_out * scale, dv_in * scale
        x1[i] = a / length
        x2[i] = (length - b) / length
        y[i, 0] = values[i]
        y[i, 1] = values[i] + dv_out
        y[i, 2] = values[i + 1] + dv_in
        y[i, 3] = values[i + 1]
    return BezierSegments(times, x1, x2, y)
