"""Rotation channels: unit-quaternion keys interpolated by the modes of SPEC §1.

The channel finds each sample's segment and fraction, applies the segment's easing (``ease``
re-times a segment: the mode is evaluated at ``e(u)``), and hands the work to the mode's
segment math in ``rotation_modes``. Extrapolation folds time (``cycle``, ``pingpong``) or
composes whole turns (``cycle-offset``: ``R(t) = (R_n R_0⁻¹)^k · R(t - kT)``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import rotations as rot
from .easing import css_cubic_bezier, ease, is_easing
from .rotation_modes import MODES, ROTATION_MODES, TWO_PI, Euler, Mode
from .timeline import ROTATION_EXTRAPOLATION, Segments, fold, pin_ends, segments

CHUNK = 32768

Array = NDArray[np.float64]


class RotationChannel:
    """Orientation keys at ``times (K,)`` as quaternions ``(K, 4)`` w,x,y,z (normalised here).

    ``interp`` is one of ``ROTATION_MODES`` for every key, or a list with one per key (a key's
    mode governs the segment that leaves it). ``ease`` is an easing name (or ``None``) for every
    segment or a list per key; ``options`` may give per-key ``bezier: [x1, y1, x2, y2]`` for a
    ``cubic-bezier`` ease. ``order`` is the Euler order used by the ``euler`` mode and
    ``euler_keys (K, 3)`` (radians, NaN rows where a key was not written as Euler angles in
    that order) keeps written angles. ``shortest`` makes neighbouring keys sign-continuous.

    >>> rc = RotationChannel([0, 1], [[1, 0, 0, 0], [0, 0, 0, 1]])
    >>> rc.sample(0.5).round(6)
    array([0.707107, 0.      , 0.      , 0.707107])
    """

    def __init__(
        self,
        times: ArrayLike,
        quats_wxyz: ArrayLike,
        interp: str | Sequence[str] = "slerp",
        extrapolate: str = "constant",
        shortest: bool = True,
        ease: str | Sequence[str | None] | None = None,
        order: str = "ZYX",
        euler_keys: ArrayLike | None = None,
        options: Sequence[Mapping[str, Any]] | None = None,
    ) -> None:
        t = np.asarray(times, dtype=np.float64)
        q = np.asarray(quats_wxyz, dtype=np.float64)
        if t.ndim != 1 or len(t) == 0 or q.shape != (len(t), 4):
            raise ValueError(f"expected times (K,) and quaternions (K, 4), got {t.shape} and {q.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
            raise ValueError("times and quaternions must be finite")
        if np.any(np.diff(t) <= 0):
            raise ValueError("key times must strictly increase")
        if extrapolate not in ROTATION_EXTRAPOLATION:
            raise ValueError(f"unknown rotation extrapolation {extrapolate!r}")
        rot.check_euler_order(order)
        q = rot.quat_normalize(q)
        if shortest:
            q = rot.quat_shortest_path(q)
        k = len(t)
        self.times, self.quats = t, q
        self.extrapolate, self.order = extrapolate, order
        self.modes = [interp] * k if isinstance(interp, str) else list(interp)
        eases = [ease] * k if ease is None or isinstance(ease, str) else list(ease)
        if len(self.modes) != k or len(eases) != k:
            raise ValueError("per-key interp and ease lists must have one entry per key")
        for m in self.modes:
            if m not in MODES:
                raise ValueError(f"unknown rotation interpolation mode {m!r}")
        for e in eases:
            if e is not None and not is_easing(e):
                raise ValueError(f"unknown easing {e!r}")
        self.eases = eases
        opts = list(options) if options else [{} for _ in range(k)]
        ek = None if euler_keys is None else np.asarray(euler_keys, dtype=np.float64)
        self.shortest, self.euler_keys, self.options = shortest, ek, opts
        self._impl: dict[str, Mode] = {}
        self._codes = np.zeros(max(k - 1, 0), dtype=np.intp)
        if k > 1:
            names = sorted(set(self.modes[:-1]))
            for name in names:
                self._impl[name] = MODES[name](t, q, order, ek)
            self._names = names
            self._codes = np.array([names.index(m) for m in self.modes[:-1]], dtype=np.intp)
        self._knots = t[:-1].copy()
        self._inv_length = 1.0 / np.diff(t) if k > 1 else np.ones(1)
        self._ease_names = sorted({e for e in eases[:-1] if e is not None})
        self._ease_codes = np.array([-1 if e is None else self._ease_names.index(e) for e in eases[:-1]], dtype=np.intp)
        self._css = np.array([tuple(opts[j].get("bezier", (0.25, 0.1, 0.25, 1.0))) for j in range(max(k - 1, 0))],
                             dtype=np.float64).reshape(-1, 4)  # fmt: skip

    def with_mode(self, interp: str) -> RotationChannel:
        """The same keys, easing and extrapolation, interpolated by another mode."""
        return RotationChannel(self.times, self.quats, interp, self.extrapolate, self.shortest, self.eases,
                               self.order, self.euler_keys, self.options)  # fmt: skip

    # -- evaluation -------------------------------------------------------------------------

    def sample(self, t: ArrayLike) -> Array:
        """Unit quaternions ``t.shape + (4,)`` (w, x, y, z) at times ``t``."""
        return self._sample(t, "value")

    def angular_velocity(self, t: ArrayLike) -> Array:
        """World-frame angular velocity ``t.shape + (3,)`` in radians per second, analytic."""
        return self._sample(t, "rate")

    @property
    def interpolates_angles(self) -> bool:
        """Whether every segment lerps Euler angles in ``order`` (the ``euler`` mode) and the
        extrapolation keeps them angles, so :meth:`euler_angles` can give them directly."""
        return all(m == "euler" for m in self.modes[:-1] or self.modes) and self.extrapolate != "cycle-offset"

    def euler_angles(self, t: ArrayLike) -> Array:
        """Euler angles ``t.shape + (3,)`` (radians, in ``order``) as the ``euler`` mode
        interpolates them: the written angles at the keys, continuous between. ``cycle``
        repeats them shifted by the whole turns between the end keys. Only for channels that
        :attr:`interpolates_angles` (``ValueError`` otherwise)."""
        if not self.interpolates_angles:
            raise ValueError("euler_angles needs a channel whose every segment is in the euler mode")
        return self._sample(t, "angles")

    def _sample(self, t: ArrayLike, what: str) -> Array:
        t = np.asarray(t, dtype=np.float64)
        flat = t.reshape(-1)
        width = 4 if what == "value" else 3
        if len(self.times) == 1:
            if what == "value":
                out = np.repeat(self.quats, len(flat), axis=0)
            elif what == "rate":
                out = np.zeros((len(flat), 3))
            else:
                out = np.repeat(self._key_angles()[:1], len(flat), axis=0)
            return out.reshape((*t.shape, width))
        if len(flat) <= CHUNK:
            out = self._evaluate(flat, what)
        else:
            # cache-sized blocks: the temporaries stay in cache
            out = np.empty((len(flat), width))
            for a in range(0, len(flat), CHUNK):
                out[a : a + CHUNK] = self._evaluate(flat[a : a + CHUNK], what)
        return out.reshape((*t.shape, width))

    def _key_angles(self) -> Array:
        """The keys' Euler angles ``(K, 3)`` as the euler mode uses them (radians)."""
        impl = self._impl.get("euler")
        if isinstance(impl, Euler):
            return impl.e
        return Euler(self.times, self.quats, self.order, self.euler_keys).e

    def _evaluate(self, t: Array, what: str) -> Array:
        t0, tn = float(self.times[0]), float(self.times[-1])
        if self.extrapolate == "constant":
            return self._inside(t, what, hold_ends=True)
        t_in, k, direction = fold(t, t0, tn, self.extrapolate)
        out = self._inside(t_in, what)
        if what == "rate":
            out *= direction[:, None]
        elif what == "angles" and self.extrapolate == "cycle":
            e = self._key_angles()
            out += k[:, None] * (TWO_PI * np.round((e[-1] - e[0]) / TWO_PI))
        if self.extrapolate == "cycle-offset" and np.any(k != 0):
            turn = rot.quat_multiply(self.quats[-1], rot.quat_conjugate(self.quats[0]))
            power = rot.quat_from_rotvec(k[:, None] * 2.0 * rot.quat_log(turn))
            out = rot.quat_rotate(power, out) if what == "rate" else rot.quat_multiply(power, out)
        return out

    def _inside(self, t: Array, what: str, hold_ends: bool = False) -> Array:
        """Quaternions, angular velocities or Euler angles inside ``[t_0, t_n]``; with
        ``hold_ends`` also outside, holding the end keys (angular velocity 0)."""
        times, q = self.times, self.quats
        rate = what == "rate"
        seg = segments(times, t)
        u = t - seg.take(self._knots)
        u *= seg.take(self._inv_length)
        du_dt: Array | float = seg.take(self._inv_length) if rate else 1.0
        if hold_ends and seg.counts is None:
            np.clip(u, 0.0, 1.0, out=u)
        if self._ease_names:
            np.clip(u, 0.0, 1.0, out=u)
            u, du = self._ease(seg.index, u)
            du_dt = du_dt * du
        if len(self._impl) == 1:
            impl = next(iter(self._impl.values()))
            out = _segment_math(impl, what, seg, u)
        else:
            out = np.empty((len(t), 4 if what == "value" else 3))
            codes = self._codes[seg.index]
            for code, name in enumerate(self._names):
                rows = np.nonzero(codes == code)[0]
                if len(rows):
                    out[rows] = _segment_math(self._impl[name], what, seg.subset(rows), u[rows])
        if rate:
            out *= np.asarray(du_dt)[:, None] if np.ndim(du_dt) else du_dt
        elif what == "value":
            # modes that normalise or go through rotation vectors or angles land on a key only
            # to rounding: at a key's own time the output is that key (with the mode's sign)
            at_key = np.nonzero(u == 0.0)[0]
            if len(at_key):
                key = seg.subset(at_key).take(q[:-1])
                sign = np.where(np.einsum("ij,ij->i", key, out[at_key]) < 0, -1.0, 1.0)
                out[at_key] = key * sign[:, None]
        if what == "angles":
            e = self._key_angles()
            return pin_ends(out, t, times, e[0], e[-1], seg, False, hold_ends)
        return pin_ends(out, t, times, q[0], q[-1], seg, rate, hold_ends)

    def _ease(self, i: NDArray[np.intp], u: Array) -> tuple[Array, Array]:
        codes = self._ease_codes[i]
        e = u.copy()
        de = np.ones_like(u)
        for code, name in enumerate(self._ease_names):
            sel = codes == code
            if not np.any(sel):
                continue
            if name == "cubic-bezier":
                c = self._css[i[sel]]
                e[sel], de[sel] = css_cubic_bezier(c[:, 0], c[:, 1], c[:, 2], c[:, 3], u[sel])
            else:
                e[sel], de[sel] = ease(name, u[sel])
        return e, de


__all__ = ["ROTATION_MODES", "RotationChannel"]


def _segment_math(impl: Mode, what: str, seg: Segments, u: Array) -> Array:
    if what == "rate":
        return impl.rate(seg, u)
    if what == "angles":
        assert isinstance(impl, Euler)
        return impl.angles(seg, u)
    return impl.value(seg, u)
