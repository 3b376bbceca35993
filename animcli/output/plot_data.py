"""What a plot shows, as plain arrays: panels of curves and key markers, built from a clip or
from a sample table. Drawing is ``plot.py``'s job; this module never imports matplotlib."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot
from ..clip import Clip
from ..curves.path import PathChannel
from ..curves.rotation import RotationChannel
from ..curves.rotation_modes import ROTATION_MODES
from ..curves.scalar import SCALAR_MODES, ScalarChannel
from ..errors import ClipError, UsageError, unknown
from .table import Representation, RotationColumns

Array = NDArray[np.float64]
SAMPLES = 600
REFERENCE = np.array([1.0, 0.0, 0.0])  # the vector whose rotated path --sphere draws


@dataclass
class Curve:
    """One plotted line: ``label`` is unique in the plot, ``y`` has the shape of ``t``.
    ``inside`` marks the samples within the channel's keys (the rest is extrapolated)."""

    label: str
    t: Array
    y: Array
    inside: NDArray[np.bool_] | None = None
    group: str = ""  # the mode in a comparison, for colour
    component: int = 0


@dataclass
class Keys:
    """Key markers: times, values ``(K, C)`` per component and the mode leaving each key."""

    t: Array
    y: Array
    modes: Sequence[str]


@dataclass
class Panel:
    """One axes: curves of one channel (or its speed) and its key markers."""

    title: str
    ylabel: str
    curves: list[Curve] = field(default_factory=list)
    keys: Keys | None = None


@dataclass
class SpherePath:
    """The path of ``R(t)·REFERENCE`` on the unit sphere for one channel (and mode)."""

    label: str
    points: Array  # (M, 3)
    keys: Array  # (K, 3)
    group: str = ""


@dataclass
class Route:
    """A path channel's route in space: the curve ``(M, D)``, its points ``(K, D)`` and where the
    traveller is at equal time steps ``(T, D)`` (their spacing shows the easing)."""

    label: str
    curve: Array
    points: Array
    ticks: Array
    dim: int
    up: str = "z"  # the clip's up axis: a 3D route is drawn with it vertical


@dataclass
class PlotData:
    """Everything a plot shows, as arrays: panels, sphere paths, routes, compared modes, warnings."""

    title: str
    panels: list[Panel]
    spheres: dict[str, list[SpherePath]] = field(default_factory=dict)
    routes: dict[str, Route] = field(default_factory=dict)
    source: str = "<plot>"  # the file the data came from, for messages
    compare: list[str] = field(default_factory=list)  # the compared modes, in the order given
    warnings: list[str] = field(default_factory=list)


def _sample_times(clip: Clip) -> Array:
    first = min(float(c.key_times[0]) for c in clip.channels.values())
    last = max(float(c.key_times[-1]) for c in clip.channels.values())
    lo, hi = min(clip.start, first), max(clip.end, last)
    if hi <= lo:
        hi = lo + 1.0
    t = np.linspace(lo, hi, SAMPLES)
    keys = np.concatenate([c.key_times for c in clip.channels.values()])
    return np.unique(np.concatenate((t, keys[(keys >= lo) & (keys <= hi)])))


def _labels(name: str, clip: Clip, rep: Representation) -> list[str]:
    ch = clip.channels[name]
    if ch.kind == "scalar":
        return [name]
    if ch.kind == "vector":
        return [f"{name}.{i}" for i in range(ch.dim)]
    return [f"{name}.{s}" for s in rep.suffixes()]


def _unit_label(clip: Clip, rep: Representation) -> str:
    if rep.kind in ("quat", "matrix"):
        return "component"
    return f"angle ({clip.units})" if rep.kind in ("euler", "rpy") else f"({clip.units})"


def from_clip(
    clip: Clip, names: list[str], rep: Representation, velocity: bool = False, sphere: bool = False,
    compare: list[str] | None = None,
) -> PlotData:  # fmt: skip
    """Panels for ``names`` (in file order): values, then speeds with ``velocity``; sphere paths."""
    t = _sample_times(clip)
    panels: list[Panel] = []
    speed_panels: list[Panel] = []
    spheres: dict[str, list[SpherePath]] = {}
    routes: dict[str, Route] = {}
    for name in names:
        ch = clip.channels[name]
        if ch.kind == "path":
            routes[name] = _route(clip, name)
            panels += _path_panels(clip, name, t)
            continue
        labels = _labels(name, clip, rep)
        own = ch.curve
        assert isinstance(own, (ScalarChannel, RotationChannel))
        variants = _variants(own, compare)
        if compare and not variants:  # none of the modes applies to this kind: its own curve, said once
            variants = [("", own)]
        unit = _unit_label(clip, rep) if ch.kind == "rotation" else "value"
        panel = Panel(name, unit)
        speed = Panel(f"{name}: angular speed" if ch.kind == "rotation" else f"{name}: rate of change",
                      f"{clip.units}/s" if ch.kind == "rotation" else "value/s")  # fmt: skip
        inside = (t >= ch.key_times[0]) & (t <= ch.key_times[-1])
        for mode, curve in variants:
            suffix = f" [{mode}]" if mode else ""
            values = _values(curve, t, rep, clip, ch.written_angles)
            for c, label in enumerate(labels):
                panel.curves.append(Curve(label + suffix, t, values[:, c], None if compare else inside, mode, c))
            if velocity:
                if isinstance(curve, RotationChannel):
                    w = np.linalg.norm(curve.angular_velocity(t), axis=1) / clip.angle_scale
                    speed.curves.append(Curve(f"|ω| {name}{suffix}", t, w, None if compare else inside, mode))
                else:
                    d = curve.sample(t, derivative=True).reshape(len(t), -1)
                    for c, label in enumerate(labels):
                        speed.curves.append(Curve(f"d{label}/dt{suffix}", t, d[:, c], None if compare else inside,
                                                  mode, c))  # fmt: skip
            if sphere and isinstance(curve, RotationChannel):
                pts = rot.quat_rotate(curve.sample(t), REFERENCE)
                kp = rot.quat_rotate(curve.quats, REFERENCE)
                spheres.setdefault(name, []).append(SpherePath(f"{name}{suffix}", pts, kp, mode))
        key_values = _key_values(own, t, ch.key_times, rep, clip, ch.written_angles)
        panel.keys = Keys(ch.key_times, key_values, ch.modes)
        panels.append(panel)
        if velocity:
            speed_panels.append(speed)
    warnings = _skipped_modes(clip, names, compare)
    return PlotData(clip.name, panels + speed_panels, spheres, routes, clip.source, list(compare or []), warnings)


TICKS = 21  # traveller positions at equal time steps on a route


def _route(clip: Clip, name: str) -> Route:
    path = clip.channels[name].curve
    assert isinstance(path, PathChannel)
    curve = path.at_distance(np.linspace(0.0, path.length, 400))[:, : path.dim]
    first, last = float(path.times[0]), float(path.times[-1])
    ticks = path.sample(np.linspace(first, last if last > first else first + 1, TICKS))
    return Route(name, curve, path.points, ticks, path.dim, clip.up)


def _path_panels(clip: Clip, name: str, t: Array) -> list[Panel]:
    """A path's timing (the fraction or distance travelled, with its keys) and its speed."""
    ch = clip.channels[name]
    path = ch.curve
    assert isinstance(path, PathChannel)
    inside = (t >= ch.key_times[0]) & (t <= ch.key_times[-1])
    timing = Panel(f"{name}: timing", "fraction of length" if path.units == "fraction" else "distance")
    timing.curves.append(Curve(f"{name}.u", t, np.asarray(path.timing.sample(t), dtype=np.float64), inside))
    timing.keys = Keys(ch.key_times, path.timing.values[:, :1], ch.modes)
    speed = Panel(f"{name}: speed", "length/s")
    speed.curves.append(Curve(f"{name}.speed", t, np.abs(path.distance_rate(t)), inside))
    return [timing, speed]


def _skipped_modes(clip: Clip, names: list[str], compare: list[str] | None) -> list[str]:
    """One warning naming the compared modes that do not apply to some plotted channels."""
    if not compare:
        return []
    parts = []
    for name in names:
        ch = clip.channels[name]
        valid = ROTATION_MODES if ch.kind == "rotation" else SCALAR_MODES
        other = [m for m in compare if m not in valid]
        if other:
            kind = "scalar" if ch.kind == "rotation" else "rotation"
            left = "" if len(other) < len(compare) else " (none left: drawn with its own modes)"
            parts.append(f"{', '.join(other)} for {ch.kind} channel {name}, being {kind} modes{left}")
    if not parts:
        return []
    return ["--compare skips " + "; ".join(parts)]


def _values(curve: ScalarChannel | RotationChannel, t: Array, rep: Representation, clip: Clip,
            written: Array | None = None) -> Array:  # fmt: skip
    """The plotted values; numbers that overflowed are left out (NaN: a gap in the line)."""
    with np.errstate(all="ignore"):
        if isinstance(curve, RotationChannel):
            out = RotationColumns(rep, curve, clip.angle_scale, written)(t, curve.sample(t))
        else:
            out = curve.sample(t).reshape(len(t), -1)
    return np.where(np.isfinite(out), out, np.nan)


def _key_values(curve: ScalarChannel | RotationChannel, t: Array, key_times: Array, rep: Representation,
                clip: Clip, written: Array | None = None) -> Array:  # fmt: skip
    """The values at the keys, on the same branch of the angles as the drawn curve."""
    if not isinstance(curve, RotationChannel) or rep.kind in ("quat", "matrix"):
        return _values(curve, key_times, rep, clip, written)
    both = np.concatenate((t, key_times))
    order = np.argsort(both, kind="stable")
    values = np.empty((len(both), len(rep.suffixes())))
    values[order] = _values(curve, both[order], rep, clip, written)
    return values[len(t) :]


def _variants(
    curve: ScalarChannel | RotationChannel, compare: list[str] | None
) -> list[tuple[str, ScalarChannel | RotationChannel]]:
    if not compare:
        return [("", curve)]
    valid = ROTATION_MODES if isinstance(curve, RotationChannel) else SCALAR_MODES
    return [(m, curve.with_mode(m)) for m in compare if m in valid]


def check_compare_modes(modes: list[str]) -> None:
    """``UsageError`` for a name that is no scalar or rotation mode."""
    for m in modes:
        if m not in ROTATION_MODES and m not in SCALAR_MODES:
            raise UsageError(f"unknown mode {m!r} in --compare{unknown(m, (*ROTATION_MODES, *SCALAR_MODES), 'modes')}")


def plot_source(
    source: str,
    pick: Callable[[list[str]], list[str]],
    rep: Representation,
    velocity: bool = False,
    sphere: bool = False,
    compare: list[str] | None = None,
    animation: str | None = None,
) -> PlotData:
    """What to plot from ``source`` (a path or ``-``): a sample table as ``interpolate`` writes it
    (told by its suffix or its ``t`` header), else any readable clip. ``pick`` chooses the
    channels from the names the source has."""
    from ..formats import read_bytes, read_clip_bytes
    from .samples_table import looks_like_table, parse_table

    if compare:
        check_compare_modes(compare)
    raw, name = read_bytes(source)
    text = raw.decode("utf-8-sig", errors="replace")
    if name.lower().endswith((".csv", ".tsv")) or looks_like_table(text):
        if velocity or sphere or compare:
            raise UsageError("--velocity, --sphere and --compare need a clip, not a sample table")
        header, table = parse_table(text, name)
        names = pick(table_channels(header))
        return from_table(os.path.splitext(os.path.basename(name))[0], header, table, names, source=name)
    clip = read_clip_bytes(raw, name, animation=animation)
    return from_clip(clip, pick(list(clip.channels)), rep, velocity, sphere, compare)


# --- from a sample table ------------------------------------------------------------------


def from_table(title: str, header: list[str], data: Array, names: list[str] | None, source: str = "") -> PlotData:
    """Panels from CSV columns: ``t`` is time; columns ``NAME`` or ``NAME.part`` go to panel ``NAME``,
    derivative columns (``*.d``, ``*.wx|wy|wz``) to their own panel."""
    if "t" not in header:
        raise ClipError("no 't' column: expected a table as 'animcli interpolate' writes it", file=title)
    t = data[:, header.index("t")]
    groups: dict[str, list[int]] = {}
    for j, col in enumerate(header):
        if col == "t":
            continue
        base, _, part = col.partition(".")
        is_rate = part.endswith(".d") or part == "d" or part in ("wx", "wy", "wz")
        groups.setdefault(f"{base}: rate" if is_rate else base, []).append(j)
    wanted = list(groups) if not names else [g for g in groups if g.split(":")[0] in names]
    panels = []
    for g in wanted:
        p = Panel(g, "value")
        for c, j in enumerate(groups[g]):
            p.curves.append(Curve(header[j], t, data[:, j], None, "", c))
        panels.append(p)
    return PlotData(title, panels, source=source or title)


def table_channels(header: list[str]) -> list[str]:
    """The channel names in a sample table's header, in order."""
    return list(dict.fromkeys(c.partition(".")[0] for c in header if c != "t"))
