"""Robert Penner's easing functions (as published at easings.net) and CSS cubic-bezier timing.

Every easing maps ``u ∈ [0, 1]`` to progress ``e(u)`` with ``e(0) = 0`` and ``e(1) = 1``, and
has an analytic derivative ``e'(u)``. Each family is written once as its *in* form ``f``; the
*out* and *in-out* forms follow from it::

    out(u)    = 1 - f(1 - u)
    in-out(u) = f(2u) / 2            for u < 1/2
              = 1 - f(2 - 2u) / 2    otherwise

which reproduces easings.net exactly, given that its in-out forms of ``back`` and ``elastic``
use their own constants (overshoot × 1.525, period 0.45).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Fn = Callable[[Array], tuple[Array, Array]]

FAMILIES = ("sine", "quad", "cubic", "quart", "quint", "expo", "circ", "back", "elastic", "bounce")
FORMS = ("in", "out", "in-out")
EASING_NAMES = tuple(f"{fam}-{form}" for fam in FAMILIES for form in FORMS)

BACK_OVERSHOOT = 1.70158
LN2 = float(np.log(2.0))


def _sine(u: Array) -> tuple[Array, Array]:
    return 1.0 - np.cos(0.5 * np.pi * u), 0.5 * np.pi * np.sin(0.5 * np.pi * u)


def _power(n: int) -> Fn:
    def f(u: Array) -> tuple[Array, Array]:
        return u**n, n * u ** (n - 1)

    return f


def _expo(u: Array) -> tuple[Array, Array]:
    v = np.exp2(10.0 * u - 10.0)
    return np.where(u <= 0, 0.0, v), 10.0 * LN2 * v


def _circ(u: Array) -> tuple[Array, Array]:
    r = np.sqrt(np.clip(1.0 - u * u, 0.0, None))
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(r > 0, u / np.where(r > 0, r, 1.0), np.inf)
    return 1.0 - r, d


def _back(c: float) -> Fn:
    def f(u: Array) -> tuple[Array, Array]:
        return (c + 1) * u**3 - c * u**2, 3 * (c + 1) * u**2 - 2 * c * u

    return f


def _elastic(period: float) -> Fn:
    omega = 2 * np.pi / period

    def f(u: Array) -> tuple[Array, Array]:
        amp = np.exp2(10.0 * u - 10.0)
        arg = omega * (u - 1.0 - period / 4)
        v = -amp * np.sin(arg)
        d = -amp * (10.0 * LN2 * np.sin(arg) + omega * np.cos(arg))
        # easings.net pins both ends exactly
        v = np.where(u <= 0, 0.0, np.where(u >= 1, 1.0, v))
        return v, d

    return f


_BOUNCE_N, _BOUNCE_D = 7.5625, 2.75


def _bounce_out(u: Array) -> tuple[Array, Array]:
    n, d = _BOUNCE_N, _BOUNCE_D
    centre = np.select([u < 1 / d, u < 2 / d, u < 2.5 / d], [0.0, 1.5 / d, 2.25 / d], 2.625 / d)
    base = np.select([u < 1 / d, u < 2 / d, u < 2.5 / d], [0.0, 0.75, 0.9375], 0.984375)
    x = u - centre
    return n * x * x + base, 2 * n * x


def _bounce_in(u: Array) -> tuple[Array, Array]:
    v, d = _bounce_out(1.0 - u)
    return 1.0 - v, d


_IN: dict[str, Fn] = {
    "sine": _sine,
    "quad": _power(2),
    "cubic": _power(3),
    "quart": _power(4),
    "quint": _power(5),
    "expo": _expo,
    "circ": _circ,
    "back": _back(BACK_OVERSHOOT),
    "elastic": _elastic(0.3),
    "bounce": _bounce_in,
}
# in-out forms whose constants differ from the in form's
_IN_FOR_IN_OUT: dict[str, Fn] = {**_IN, "back": _back(BACK_OVERSHOOT * 1.525), "elastic": _elastic(0.45)}


def ease(name: str, u: Array) -> tuple[Array, Array]:
    """Progress ``e(u)`` and its derivative ``de/du`` for easing ``name`` at ``u`` (any shape).

    ``e(0) = 0`` and ``e(1) = 1`` exactly (the published formulas leave a rounding error there,
    ``back-out`` gives 1.1e-16 at 0), so an eased segment starts and ends on its keys exactly."""
    family, _, form = name.partition("-")
    if family not in _IN or form not in FORMS:
        from ..errors import unknown

        names = [f + "-" + o for f in _IN for o in FORMS]
        raise ValueError(f"unknown easing {name!r}{unknown(name, names, 'easings')}")
    u = np.asarray(u, dtype=np.float64)
    if form == "in":
        v, d = _IN[family](u)
    elif form == "out":
        v, d = _IN[family](1.0 - u)
        v = 1.0 - v
    else:
        f = _IN_FOR_IN_OUT[family]
        first = u < 0.5
        v1, d1 = f(np.where(first, 2.0 * u, 0.0))
        v2, d2 = f(np.where(first, 0.0, 2.0 - 2.0 * u))
        v, d = np.where(first, 0.5 * v1, 1.0 - 0.5 * v2), np.where(first, d1, d2)
    return pin_unit_ends(v, u), d


def pin_unit_ends(v: Array, u: Array) -> Array:
    """``v`` with exactly 0 where ``u == 0`` and 1 where ``u == 1``."""
    return np.where(u == 0.0, 0.0, np.where(u == 1.0, 1.0, v))


def unit_cubic_bezier(p1: float | Array, p2: float | Array, s: Array) -> tuple[Array, Array]:
    """Cubic Bézier with ends 0 and 1 and inner ordinates p1, p2: value and d/ds."""
    r = 1.0 - s
    v = 3 * r * r * s * p1 + 3 * r * s * s * p2 + s**3
    d = 3 * r * r * p1 + 6 * r * s * (p2 - p1) + 3 * s * s * (1 - p2)
    return v, d


def solve_monotone_cubic(x_of: Callable[[Array], tuple[Array, Array]], target: Array, iters: int = 60) -> Array:
    """Solve ``x(s) = target`` for ``s ∈ [0, 1]`` where ``x`` is non-decreasing, ``x(0) <= target <= x(1)``.

    Vectorised safeguarded Newton: each step is Newton's where it stays inside the current
    bracket and bisection otherwise, so convergence is guaranteed; iteration stops once every
    update is below 1e-13.
    """
    lo = np.zeros_like(target)
    hi = np.ones_like(target)
    s = target.copy()
    np.clip(s, 0.0, 1.0, out=s)
    for _ in range(iters):
        x, dx = x_of(s)
        f = x - target
        below = f < 0
        lo = np.where(below, s, lo)
        hi = np.where(below, hi, s)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = s - f / dx
        ok = (newton >= lo) & (newton <= hi) & np.isfinite(newton)
        s_new = np.where(ok, newton, 0.5 * (lo + hi))
        s_new = np.where(f == 0, s, s_new)
        done = np.max(np.abs(s_new - s), initial=0.0) < 1e-13
        s = s_new
        if done:
            break
    return s


NEWTON_STEPS = 8
TOLERANCE = 1e-13


def solve_unit_bezier(x1: float | Array, x2: float | Array, u: Array) -> Array:
    """``s`` with ``x(s) = u`` for the unit Bézier ``x(s) = 3(1-s)²s·x1 + 3(1-s)s²·x2 + s³``,
    ``x1, x2 ∈ [0, 1]`` (so ``x`` is monotone); to ``1e-13`` in ``s``.

    Plain Newton in the power basis ``x(s) = ((a3 s + a2) s + a1) s`` from ``s = u``, kept in
    ``[0, 1]``: a few cheap steps for nearly every sample. The few that have not converged by
    then (a flat spot where x'(s) = 0) finish with the bracketing solver.
    """
    a1 = 3.0 * np.asarray(x1, dtype=np.float64)
    a2 = 3.0 * np.asarray(x2, dtype=np.float64) - 2.0 * a1
    a3 = 1.0 + a1 - 3.0 * np.asarray(x2, dtype=np.float64)
    b2, b3 = 2.0 * a2, 3.0 * a3
    s = np.clip(u, 0.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(NEWTON_STEPS):
            x = ((a3 * s + a2) * s + a1) * s
            x -= u
            dx = (b3 * s + b2) * s + a1
            x /= dx
            s -= x
            np.clip(s, 0.0, 1.0, out=s)
            if np.max(np.abs(x)) < TOLERANCE:  # a NaN step never passes
                return s
        x = ((a3 * s + a2) * s + a1) * s - u
        dx = (b3 * s + b2) * s + a1
        step = x / dx
    bad = ~(np.abs(step) < TOLERANCE)
    if np.any(bad):
        rows = np.nonzero(bad)[0]
        c1 = np.broadcast_to(x1, u.shape)[rows]
        c2 = np.broadcast_to(x2, u.shape)[rows]
        s[rows] = solve_monotone_cubic(lambda v: unit_cubic_bezier(c1, c2, v), u[rows])
    return s


def css_cubic_bezier(
    x1: float | Array, y1: float | Array, x2: float | Array, y2: float | Array, u: Array
) -> tuple[Array, Array]:
    """CSS ``cubic-bezier(x1, y1, x2, y2)`` timing: progress and d(progress)/du at ``u ∈ [0, 1]``.

    ``x1`` and ``x2`` must lie in ``[0, 1]`` (as CSS requires) so that x(s) is monotone. The
    parameters may be arrays broadcasting with ``u`` (one curve per sample).
    """
    u = np.asarray(u, dtype=np.float64)
    s = solve_unit_bezier(x1, x2, u)
    y, dy = unit_cubic_bezier(y1, y2, s)
    y = pin_unit_ends(y, u)
    _, dx = unit_cubic_bezier(x1, x2, s)
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(dx > 0, dy / np.where(dx > 0, dx, 1.0), np.where(dy == 0, 0.0, np.inf * np.sign(dy)))
    return y, slope


def is_easing(name: str) -> bool:
    """Whether ``name`` is a Penner easing or ``cubic-bezier``."""
    return name in EASING_NAMES or name == "cubic-bezier"
