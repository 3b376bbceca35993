"""Rotation channels: unit-quaternion keys interpolated by the modes of SPEC §1.

:class:`KeyframeCurve` finds each sample's segment and fraction and applies the segment's easing
(``ease`` re-times a segment: the mode is evaluated at ``e(u)``); the mode's segment math is in
``rotation_modes``. Extrapolation folds time (``cycle``, ``pingpong``) or composes whole turns
(``cycle-offset``: ``R(t) = (R_n R_0⁻¹)^k · R(t - kT)``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import rotations as rot
from .keyframe_curve import KeyframeCurve, checked_modes, codes_of, distinct, own_options, uniform_list
from .rotation_modes import ROTATION_MODE_TABLE, ROTATION_MODES, TWO_PI, Euler, Mode, catmull_rom_tangents
from .timeline import ROTATION_EXTRAPOLATION, Segments, pin_ends, segments

Array = NDArray[np.float64]
VALUE, RATE, ANGLES = 0, 1, 2  # what is sampled: quaternions, angular velocity, Euler angles


class RotationChannel(KeyframeCurve):
    """Orientation keys at ``times (K,)`` as quaternions ``(K, 4)`` w,x,y,z (normalised here).

    ``interp`` is one of ``ROTATION_MODES`` for every key, or a list with one per key (a key's
    mode governs the segment that leaves it). ``ease`` is an easing name (or ``None``) for every
    segment or a list per key; ``options`` may give per-key ``bezier: [x1, y1, x2, y2]`` for a
    ``cubic-bezier`` ease. ``order`` is the Euler order used by the ``euler`` mode and
    ``euler_keys (K, 3)`` (radians, NaN rows where a key was not written as Euler angles in
    that order) keeps written angles, or ``euler_degrees`` the same in degrees (converted when
    used). ``shortest`` makes neighbouring keys sign-continuous. ``unit`` says the quaternions
    are already of unit length (made so by a conversion), so they are not normalised again.
    ``sample(t)`` gives quaternions ``t.shape + (4,)``; ``sample(t, order=1)`` world-frame
    angular velocity ``t.shape + (3,)`` in radians per second.

    >>> rc = RotationChannel([0, 1], [[1, 0, 0, 0], [0, 0, 0, 1]])
    >>> rc.sample(0.5).round(6)
    array([0.707107, 0.      , 0.      , 0.707107])
    """

    EXTRAPOLATION = ROTATION_EXTRAPOLATION
    width0, width1 = 4, 3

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
        euler_degrees: ArrayLike | None = None,
        unit: bool = False,
    ) -> None:
        super().__init__(times, extrapolate)
        t = self.times
        q = np.asarray(quats_wxyz, dtype=np.float64)
        if q.shape != (len(t), 4):
            raise ValueError(f"expected times (K,) and quaternions (K, 4), got {t.shape} and {q.shape}")
        if not np.all(np.isfinite(q)):
            raise ValueError("quaternions must be finite")
        rot.check_euler_order(order)
        if not unit:
            q = rot.quat_normalize(q)
        written = q
        if shortest:
            q = rot.quat_shortest_path(q)
            if np.array_equal(q, written):
                q = written  # no key flipped: one array serves both (a long take's memory halved)
        k = len(t)
        self.quats, self.order = q, order
        self.written = written  # the keys with their written signs (unit length)
        self.modes = checked_modes(interp, k, ROTATION_MODE_TABLE, "rotation interpolation")
        eases = uniform_list(ease, k) if ease is None or isinstance(ease, str) else tuple(ease)
        if len(eases) != k:
            raise ValueError("per-key ease lists must have one entry per key")
        self.eases = eases
        opts = own_options(options, k)
        ek = None if euler_keys is None else np.asarray(euler_keys, dtype=np.float64)
        self._euler_keys = ek
        self._euler_degrees = None if euler_degrees is None else np.asarray(euler_degrees, dtype=np.float64)
        self.shortest, self.options = shortest, opts
        self._set_eases(eases, opts)
        self._math: dict[str, Mode] = {}  # each mode's per-key work, done once when first sampled
        self._codes: NDArray[np.intp] = np.zeros(0, dtype=np.intp)
        self._names: list[str] = []
        if k > 1:
            self._names = sorted(distinct(self.modes[:-1]))
            self._codes = codes_of(self.modes[:-1], self._names)
        self._on_arc = all(ROTATION_MODE_TABLE[n].on_arc for n in self._names)

    @property
    def euler_keys(self) -> Array | None:
        """The written Euler keys ``(K, 3)`` in radians (NaN rows where a key was not written in
        ``order``), or ``None``; kept in degrees when given so (``euler_degrees``) and converted
        when asked for, so a long take holds its angles once."""
        if self._euler_keys is None and self._euler_degrees is not None:
            return np.deg2rad(self._euler_degrees)
        return self._euler_keys

    def _mode(self, name: str) -> Mode:
        """The segment math of mode ``name`` for these keys (built on first use)."""
        if name not in self._math:
            math = ROTATION_MODE_TABLE[name].math
            t, ek = self.times, self.euler_keys
            if math.uses_written_keys:
                tangents = _tangents(t, self.written, self.options)
                self._math[name] = math(t, self.written, self.order, ek, tangents=tangents)  # type: ignore[call-arg]
            else:
                self._math[name] = math(t, self.quats, self.order, ek)
        return self._math[name]

    def with_mode(self, interp: str) -> RotationChannel:
        """The same keys, easing and extrapolation, interpolated by another mode."""
        return RotationChannel(self.times, self.quats, interp, self.extrapolate, self.shortest, self.eases,
                               self.order, self._euler_keys, self.options, self._euler_degrees,
                               unit=True)  # fmt: skip

    # -- evaluation -------------------------------------------------------------------------

    def angular_velocity(self, t: ArrayLike) -> Array:
        """World-frame angular velocity ``t.shape + (3,)`` in radians per second, analytic
        (the same as ``sample(t, order=1)``)."""
        return self.sample(t, RATE)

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
        return self.sample(t, ANGLES)

    def _width(self, order: int) -> int:
        return 4 if order == VALUE else 3

    def _constant(self, n: int, order: int) -> Array:
        if order == VALUE:
            return np.repeat(self.quats, n, axis=0)
        if order == RATE:
            return np.zeros((n, 3))
        return np.repeat(self._key_angles()[:1], n, axis=0)

    def _key_angles(self) -> Array:
        """The keys' Euler angles ``(K, 3)`` as the euler mode uses them (radians)."""
        math = self._mode("euler") if "euler" in self._names else None
        if isinstance(math, Euler):
            return math.e
        return Euler(self.times, self.quats, self.order, self.euler_keys).e

    def _beyond(self, t: Array, out: Array, k: Array, order: int) -> Array:
        if order == ANGLES and self.extrapolate == "cycle":
            e = self._key_angles()
            out += k[:, None] * (TWO_PI * np.round((e[-1] - e[0]) / TWO_PI))
        if self.extrapolate == "cycle-offset" and np.any(k != 0):
            turn = rot.quat_multiply(self.quats[-1], rot.quat_conjugate(self.quats[0]))
            power = rot.quat_from_rotvec(k[:, None] * 2.0 * rot.half_rotvec_from_quat(turn))
            out = rot.quat_rotate(power, out) if order == RATE else rot.quat_multiply(power, out)
        return out

    def _inside(self, t: Array, order: int, hold_ends: bool) -> Array:
        times, q = self.times, self.quats
        if order == VALUE and self._on_arc and not self._ease_names and len(t):
            # a run of the keys' own times (a take sampled at its frames, block by block) is a
            # run of the keys: no search per sample
            first = int(np.searchsorted(times, t[0]))
            run = times[first : first + len(t)]
            if len(run) == len(t) and np.array_equal(run, t):
                return q[first : first + len(t)].copy()
        seg = segments(times, t)
        u = t - seg.take(self._knots)
        u *= seg.take(self._inv_length)
        du_dt: Array | float = seg.take(self._inv_length) if order == RATE else 1.0
        if hold_ends and seg.counts is None:
            np.clip(u, 0.0, 1.0, out=u)
        if self._ease_names:
            np.clip(u, 0.0, 1.0, out=u)
            u, du = self._eased(seg.index, u)
            du_dt = du_dt * du
        if order == VALUE and self._on_arc and not self._ease_names:
            # samples exactly at keys (a take sampled at its own frames) are the keys: no segment math
            last = u == 1.0
            if np.all((u == 0.0) | last):
                out = np.where(last[:, None], seg.take(q[1:]), seg.take(q[:-1]))
                return pin_ends(out, t, times, q[0], q[-1], seg, False, hold_ends)
        if len(self._names) == 1:
            out = _segment_math(self._mode(self._names[0]), order, seg, u)
        else:
            out = np.empty((len(t), self._width(order)))
            codes = self._codes[seg.index]
            for code, name in enumerate(self._names):
                rows = np.nonzero(codes == code)[0]
                if len(rows):
                    out[rows] = _segment_math(self._mode(name), order, seg.subset(rows), u[rows])
        if order == RATE:
            out *= np.asarray(du_dt)[:, None] if np.ndim(du_dt) else du_dt
        elif order == VALUE:
            # modes that normalise or go through rotation vectors or angles land on a key only
            # to rounding: at a key's own time the output is that key (with the mode's sign)
            at_key = np.nonzero(u == 0.0)[0]
            if len(at_key):
                key = seg.subset(at_key).take(q[:-1])
                sign = np.where(np.einsum("ij,ij->i", key, out[at_key]) < 0, -1.0, 1.0)
                out[at_key] = key * sign[:, None]
        if order == ANGLES:
            e = self._key_angles()
            return pin_ends(out, t, times, e[0], e[-1], seg, False, hold_ends)
        return pin_ends(out, t, times, q[0], q[-1], seg, order == RATE, hold_ends)


def _tangents(t: Array, q: Array, options: Sequence[Mapping[str, Any]]) -> tuple[Array, Array]:
    """Per-key in and out tangents ``(K, 4)`` (w, x, y, z per second) from the keys' ``in`` and
    ``out`` options; a key without one gets the central difference of its neighbours."""
    default = catmull_rom_tangents(t, q)
    tin, tout = default.copy(), default.copy()
    for k, o in enumerate(options):
        if "in" in o:
            tin[k] = o["in"]
        if "out" in o:
            tout[k] = o["out"]
    return tin, tout


def _segment_math(math: Mode, order: int, seg: Segments, u: Array) -> Array:
    if order == RATE:
        return math.rate(seg, u)
    if order == ANGLES:
        assert isinstance(math, Euler)
        return math.angles(seg, u)
    return math.value(seg, u)


__all__ = ["ROTATION_MODES", "RotationChannel"]
