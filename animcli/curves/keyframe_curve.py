"""The base of every channel: keys in time, and everything about sampling them that does not
depend on the interpolation mode.

:class:`KeyframeCurve` validates the key times and the per-key modes (against a mode table),
cuts long sample arrays into cache-sized blocks, folds times by the extrapolation mode, applies
per-segment easing, and pins the end values. A subclass writes only :meth:`_inside`: the values
(``order=0``) or derivatives (``order=1``) of its segments at times inside the keys (three.js's
``Interpolant`` template method, on whole arrays).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .easing import css_cubic_bezier, ease, is_easing
from .timeline import fold

Array = NDArray[np.float64]
NO_OPTIONS: Mapping[str, Any] = MappingProxyType({})  # the options of a key that has none, shared
CSS_DEFAULT = (0.25, 0.1, 0.25, 1.0)  # CSS's `ease`, the cubic-bezier a key gets without `bezier:`


_last_checked: list[Any] = [None]  # a weak reference to the last read-only times array checked


def checked_times(times: ArrayLike) -> Array:
    """Key times ``(K,)``: at least one, finite, strictly increasing (``ValueError`` else). A
    read-only array is checked once however many curves share it (a take's joints do)."""
    last = _last_checked[0]
    if last is not None and last() is times:
        return times  # type: ignore[return-value]
    t = np.asarray(times, dtype=np.float64)
    if t.ndim != 1 or len(t) == 0:
        raise ValueError("times must be a non-empty 1-D array")
    if not np.all(np.isfinite(t)):
        raise ValueError("key times must be finite")
    if np.any(np.diff(t) <= 0):
        raise ValueError("key times must strictly increase")
    if t is times and not t.flags.writeable:
        import weakref

        _last_checked[0] = weakref.ref(t)
    return t


def distinct(values: Sequence[Any]) -> list[Any]:
    """The distinct entries of ``values`` in first-seen order; a list of one value repeated (a
    long imported channel) costs one C-level count, not a Python loop."""
    if not values:
        return []
    if values.count(values[0]) == len(values):
        return [values[0]]
    return list(dict.fromkeys(values))


def codes_of(values: Sequence[Any], names: Sequence[Any]) -> NDArray[np.intp]:
    """``(len(values),)``: each entry's index in ``names`` (a read-only broadcast, no memory per
    entry, when there is one name)."""
    if len(names) == 1:
        return uniform_codes(0, len(values))
    index = {name: i for i, name in enumerate(names)}
    return np.fromiter(map(index.__getitem__, values), dtype=np.intp, count=len(values))


_codes: dict[tuple[int, int], NDArray[np.intp]] = {}  # read-only runs of one code, shared


def uniform_codes(code: int, n: int) -> NDArray[np.intp]:
    """``(n,)`` entries of ``code``, read-only and shared by every curve that asks for the same
    (``np.broadcast_to`` cost ~15 µs a call, three calls a curve: 0.9 s for a file of 20,000 joints)."""
    found = _codes.get((code, n))
    if found is None:
        if len(_codes) > 32:
            _codes.clear()
        found = np.full(n, code, dtype=np.intp)
        found.flags.writeable = False
        _codes[(code, n)] = found
    return found


_uniform: dict[tuple[int, int], tuple[Any, ...]] = {}  # the per-key tuples of one repeated value, shared


def uniform_list(value: Any, k: int) -> tuple[Any, ...]:
    """``(value,) * k``, one tuple for every curve of ``k`` keys with that value (a long take's
    channels share their per-key modes, eases and options). A tuple, so no curve's per-key data
    can be changed through another's."""
    key = (k, id(value))  # the tuple holds the value, so its id is not reused while cached
    found = _uniform.get(key)
    if found is None:
        if len(_uniform) > 32:
            _uniform.clear()
        found = _uniform[key] = (value,) * k
    return found


def own_options(options: Sequence[Mapping[str, Any]] | None, k: int) -> tuple[Mapping[str, Any], ...]:
    """The curve's own read-only copy of per-key options (a tuple of read-only mappings): one copy
    per distinct mapping, so keys that share options (a long imported channel) share one object."""
    if not options:
        return uniform_list(NO_OPTIONS, k)
    first = options[0]
    if len(set(map(id, options))) == 1:  # one mapping object for every key (options may hold arrays)
        return uniform_list(MappingProxyType(dict(first)) if first else NO_OPTIONS, len(options))
    copies: dict[int, Mapping[str, Any]] = {}
    return tuple(copies.get(id(o)) or copies.setdefault(id(o), MappingProxyType(dict(o))) for o in options)


def checked_modes(interp: str | Sequence[str], k: int, table: Mapping[str, Any], what: str) -> tuple[str, ...]:
    """One mode name per key, each a key of ``table`` (``ValueError`` else)."""
    modes = uniform_list(interp, k) if isinstance(interp, str) else tuple(interp)
    if len(modes) != k:
        raise ValueError(f"expected {k} per-key modes, got {len(modes)}")
    for m in distinct(modes):
        if m not in table:
            from ..errors import unknown

            raise ValueError(f"unknown {what} mode {m!r}{unknown(m, list(table), 'modes')}")
    return modes


def bezier_params(options: Sequence[Mapping[str, Any]], nseg: int) -> Array:
    """``(nseg, 4)``: each segment's ``bezier: [x1, y1, x2, y2]`` (its leaving key's, else CSS's
    ``ease``), for cubic-bezier modes and eases."""
    nseg = max(nseg, 0)
    if nseg and len(set(map(id, options[:nseg]))) == 1:  # the same options object on every key
        return np.tile(np.asarray(options[0].get("bezier", CSS_DEFAULT), dtype=np.float64), (nseg, 1))
    rows = [tuple(float(x) for x in options[j].get("bezier", CSS_DEFAULT)) for j in range(nseg)]
    return np.array(rows, dtype=np.float64).reshape(-1, 4)


_last_lengths: list[Any] = [None, None]  # the key times last seen and their inverse segment lengths


def _inverse_lengths(times: Array) -> Array:
    """``1 / (t[i+1] - t[i])`` per segment (``[1]`` for one key). Channels built from one
    read-only times array (an imported take's) share one result."""
    if _last_lengths[0] is times:
        return _last_lengths[1]  # type: ignore[no-any-return]
    inv = 1.0 / np.diff(times) if len(times) > 1 else np.ones(1)
    if not times.flags.writeable and times.base is None:
        inv.flags.writeable = False
        _last_lengths[:] = [times, inv]
    return inv


class KeyframeCurve:
    """Keys at ``times (K,)`` sampled by :meth:`sample`; subclasses define the segment math.

    Class attributes a subclass sets: ``EXTRAPOLATION`` (the modes it allows) and ``CHUNK``
    (samples per block). Instances set ``width0`` and ``width1``: the output width of values
    and of derivatives.
    """

    EXTRAPOLATION: tuple[str, ...] = ("constant",)
    CHUNK = 32768
    width0 = 1
    width1 = 1

    def __init__(self, times: ArrayLike, extrapolate: str) -> None:
        self.times = checked_times(times)
        if extrapolate not in self.EXTRAPOLATION:
            raise ValueError(f"unknown extrapolation {extrapolate!r}; expected one of {', '.join(self.EXTRAPOLATION)}")
        self.extrapolate = extrapolate
        nseg = max(len(self.times) - 1, 1)
        self._knots = self.times[:-1] if len(self.times) > 1 else self.times
        self._inv_length = _inverse_lengths(self.times)
        self._ease_names: list[str] = []
        self._ease_codes = uniform_codes(-1, nseg)
        self._css_source: Sequence[Mapping[str, Any]] = ()  # the keys' options, read by _css when needed
        self._css_cache: Array | None = None

    # -- sampling ---------------------------------------------------------------------------

    def sample(self, t: ArrayLike, order: int = 0) -> Array:
        """Values (``order=0``) or time derivatives (``order=1``) at times ``t`` of any shape."""
        t = np.asarray(t, dtype=np.float64)
        flat = t.reshape(-1)
        out = self._constant(len(flat), order) if len(self.times) == 1 else self._blocks(flat, order)
        return self._shaped(out, t.shape, order)

    def _width(self, order: int) -> int:
        return self.width1 if order == 1 else self.width0

    def _shaped(self, out: Array, shape: tuple[int, ...], order: int) -> Array:
        return out.reshape((*shape, out.shape[1]))

    def _blocks(self, t: Array, order: int) -> Array:
        if len(t) <= self.CHUNK:
            return self._evaluate(t, order)
        # cache-sized blocks: the temporaries stay in cache
        out = np.empty((len(t), self._width(order)))
        for a in range(0, len(t), self.CHUNK):
            out[a : a + self.CHUNK] = self._evaluate(t[a : a + self.CHUNK], order)
        return out

    def _evaluate(self, t: Array, order: int) -> Array:
        if self.extrapolate == "constant":
            # the segment math is evaluated as is and the ends are held afterwards: no folding
            return self._inside(t, order, hold_ends=True)
        t_in, k, direction = fold(t, float(self.times[0]), float(self.times[-1]), self.extrapolate)
        out = self._inside(t_in, order, hold_ends=False)
        if order == 1:
            out *= direction[:, None]
        return self._beyond(t, out, k, order)

    # -- what subclasses write ----------------------------------------------------------------

    def _constant(self, n: int, order: int) -> Array:  # pragma: no cover - abstract
        """The output of a one-key curve at ``n`` times."""
        raise NotImplementedError

    def _inside(self, t: Array, order: int, hold_ends: bool) -> Array:  # pragma: no cover - abstract
        """The segments' output at times inside the keys (and, with ``hold_ends``, the end values
        held outside them)."""
        raise NotImplementedError

    def _beyond(self, t: Array, out: Array, k: Array, order: int) -> Array:
        """Adjust folded output outside the keys (``k`` is the repetition index); as is by default."""
        return out

    # -- shared pieces -------------------------------------------------------------------------

    def _set_eases(self, eases: Sequence[str | None], options: Sequence[Mapping[str, Any]]) -> None:
        """Per-segment easing (the name on each key governs the segment leaving it) and the
        ``bezier: [x1, y1, x2, y2]`` of ``cubic-bezier`` eases."""
        named = distinct(eases)
        for e in named:
            if e is not None and not is_easing(e):
                raise ValueError(f"unknown easing {e!r}")
        nseg = len(self.times) - 1
        segment_eases = distinct(eases[:-1])
        self._ease_names = sorted(e for e in segment_eases if e is not None)
        order = [self._ease_names.index(e) if e is not None else -1 for e in segment_eases]
        if nseg <= 0:
            self._ease_codes = np.zeros(0, dtype=np.intp)
        elif len(order) == 1:  # one easing (or none) everywhere: no array per segment
            self._ease_codes = uniform_codes(order[0], nseg)
        else:
            self._ease_codes = np.array(order, dtype=np.intp)[codes_of(eases[:-1], segment_eases)]
        self._css_source, self._css_cache = options, None

    @property
    def _css(self) -> Array:
        """``(nseg, 4)``: each segment's cubic-bezier parameters, worked out when first needed."""
        if self._css_cache is None:
            nseg = max(len(self.times) - 1, 1)
            source = self._css_source
            self._css_cache = bezier_params(source, nseg) if source else np.tile(CSS_DEFAULT, (nseg, 1))
        return self._css_cache

    def _eased(self, segment: NDArray[np.intp], u: Array) -> tuple[Array, Array]:
        """``(e(u), de/du)`` of each sample's segment easing (``u`` itself where none)."""
        codes = self._ease_codes[segment]
        e = u.copy()
        de = np.ones_like(u)
        for code, name in enumerate(self._ease_names):
            sel = codes == code
            if not np.any(sel):
                continue
            if name == "cubic-bezier":
                c = self._css[segment[sel]]
                e[sel], de[sel] = css_cubic_bezier(c[:, 0], c[:, 1], c[:, 2], c[:, 3], u[sel])
            else:
                e[sel], de[sel] = ease(name, u[sel])
        return e, de
