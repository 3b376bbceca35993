"""A clip written back as an editable YAML clip (what ``animcli import`` writes).

Keys are written in the columnar form (one list per field, which loads at array speed), every
number as its shortest round-trip text (a float32-exact number, a glTF file's, as its float32
text), so the file loads back to the same curves (float32 ones within a float32 step): rotation keys
as quaternions w, x, y, z with their own signs, per-key tangents of ``hermite`` segments as
``in``/``out`` lists, the skeleton with each joint's bound channels or constant values.
"""

from __future__ import annotations

import functools
import re
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from ..clip import Channel, Clip
from ..curves.keyframe_curve import distinct
from ..curves.rotation import RotationChannel
from ..curves.scalar import ScalarChannel
from ..errors import ClipError
from ..skeleton import Joint, Skeleton


def _num(x: float) -> str:
    return repr(float(x))


def number_texts(values: Any) -> NDArray[np.str_]:
    """Each number's text: the shortest that reads back to the same double, except that a value a
    float32 holds exactly (a glTF file's) is written as its shortest float32 text (``1.0000001``,
    not ``1.0000001192092896``): read back, it is the same float32 (to one float32 step as a double)."""
    arr = np.asarray(values, dtype=np.float64) + 0.0  # no negative zero
    with np.errstate(over="ignore", invalid="ignore"):
        narrow = arr.astype(np.float32)
    exact = narrow.astype(np.float64) == arr
    return np.where(exact, narrow.astype(str), arr.astype(str))  # type: ignore[no-any-return]


def _list(values: Any) -> str:
    """A flow list of numbers (nested for rows) in the text of :func:`number_texts`."""
    return _bracketed(number_texts(values))


def _bracketed(texts: NDArray[np.str_]) -> str:
    if texts.ndim == 1:
        return "[" + ", ".join(texts.tolist()) + "]"
    return "[" + ", ".join(_bracketed(row) for row in texts) + "]"


PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*\Z")
RESERVED = {"true", "false", "yes", "no", "on", "off", "null", "y", "n"}  # what YAML 1.1 reads as non-strings


def _name(text: str) -> str:
    """A mapping key or value YAML reads back as exactly this text: plain when it is a safe name,
    otherwise a double-quoted scalar from PyYAML's own emitter (every character that is not
    printable, or is a line break, escaped)."""
    if PLAIN.match(text) and text.lower() not in RESERVED:
        return text
    return _quoted(text)


@functools.lru_cache(maxsize=4096)
def _quoted(text: str) -> str:
    dumped = yaml.dump(text, Dumper=yaml.SafeDumper, default_style='"', width=1 << 30, allow_unicode=True)
    return dumped.removesuffix("\n...\n").removesuffix("\n")


def _comment(text: str) -> str:
    """``text`` for a ``#`` comment: as it is when it is one printable line, else quoted."""
    return text if text.isprintable() else _quoted(text)


def dump(clip: Clip) -> str:
    """The YAML text of ``clip`` (format 1)."""
    sources = [_comment(clip.source), *(o for o in clip.origins if o != clip.source)]
    out = ["# written by animcli from " + ", which came from ".join(sources), "animcli: 1", f"name: {_name(clip.name)}",
           f"fps: {_num(clip.fps)}", f"units: {_name(clip.units)}", *([f"up: {clip.up}"] if clip.up != "z" else []),
           f"start: {_num(clip.start)}",
           f"end: {_num(clip.end)}", "channels:"]  # fmt: skip
    for name, ch in clip.channels.items():
        out += _channel(name, ch)
    if clip.skeleton is not None:  # as the source wrote it, where it did (its comments too)
        out += (
            clip.verbatim["skeleton"].split("\n")
            if "skeleton" in clip.verbatim
            else _skeleton(clip.skeleton, clip.source)
        )
    if clip.render:
        out += clip.verbatim["render"].split("\n") if "render" in clip.verbatim else _render(clip.render)
    return "\n".join(out) + "\n"


def _render(render: dict[str, Any]) -> list[str]:
    """The ``render:`` section (its checked values: numbers, names, ``#rrggbb`` colours)."""
    lines = ["render:"]
    for key, value in render.items():
        if isinstance(value, str):
            lines.append(f'  {key}: "{value}"' if value.startswith("#") else f"  {key}: {_name(value)}")
        elif isinstance(value, (list, tuple)):
            lines.append(f"  {key}: [" + ", ".join(str(v) if isinstance(v, int) else _num(v) for v in value) + "]")
        else:
            lines.append(f"  {key}: {value if isinstance(value, int) else _num(value)}")
    return lines


def _mode(modes: list[str]) -> tuple[str | None, list[str] | None]:
    """One mode for the channel, or a per-key list (the last key's entry is the one before it)."""
    seg = modes[:-1] or modes
    names = distinct(seg)
    return (names[0], None) if len(names) == 1 else (None, seg + seg[-1:])


def _path(name: str, ch: Channel) -> list[str]:
    """A path channel: its points (bezier: with handles), curve settings, frame and timing."""
    path = ch.curve
    lines = [f"  {_name(name)}:", "    type: path", f"    interp: {path.interp}"]  # type: ignore[union-attr]
    if path.interp == "bezier":  # type: ignore[union-attr]
        ins, outs = path.handles  # type: ignore[union-attr, misc]
        pts = ", ".join(f"{{at: {_list(p)}, in: {_list(i)}, out: {_list(o)}}}"
                        for p, i, o in zip(path.points, ins, outs, strict=True))  # type: ignore[union-attr]  # fmt: skip
        lines.append(f"    points: [{pts}]")
    else:
        lines.append(f"    points: {_list(path.points)}")  # type: ignore[union-attr]
    if path.interp == "catmull-rom":  # type: ignore[union-attr]
        lines.append(f"    alpha: {_num(path.alpha)}")  # type: ignore[union-attr]
    lines.append(f"    closed: {'true' if path.closed else 'false'}")  # type: ignore[union-attr]
    lines += [f"    orient: {path.orient}", f"    forward: {path.forward_name}", f"    up: {_list(path.up)}"]  # type: ignore[union-attr]
    timing = path.timing  # type: ignore[union-attr]
    inner = _channel("timing", Channel("timing", "scalar", timing, 1, timing.times, list(timing.modes)))
    lines += ["  " + inner[0], f"      units: {path.units}"] + ["  " + line for line in inner[1:]]  # type: ignore[union-attr]
    return lines


def _channel(name: str, ch: Channel) -> list[str]:
    if ch.kind == "path":
        return _path(name, ch)
    curve = ch.curve
    lines = [f"  {_name(name)}:", f"    type: {ch.kind}"]
    one, per_key = _mode(list(curve.modes))
    if one is not None:
        lines.append(f"    interp: {one}")
    if curve.extrapolate != "constant":
        lines.append(f"    extrapolate: {curve.extrapolate}")
    lines.append("    keys:")
    lines.append(f"      t: {_list(curve.times)}")
    if isinstance(curve, RotationChannel):
        if not curve.shortest:
            lines.insert(2, "    shortest: false")
        angles = ch.written_angles
        if angles is not None and np.all(np.isfinite(angles)):  # Euler keys as written (a BVH take's degrees)
            lines.insert(2, f"    order: {curve.order}")
            lines.append(f"      euler: {_list(angles)}")
        else:
            lines.append(f"      quat: {_list(curve.written)}")
    else:
        assert isinstance(curve, ScalarChannel)
        lines.append(f"      v: {_list(curve.values if curve.vector else curve.values[:, 0])}")
    if per_key is not None:
        lines.append("      interp: [" + ", ".join(per_key) + "]")
    for side in ("in", "out"):
        entries = [o.get(side) for o in curve.options]  # the ends' outer ones too: kept as given
        if any(e is not None for e in entries):
            lines.append(f"      {side}: [" + ", ".join("null" if e is None else _value(e) for e in entries) + "]")
    return lines


def _value(value: Any) -> str:
    arr = np.asarray(value, dtype=np.float64)
    return _num(float(arr)) if arr.ndim == 0 else _list(arr)


DEFAULT_COLOR = "#3366cc"  # a joint's colour when none is given (written only when it differs)
MAX_NESTED_JOINTS = 480  # a joint nests two levels deeper than its parent; libyaml reads 1,000 levels


def _skeleton(sk: Skeleton, source: str) -> list[str]:
    children: dict[int, list[int]] = {}
    for i, j in enumerate(sk.joints):
        children.setdefault(j.parent, []).append(i)
    lines = ["skeleton:"]
    stack = [(root, 1) for root in reversed(children.get(-1, []))]  # depth first, without recursion
    while stack:
        i, depth = stack.pop()
        if depth > 2 * MAX_NESTED_JOINTS:
            at = sk.joints[i].name
            raise ClipError(f"the skeleton nests joints more than {MAX_NESTED_JOINTS} deep (at {at!r}), deeper than a "
                            "YAML clip can hold; export it as BVH or glTF instead", file=source)  # fmt: skip
        j = sk.joints[i]
        pad = "  " * depth
        lines.append(f"{pad}{_name(j.name)}:")
        lines.extend(f"{pad}  {line}" for line in _joint(j, sk.dim))
        if children.get(i):
            lines.append(f"{pad}  children:")
            stack.extend((c, depth + 2) for c in reversed(children[i]))
    return lines


def _bound(value: Any) -> str:
    if isinstance(value, str):
        return _name(value)
    return "[" + ", ".join(_name(v) if isinstance(v, str) else _num(v) for v in value) + "]"


def _joint(j: Joint, dim: int) -> list[str]:
    lines = [f"translate: {_bound(j.translate)}"]
    r = j.rotate
    if r.kind == "channel" or (r.kind == "angle" and isinstance(r.angle, str) and r.angle.endswith(".heading")):
        bound = r.channel if r.kind == "channel" else str(r.angle)
        lines.append(f"rotate: {_name(bound.removesuffix('.orientation').removesuffix('.heading'))}")  # a path's frame
    elif r.kind == "quat":
        lines.append(f"rotate: {{quat: {_bound(r.values)}}}")
    elif r.kind == "euler":
        lines.append(f"rotate: {{euler: {_bound(r.values)}, order: {r.order}}}")
    elif r.kind == "axis":
        lines.append(f"rotate: {{axis: {_bound(r.values)}, angle: {_bound([r.angle])[1:-1]}}}")
    elif r.kind == "angle":
        lines.append(f"rotate: {_bound([r.angle])[1:-1]}")
    if isinstance(j.scale, str) or any(isinstance(v, str) or v != 1.0 for v in j.scale):  # no filled-in default
        lines.append(f"scale: {_bound(j.scale[:dim] if not isinstance(j.scale, str) and dim == 2 else j.scale)}")
    shapes = []
    for s in j.shapes:
        fill = f', fill: "{s.fill}"' if s.fill else ""
        if s.kind == "circle":
            shapes.append(f"{{circle: {_num(s.radius)}" + (f", at: {_list(s.at[:dim])}" if np.any(s.at) else "")
                          + fill + "}")  # fmt: skip
        elif s.kind == "box":
            shapes.append(f"{{box: {_list(s.size[:dim])}, at: {_list(s.at[:dim])}{fill}}}")
        elif len(s.points) == 2 and not fill:
            shapes.append(f"{{line: {_list(s.points[:, :dim])}}}")
        else:
            shapes.append(f"{{polyline: {_list(s.points[:, :dim])}{fill}}}")
    if shapes:
        lines.append("draw: [" + ", ".join(shapes) + "]")
    if j.color != DEFAULT_COLOR:
        lines.append(f'color: "{j.color}"')
    if j.label:
        lines.append(f"label: {_name(j.label)}")
    return lines
