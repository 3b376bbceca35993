"""``animcli reduce``: a clip's channels as few editable keys, within a bound that is measured.

The reference of each channel is the source sampled on the clip's frame grid (its fps, or the
one asked for) from ``start`` to ``end`` plus every key time; the bound is checked there and at
three points between each pair of reference times (the *check grid*). Keys are placed on
reference times (on a check time only where a span of one frame needs a key inside it):

- ``linear``: the fewest linear (rotations: slerp) keys at the reference samples
  (:mod:`.fewest_keys`), then keys added where the check grid shows an excess;
- ``hermite``: cubic Hermite keys with fitted in/out slopes (:mod:`.cubic_fit`), fitted to the
  reference samples, then refined on the check grid;
- ``auto``: per channel, whichever needs fewer keys (linear on a tie).

A run of ``step`` segments in the source is kept as its own step keys; a channel that stays
within the bound of one value becomes one key. Cyclic extrapolation (``cycle``,
``cycle-offset``, ``pingpong``) is kept, so the key span is too, and the check grid is folded
into it; with ``extrapolate: linear`` the whole frame range is the reduced span.
"""

from __future__ import annotations

import itertools
import os
import pickle
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot
from ..clip import Channel, Clip
from ..curves.rotation import RotationChannel
from ..curves.scalar import ScalarChannel
from ..curves.timeline import fold
from ..errors import ClipError, LimitError
from ..forked import Helpers, can_fork
from . import INTERPS
from .cubic_fit import fit_cubic_keys, split_points
from .fewest_keys import SAFETY, fewest_linear_keys, fewest_slerp_keys, worst_between

Array = NDArray[np.float64]
Index = NDArray[np.intp]
CHECKS_BETWEEN = 3  # check-grid points between neighbouring reference times
MAX_REFERENCE_FRAMES = 2_000_000  # frames of a reference grid (a 20,000-frame take is 100 times below)
PARALLEL_WORK = 200_000  # reference samples over all channels above which two processes share them
PARALLEL_WORKERS = 2
SPARSE = 4  # a source with at most one key per this many frames: cubic fits start from its keys


@dataclass
class ChannelReport:
    """What ``reduce`` did to one channel: keys before and after, the mode of the new keys, and
    the largest error on the check grid (value units; rotations: degrees) and its time."""

    name: str
    before: int
    after: int
    interp: str
    error: float
    at: float
    rotation: bool
    bound: float = float("nan")  # the bound it was held to, in the same units

    def line(self) -> str:
        """``name: keys 1200 → 37 (hermite), max error 0.00098 at t=3.25 (bound 0.001)`` (rotations:
        degrees; lengths and other values in the clip's own units)."""
        err = f"{self.error:.3g}" + (" degrees" if self.rotation else "")
        bound = f" (bound {self.bound:.3g})" if np.isfinite(self.bound) else ""
        return (f"{self.name}: keys {self.before} → {self.after} ({self.interp}), max error {err} at "
                f"t={self.at:.6g}{bound}")  # fmt: skip


def reduce_clip(
    clip: Clip,
    max_error: float | None = None,
    max_angle: float = 0.1,
    interp: str = "auto",
    channels: Sequence[str] | None = None,
    fps: float | None = None,
) -> tuple[Clip, list[ChannelReport]]:
    """The clip with the channels ``channels`` (all by default) reduced, and one report per
    reduced channel (path channels have no keys to reduce: they are kept as they are).
    ``max_error`` is in each channel's value units (every component; ``None``: :func:`relative_bound`,
    1e-4 of the clip's size), ``max_angle`` in degrees (the geodesic angle), ``fps`` the reference
    grid's rate (default the clip's). ``ValueError`` for an unknown ``interp`` or channel, or a bound
    that is not positive."""
    if interp not in INTERPS:
        raise ValueError(f"interp must be one of {', '.join(INTERPS)}, not {interp!r}")
    if not ((max_error is None or max_error > 0) and max_angle > 0):
        raise ValueError("max_error and max_angle must be positive")
    rate = clip.fps if fps is None else float(fps)
    if not rate > 0:
        raise ValueError("fps must be positive")
    names = list(clip.channels) if channels is None else list(channels)
    for name in names:
        if name not in clip.channels:
            raise ValueError(f"no channel {name!r}")
    count = (clip.end - clip.start) * rate
    if not count <= MAX_REFERENCE_FRAMES:
        span = clip.end - clip.start
        raise LimitError(f"the reference grid at {rate:g} fps over {span:g} s holds {count:,.0f} frames, more than "
                         f"the {MAX_REFERENCE_FRAMES:,} animcli reduces; give a lower --fps")  # fmt: skip
    frames = frame_times(clip.start, clip.end, rate)
    for name in names:
        values = getattr(clip.channels[name].curve, "values", None)
        spread = None if values is None or clip.channels[name].kind == "path" else np.ptp(values, axis=0)
        if spread is not None and not np.all(np.isfinite(spread)):
            raise ClipError(f"{name} cannot be reduced: its samples are not finite (keys near the largest double "
                            "overflow when interpolated)", file=clip.source, where=f"channels.{name}")  # fmt: skip
    jobs = [(name, clip.channels[name], np.deg2rad(max_angle) if clip.channels[name].kind == "rotation" else
             (max_error if max_error is not None else relative_bound(clip, name)))
            for name in clip.channels if name in names and clip.channels[name].kind != "path"]  # fmt: skip
    results = _run(jobs, frames, interp)
    out: dict[str, Channel] = dict(clip.channels)
    reports = []
    for (name, ch, bound), (keys, error, at) in zip(jobs, results, strict=True):
        if not np.isfinite(error):
            raise ClipError(f"{name} cannot be reduced: its samples are not finite (keys near the largest double "
                            "overflow when interpolated)", file=clip.source, where=f"channels.{name}")  # fmt: skip
        if error > bound:  # pragma: no cover - the fitters hold the bound on this grid by construction
            raise AssertionError(f"{name}: error {error} above the bound {bound}")
        curve = _build(_keyed(ch), keys)
        out[name] = Channel(name, ch.kind, curve, ch.dim, curve.times, list(curve.modes),
                            _euler_written(ch, curve, clip.angle_scale))  # fmt: skip
        rotation = ch.kind == "rotation"
        reports.append(ChannelReport(name, len(ch.curve.times), len(curve.times), _mode_name(curve.modes),
                                     float(np.rad2deg(error)) if rotation else error, at, rotation,
                                     float(np.rad2deg(bound)) if rotation else bound))  # fmt: skip
    reduced = Clip(out, name=clip.name, fps=clip.fps, units=clip.units, start=clip.start, end=clip.end,
                   source=clip.source, skeleton=clip.skeleton, render=dict(clip.render), up=clip.up,
                   origins=list(clip.origins), verbatim=clip.verbatim)  # fmt: skip
    return reduced, reports


_JOBS: list[tuple[str, Channel, float]] = []  # what the worker processes read (they are forked)
_FRAMES: list[Array] = []


def _run(jobs: list[tuple[str, Channel, float]], frames: Array, interp: str) -> list[tuple[_Keys, float, float]]:
    """Each job's new keys, error and its time; on two worker processes when the work is large
    and the platform forks (the channels are independent)."""
    work = sum(min(len(frames), 10**7) + len(ch.key_times) for _, ch, _ in jobs)
    workers = min(os.cpu_count() or 1, PARALLEL_WORKERS, len(jobs))
    results: list[tuple[_Keys, float, float] | None] = [None] * len(jobs)
    if work >= PARALLEL_WORK and workers >= 2 and can_fork():
        _JOBS[:], _FRAMES[:] = jobs, [frames]
        try:
            _on_helpers(results, workers, interp)
        finally:
            _JOBS.clear()
            _FRAMES.clear()
    # what no helper did (none forked, or one failed) is done here
    return [r if r is not None else _one_channel(_keyed(jobs[i][1]), frames, jobs[i][2], interp)
            for i, r in enumerate(results)]  # fmt: skip


def _on_helpers(results: list[tuple[_Keys, float, float] | None], workers: int, interp: str) -> None:
    """Fill ``results`` by job on forked helpers, each given the next job when it answers; a
    helper that fails ends the sharing (the caller does the rest)."""
    try:
        helpers = Helpers(lambda index: pickle.dumps(_job(index, interp)), workers)
    except OSError:
        return
    try:
        queued = iter(range(len(results)))
        busy: dict[int, int] = {}  # helper -> its job
        for h in range(workers):
            job = next(queued, None)
            if job is not None:
                helpers.send(h, job)
                busy[h] = job
        while busy:
            h = helpers.first_ready(list(busy))
            results[busy.pop(h)] = pickle.loads(helpers.receive(h))
            job = next(queued, None)
            if job is not None:
                helpers.send(h, job)
                busy[h] = job
    except OSError:
        return
    finally:
        helpers.close()


def _job(index: int, interp: str) -> tuple[_Keys, float, float]:
    _, ch, bound = _JOBS[index]
    return _one_channel(_keyed(ch), _FRAMES[0], bound, interp)


def _keyed(ch: Channel) -> ScalarChannel | RotationChannel:
    """A reduced channel's curve (paths never get here: they have no keys to reduce)."""
    assert isinstance(ch.curve, (ScalarChannel, RotationChannel))
    return ch.curve


def _one_channel(curve: ScalarChannel | RotationChannel, frames: Array, bound: float,
                 interp: str) -> tuple[_Keys, float, float]:  # fmt: skip
    keys, grid, samples = _reduced(curve, frames, bound, interp)
    error, at = _achieved(curve, _build(curve, keys), frames, isinstance(curve, RotationChannel), grid, samples)
    return keys, error, at


RELATIVE_ERROR = 1e-4  # the default bound of a channel: this much of the clip's size


def relative_bound(clip: Clip, name: str) -> float:
    """The default bound of channel ``name``, in its units: ``RELATIVE_ERROR`` of the rest skeleton's
    extent for a channel that moves a joint (a take in centimetres gets 0.017 for 170 cm), else of the
    channel's own range (a constant channel: of its magnitude, or 1e-12)."""
    sk = clip.skeleton
    if sk is not None:
        moves = {v for j in sk.joints for v in ([j.translate] if isinstance(j.translate, str) else j.translate)
                 if isinstance(v, str)}  # fmt: skip
        if name in moves:
            rest = np.stack([p[0] for p in clip.joint_positions([clip.start]).values()])
            extent = float(np.max(np.ptp(rest, axis=0))) if len(rest) > 1 else 0.0
            if extent > 0:
                return RELATIVE_ERROR * extent
    values = clip.channels[name].curve.values.reshape(len(clip.channels[name].key_times), -1)  # type: ignore[union-attr]
    spread = float(np.max(np.ptp(values, axis=0)))
    return RELATIVE_ERROR * (spread if spread > 0 else max(float(np.max(np.abs(values))), 1e-8))


def frame_times(start: float, end: float, rate: float) -> Array:
    """``start, start + 1/rate, ...`` up to ``end``, and ``end`` itself."""
    count = int(np.floor((end - start) * rate + 1e-9))
    t = start + np.arange(count + 1) / rate
    return np.unique(np.append(t[t < end], end))


def check_grid(reference: Array) -> tuple[Array, NDArray[np.bool_]]:
    """The reference times with ``CHECKS_BETWEEN`` evenly spaced times between each neighbouring
    pair, and which of them are reference times."""
    if len(reference) < 2:
        return reference.copy(), np.ones(len(reference), dtype=bool)
    steps = np.arange(CHECKS_BETWEEN + 1) / (CHECKS_BETWEEN + 1)
    grid = (reference[:-1, None] + np.diff(reference)[:, None] * steps).ravel()
    grid = np.append(grid, reference[-1])
    keyable = np.zeros(len(grid), dtype=bool)
    keyable[:: CHECKS_BETWEEN + 1] = True
    return grid, keyable


def _mode_name(modes: Sequence[str]) -> str:
    used = list(dict.fromkeys(modes[:-1] or modes))
    return "+".join(used)


def _span(curve: ScalarChannel | RotationChannel, frames: Array) -> tuple[Array, NDArray[np.bool_]]:
    """The check grid of a channel inside its reduced span, and which of its times are keyable."""
    keys = curve.times
    reference = np.unique(np.concatenate([frames, keys]))
    grid, keyable = check_grid(reference)
    if curve.extrapolate == "linear":
        return grid, keyable
    t0, t1 = float(keys[0]), float(keys[-1])
    folded = fold(grid, t0, t1, curve.extrapolate)[0]
    ref_folded = fold(reference, t0, t1, curve.extrapolate)[0]
    times, inverse = np.unique(np.concatenate([folded, ref_folded, keys]), return_inverse=True)
    mark = np.zeros(len(times), dtype=bool)
    mark[inverse[len(folded) :]] = True
    return times, mark


def _sampled(curve: ScalarChannel | RotationChannel, t: Array) -> Array:
    v = curve.sample(t)
    if isinstance(curve, RotationChannel):
        return rot.quat_shortest_path(v)
    return v.reshape(len(t), -1)  # type: ignore[no-any-return]


@dataclass
class _Keys:
    """Keys of one run: times, values ``(K, D)``, a mode per key and per-key options."""

    times: Array
    values: Array
    modes: list[str]
    options: list[Mapping[str, Any]]


def _reduced(curve: ScalarChannel | RotationChannel, frames: Array, bound: float,
             interp: str) -> tuple[_Keys, Array, Array]:  # fmt: skip
    """The reduced keys, and the times and source samples they were fitted to."""
    rotation = isinstance(curve, RotationChannel)
    t, keyable = _span(curve, frames)
    v = _sampled(curve, t)
    one = _one_key(t, v, bound, rotation)
    if one is not None:
        return one, t, v
    runs = _runs(curve, t)
    choices = ("hermite", "linear") if interp == "auto" else (interp,)
    best: _Keys | None = None
    per_key = 1 + (3 if written_as_euler(curve) else v.shape[1])  # the numbers a linear key writes
    for method in choices:  # auto: linear is searched only while it can still write no more numbers
        parts = []
        for lo, hi, step in runs:
            sl = slice(lo, hi + 1)
            if step:
                parts.append(_step_keys(curve, t[lo], t[hi]))
            elif method == "linear":
                allowed = None if best is None else written_numbers(best, curve) // per_key
                beat = None if allowed is None else allowed - sum(len(p.times) - 1 for p in parts)
                got = _linear_keys(t[sl], v[sl], keyable[sl], bound, rotation, beat)
                if got is None:
                    break
                parts.append(got)
            else:
                sparse = len(curve.times) * SPARSE <= len(frames)
                parts.append(_cubic_keys(t[sl], v[sl], keyable[sl], bound, rotation, curve.times if sparse else None))
        else:
            keys = _joined(parts)
            if best is None or written_numbers(keys, curve) <= written_numbers(best, curve):  # linear on a tie
                best = keys
    assert best is not None
    return best, t, v


def written_as_euler(curve: ScalarChannel | RotationChannel) -> bool:
    """Whether a rotation channel's keys were all written as Euler angles in its order (a BVH take's
    are): its reduced slerp keys are written so too, three numbers a key."""
    if not isinstance(curve, RotationChannel):
        return False
    angles = curve.euler_keys
    return angles is not None and bool(np.all(np.isfinite(angles)))


def written_numbers(keys: _Keys, curve: ScalarChannel | RotationChannel) -> int:
    """How many numbers the keys write: a time and a value a key (Euler keys: three angles), and each
    hermite tangent ("auto" keeps whichever reduction writes fewer, so the file shrinks)."""
    width = 3 if written_as_euler(curve) and "hermite" not in keys.modes[:-1] else keys.values.shape[1]
    tangents = sum(np.size(o[side]) for o in keys.options for side in ("in", "out") if side in o)
    return len(keys.times) * (1 + width) + int(tangents)


def _euler_written(source: Channel, curve: Any, angle_scale: float) -> Array | None:
    """Reduced keys of an Euler-keyed rotation channel as Euler angles ``(K, 3)`` in its order and the
    clip's units (continuous from key to key), when every segment is on the arc between its keys
    (slerp, step: any form of key gives the same motion); else ``None`` (quaternions are written)."""
    from ..curves.rotation_modes import ROTATION_MODE_TABLE
    from ..output.angle_columns import continuous_triples

    if not isinstance(curve, RotationChannel) or not written_as_euler(source.curve):  # type: ignore[arg-type]
        return None
    if not all(ROTATION_MODE_TABLE[m].on_arc for m in set(curve.modes[:-1] or curve.modes)):
        return None
    proper = curve.order[0].lower() == curve.order[2].lower()
    angles = continuous_triples(rot.euler_from_quat(curve.quats, curve.order), proper) / angle_scale
    written = source.written_angles
    if written is not None and getattr(source.curve, "order", None) == curve.order:
        # a key kept at a source key's time keeps the file's own angles (its text, not a conversion's)
        at = np.searchsorted(source.key_times, curve.times).clip(0, len(source.key_times) - 1)
        same = source.key_times[at] == curve.times
        angles[same] = written[at[same]]
    return angles  # type: ignore[no-any-return]


def _one_key(t: Array, v: Array, bound: float, rotation: bool) -> _Keys | None:
    """One key for a channel that stays within the bound of one value, else ``None``."""
    if rotation:
        off = 2 * np.arccos(np.minimum(np.abs(v @ v[0]), 1.0))
        value = v[:1] if np.max(off) <= bound * SAFETY else None
    else:
        lo, hi = v.min(axis=0), v.max(axis=0)
        value = ((lo + hi) / 2)[None] if np.all((hi - lo) / 2 <= bound * SAFETY) else None
    if value is None:
        return None
    return _Keys(t[:1], value, ["slerp" if rotation else "linear"], [{}])


def _runs(curve: ScalarChannel | RotationChannel, t: Array) -> list[tuple[int, int, bool]]:
    """The span ``t`` cut at the ends of runs of ``step`` segments: ``(first, last, is_step)``
    index ranges into ``t`` (neighbouring runs share their end sample)."""
    modes = np.array(curve.modes[:-1]) if len(curve.times) > 1 else np.array([], dtype=str)
    step = modes == "step"
    edges = np.flatnonzero(np.diff(np.concatenate([[False], step, [False]]).astype(np.int8)))
    cuts = curve.times[edges]  # starts and ends of step runs, alternating
    at = np.searchsorted(t, cuts)
    bounds = sorted({0, len(t) - 1, *at.tolist()})
    runs = []
    for lo, hi in itertools.pairwise(bounds):
        mid = (t[lo] + t[hi]) / 2
        seg = int(np.clip(np.searchsorted(curve.times, mid, side="right") - 1, 0, max(len(step) - 1, 0)))
        inside = curve.times[0] <= mid <= curve.times[-1]
        runs.append((lo, hi, bool(len(step) and inside and step[seg])))
    return runs


def _step_keys(curve: ScalarChannel | RotationChannel, t0: float, t1: float) -> _Keys:
    """The source's own step keys from ``t0`` up to ``t1``."""
    times = curve.times
    pick = np.flatnonzero((times >= t0) & (times <= t1))
    vals = _sampled(curve, times[pick])
    return _Keys(times[pick], vals, ["step"] * len(pick), [{} for _ in pick])


def _linear_keys(t: Array, v: Array, keyable: NDArray[np.bool_], bound: float, rotation: bool,
                 beat: int | None = None) -> _Keys | None:  # fmt: skip
    """The fewest linear keys of one run (``None`` when they would be more than ``beat``)."""
    at = np.flatnonzero(keyable)
    pick = (fewest_slerp_keys if rotation else fewest_linear_keys)(t[at], v[at], bound, beat)
    if pick is None:
        return None
    keys = at[pick]
    while True:  # the check grid between reference times: add keys where it shows an excess
        worst, where = worst_between(t, v, keys[:-1], keys[1:], rotation)
        bad = worst > bound * SAFETY
        if not bad.any():
            break
        a, b, w = keys[:-1][bad], keys[1:][bad], where[bad]
        keys = np.union1d(keys, split_points(a, b, w, keyable))
    mode = "slerp" if rotation else "linear"
    return _Keys(t[keys], v[keys], [mode] * len(keys), [{} for _ in keys])


def _cubic_keys(t: Array, v: Array, keyable: NDArray[np.bool_], bound: float, rotation: bool,
                seeds: Array | None) -> _Keys:  # fmt: skip
    """Cubic keys for one run; ``seeds``: the source's key times, to start from when it has few
    (a sparse spline then keeps its keys, or fewer)."""
    at = np.flatnonzero(keyable)
    start = None
    if seeds is not None:
        start = np.unique(np.concatenate([[0, len(at) - 1], np.searchsorted(t[at], seeds)]))
        start = start[(start >= 0) & (start < len(at))]
    coarse = fit_cubic_keys(t[at], v[at], bound * SAFETY, np.ones(len(at), dtype=bool), rotation, start,
                            merge=True)  # fmt: skip
    fine = fit_cubic_keys(t, v, bound * SAFETY, keyable, rotation, start=at[coarse.keys])
    k = fine.keys
    options: list[Mapping[str, Any]] = []
    for i in range(len(k)):
        o: dict[str, Any] = {}
        if i > 0:
            o["in"] = _slope(fine.slope_in[i], v.shape[1], rotation)
        if i < len(k) - 1:
            o["out"] = _slope(fine.slope_out[i], v.shape[1], rotation)
        options.append(o)
    return _Keys(t[k], v[k], ["hermite"] * len(k), options)


def _slope(s: Array, width: int, rotation: bool) -> Any:
    return float(s[0]) if width == 1 and not rotation else s.copy()


def _joined(parts: list[_Keys]) -> _Keys:
    """Runs joined at their shared end keys: the later run's key (its mode and ``out``) with the
    earlier run's ``in``."""
    times: list[Array] = []
    values: list[Array] = []
    modes: list[str] = []
    options: list[Mapping[str, Any]] = []
    for i, p in enumerate(parts):
        first = 0 if i == 0 else 1
        if i > 0:
            merged = dict(p.options[0])
            if "in" in options[-1]:
                merged["in"] = options[-1]["in"]
            else:
                merged.pop("in", None)
            options[-1] = merged
            modes[-1] = p.modes[0]
        times.append(p.times[first:])
        values.append(p.values[first:])
        modes += p.modes[first:]
        options += [dict(o) for o in p.options[first:]]
    return _Keys(np.concatenate(times), np.concatenate(values), modes, options)


def _build(curve: ScalarChannel | RotationChannel, keys: _Keys) -> ScalarChannel | RotationChannel:
    if isinstance(curve, RotationChannel):
        return RotationChannel(keys.times, keys.values, keys.modes, curve.extrapolate, order=curve.order,
                               options=keys.options)  # fmt: skip
    values = keys.values if curve.vector else keys.values[:, 0]
    return ScalarChannel(keys.times, values, keys.modes, curve.extrapolate, keys.options)


def _achieved(old: Any, new: Any, frames: Array, rotation: bool, fitted: Array, samples: Array) -> tuple[float, float]:
    """The largest error of ``new`` against ``old`` on the check grid over the frames and the
    keys (radians for rotations) and its time; ``samples`` of ``old`` at ``fitted`` are reused
    when that is the same grid."""
    grid, _ = check_grid(np.unique(np.concatenate([frames, old.times])))
    same = len(grid) == len(fitted) and np.array_equal(grid, fitted)
    a = samples if same else old.sample(grid).reshape(len(grid), -1)
    b = new.sample(grid).reshape(len(grid), -1)
    if rotation:
        off = 2 * np.arccos(np.minimum(np.abs(np.einsum("ij,ij->i", a, b)), 1.0))
    else:
        off = np.max(np.abs(a - b).reshape(len(grid), -1), axis=1)
    i = int(np.argmax(off))
    return float(off[i]), float(grid[i])
