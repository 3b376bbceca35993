"""Rotation columns that are continuous along the sampled times (SPEC §2).

Quaternions are made sign-continuous. Euler and roll-pitch-yaw triples take, at each sample,
the equivalent triple nearest the previous sample's output (Blender's and Maya's Euler filter):
shifts of each angle by 2π and the twin triple ``(a+π, π-b, c+π)`` of Tait–Bryan orders or
``(a+π, -b, c+π)`` of proper Euler orders. Rotation vectors follow Grassia's rule: the first
sample principal, each next the equivalent vector ``v + 2πk v̂`` nearest the previous one.
Axis-angle columns are that rotation vector's direction and length. All work is on whole arrays;
the caller carries the last output from one block of samples to the next.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot

Array = NDArray[np.float64]
TWO_PI = 2.0 * np.pi


def wrap(x: Array) -> Array:
    """Angles (radians) shifted by multiples of 2π into ``[-π, π]``."""
    return x - TWO_PI * np.round(x / TWO_PI)


def euler_twin(angles: Array, proper: bool) -> Array:
    """The other principal triple ``(..., 3)`` of the same rotation (radians)."""
    twin = angles.copy()
    twin[..., 0] += np.pi
    twin[..., 1] = -angles[..., 1] if proper else np.pi - angles[..., 1]
    twin[..., 2] += np.pi
    return twin


def continuous_triples(principal: Array, proper: bool, previous: Array | None = None) -> Array:
    """Euler triples ``(M, 3)`` (radians), each the equivalent nearest the previous output.

    ``principal`` are the triples as ``euler_from_quat`` gives them. Without ``previous`` the
    first row stays principal. The choice between a triple and its twin depends only on the
    previous choice (2π shifts do not change which is nearer), so it is a two-state machine
    evaluated for all rows at once; the 2π shifts are then a running sum.
    """
    m = len(principal)
    if m == 0:
        return principal.copy()
    cand = np.stack((principal, euler_twin(principal, proper)))  # (2, M, 3)
    state = np.zeros(m, dtype=np.intp)
    if previous is not None:
        d = np.sum(wrap(cand[:, 0] - previous) ** 2, axis=-1)
        state[0] = 1 if d[1] < d[0] else 0
    if m > 1:
        # d[s_prev, s] between consecutive rows, wrapped per angle
        d = np.sum(wrap(cand[None, :, 1:] - cand[:, None, :-1]) ** 2, axis=-1)  # (2, 2, M-1)
        from0 = (d[0, 1] < d[0, 0]).astype(np.intp)  # next state after state 0
        from1 = (d[1, 1] <= d[1, 0]).astype(np.intp)  # after state 1 (ties keep the state)
        const = from0 == from1
        swap = (from0 == 1) & (from1 == 0)
        idx = np.arange(1, m)
        last_reset = np.maximum.accumulate(np.where(const, idx, 0))  # 0: no reset yet
        reset_value = np.concatenate(([state[0]], from0))  # value set at each reset index
        swaps = np.concatenate(([0], np.cumsum(swap)))
        flips = (swaps[idx] - swaps[last_reset]) & 1
        state[1:] = reset_value[last_reset] ^ flips
    chosen = cand[state, np.arange(m)]
    base = previous if previous is not None else chosen[0]
    steps = np.round((np.concatenate((base[None], chosen[:-1])) - chosen) / TWO_PI)
    return chosen + TWO_PI * np.cumsum(steps, axis=0)


def continuous_rotvecs(q: Array, previous: Array | None = None, max_restarts: int = 32) -> Array:
    """Rotation vectors ``(M, 3)`` (radians) of quaternions ``(M, 4)`` by Grassia's rule.

    Each row is ``axis·(θ + 2πk)`` with its principal axis and angle; the rule picks the ``k``
    whose vector is nearest the previous output. A first guess for all rows makes the axes
    sign-continuous and unwraps the signed angle; the rule is then checked for every row at
    once and the guess redone from the first row where it picks another ``k``. Smooth motion
    needs no redo; past ``max_restarts`` the rest is finished row by row.
    """
    v = rot.rotvec_from_quat(q)
    m = len(v)
    if m == 0:
        return v
    theta = np.linalg.norm(v, axis=1)
    axis = _axes(v, theta, previous)
    out = np.empty((m, 3))
    start, prev = 0, previous
    if prev is None:
        out[0], prev, start = v[0], v[0], 1
    for _ in range(max_restarts):
        if start >= m:
            return out
        a, th = axis[start:], theta[start:]
        k = _guess_turns(a, th, prev)
        rows = a * (th + TWO_PI * k)[:, None]
        before = np.concatenate((prev[None], rows[:-1]))
        rule = _rule_turns(a, th, before)
        bad = np.nonzero(rule != k)[0]
        if len(bad) == 0:
            out[start:] = rows
            return out
        j = int(bad[0])
        out[start : start + j] = rows[:j]
        prev = a[j] * (th[j] + TWO_PI * rule[j])
        out[start + j] = prev
        start += j + 1
    for j in range(start, m):  # pathological input: one row at a time
        k1 = _rule_turns(axis[j : j + 1], theta[j : j + 1], out[j - 1 : j] if j else prev[None])
        out[j] = axis[j] * (theta[j] + TWO_PI * k1[0])
    return out


def _axes(v: Array, theta: Array, previous: Array | None) -> Array:
    """Unit axes of ``v``; a zero vector takes the axis of the last non-zero one before it
    (or of ``previous``, or ``x``), so that its equivalents ``2πk·axis`` continue that line."""
    zero = theta == 0
    axis = v / np.where(zero, 1.0, theta)[:, None]
    if np.any(zero):
        n = float(np.linalg.norm(previous)) if previous is not None else 0.0
        fill = previous / n if n > 0 else np.array([1.0, 0.0, 0.0])  # type: ignore[operator]
        idx = np.maximum.accumulate(np.where(~zero, np.arange(len(v)), -1))
        axis = np.where((idx < 0)[:, None], fill, axis[np.maximum(idx, 0)])
    return axis


def _guess_turns(axis: Array, theta: Array, prev: Array) -> Array:
    """Whole turns ``k`` per row: axes made sign-continuous from ``prev``'s direction, and the
    signed angle along them unwrapped from ``|prev|``."""
    dots = np.einsum("ij,ij->i", axis, np.concatenate((prev[None], axis[:-1])))
    sign = np.cumprod(np.where(dots < 0, -1.0, 1.0))
    signed = sign * theta
    steps = np.round((np.concatenate(([float(np.linalg.norm(prev))], signed[:-1])) - signed) / TWO_PI)
    psi = sign * (signed + TWO_PI * np.cumsum(steps))  # the angle along each row's own axis
    return np.round((psi - theta) / TWO_PI)


def _rule_turns(axis: Array, theta: Array, before: Array) -> Array:
    """The ``k`` Grassia's rule picks for each row given the previous output ``before``."""
    return np.round((np.einsum("ij,ij->i", axis, before) - theta) / TWO_PI)


def axis_angle_columns(rotvec: Array, previous_axis: Array | None) -> Array:
    """``(M, 4)``: the rotation vector's direction and length; a zero vector keeps the previous
    direction (``(1, 0, 0)`` at the start)."""
    length = np.linalg.norm(rotvec, axis=1)
    return np.concatenate((_axes(rotvec, length, previous_axis), length[:, None]), axis=1)
