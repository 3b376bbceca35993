"""Turning one ``channels.NAME`` node into a checked channel (scalar, vector or rotation)."""

from __future__ import annotations

import math
import sys
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from .. import rotations as rot
from ..clip import Channel
from ..curves.keyframe_curve import uniform_list
from ..curves.rotation import RotationChannel
from ..curves.rotation_modes import DEFAULT_ROTATION_MODE, ROTATION_MODES
from ..curves.scalar import SCALAR_MODES, ScalarChannel
from ..curves.scalar_modes import DEFAULT_SCALAR_MODE, EASES, KEY_OPTIONS, OPTION_SIDES, SCALAR_MODE_TABLE
from ..curves.timeline import ROTATION_EXTRAPOLATION, SCALAR_EXTRAPOLATION
from ..errors import ClipWarning
from ..rotation_forms import ROTATION_FORM_TABLE, Representation
from . import nodes as N

if TYPE_CHECKING:
    from .key_arrays import KeyArrays

CHANNEL_FIELDS = ("type", "interp", "extrapolate", "keys", "order", "shortest", "ease", "bezier",
                  "tension", "continuity", "bias")  # fmt: skip
SCALAR_KEY_FIELDS = ("t", "v", "interp", *KEY_OPTIONS)
FORM_BY_KEY = {f.key_field: f for f in ROTATION_FORM_TABLE.values()}
ROTATION_FORMS = tuple(FORM_BY_KEY)  # the key fields that hold an orientation
ROTATION_KEY_FIELDS = ("t", "v", *ROTATION_FORMS, "angle", "order", "interp", "ease", "bezier", "in", "out")
ARRAY_KEY_FIELDS = ("t", "v", *ROTATION_FORMS, "angle", "order")  # what keys read as arrays may hold

CHANNEL_TYPES = ("scalar", "vector", "rotation", "path")  # the values of a channel's `type:`


class RotationInfo:
    """What ``animcli check`` needs to know about a rotation channel beyond its curve: the
    keys written as quaternions (``written_index (n,)`` key indices, ``written_quats (n, 4)`` as
    written, w, x, y, z)."""

    __slots__ = ("euler_keyed", "order", "shortest", "written_index", "written_quats")

    def __init__(self, order: str, euler_keyed: bool, shortest: bool, written_index: np.ndarray | None = None,
                 written_quats: np.ndarray | None = None) -> None:  # fmt: skip
        self.order = order
        self.euler_keyed = euler_keyed
        self.shortest = shortest
        self.written_index = np.zeros(0, dtype=np.intp) if written_index is None else written_index
        self.written_quats = np.zeros((0, 4)) if written_quats is None else written_quats


class ParsedChannel:
    """A channel as read, with what ``check`` needs to know of a rotation channel's keys."""

    __slots__ = ("channel", "rotation")

    def __init__(self, channel: Channel, rotation: RotationInfo | None = None) -> None:
        self.channel = channel
        self.rotation = rotation


def _written_euler(rows: np.ndarray, angle_scale: float) -> dict[str, np.ndarray | None]:
    """The written Euler keys ``(K, 3)`` (file units) as ``RotationChannel`` takes them: degrees
    kept as written (turned to radians when a mode asks: no second copy of a long take), radians
    as they are. Both readers build their curves with it, so they give the same samples."""
    if angle_scale == float(np.pi / 180.0):
        return {"euler_keys": None, "euler_degrees": rows}
    return {"euler_keys": rows * angle_scale, "euler_degrees": None}


def _is_path(node: yaml.Node) -> bool:
    """Whether a channel's mapping says ``type: path``."""
    return isinstance(node, yaml.MappingNode) and any(
        isinstance(k, yaml.ScalarNode) and k.value == "type" and isinstance(v, yaml.ScalarNode) and v.value == "path"
        for k, v in node.value
    )


def parse_channel(
    name: str, node: yaml.Node, ctx: N.Ctx, angle_scale: float, warnings: list[ClipWarning]
) -> ParsedChannel:
    """The channel ``name`` from its mapping node, checked with locations (``ClipError``)."""
    where = f"channels.{name}"
    if _is_path(node):
        from .path_node import parse_path  # paths' reader loads only for clips that have one

        return parse_path(name, node, ctx, angle_scale, warnings)
    m = N.mapping(node, ctx, where, CHANNEL_FIELDS)
    if "keys" not in m:
        raise ctx.error(node, where, "missing 'keys'")
    arrays = _key_arrays(m["keys"])
    if arrays is not None:
        fast = _channel_from_arrays(name, m, arrays, ctx, where, angle_scale, warnings)
        if fast is not None:
            return fast
    if isinstance(m["keys"], yaml.MappingNode):
        keys = _columns_to_keys(m["keys"], ctx, f"{where}.keys")
    else:
        keys = N.sequence(m["keys"], ctx, f"{where}.keys")
    if not keys:
        raise ctx.error(m["keys"], f"{where}.keys", "a channel needs at least one key")
    kind = None
    if "type" in m:
        kind = N.choice(m["type"], ctx, f"{where}.type", CHANNEL_TYPES, "channel type")
    if kind is None:
        orientation = any(
            isinstance(k, yaml.MappingNode)
            and any(isinstance(kn, yaml.ScalarNode) and kn.value in ROTATION_FORMS for kn, _ in k.value)
            for k in keys
        )
        kind = "rotation" if orientation else None
    if kind == "rotation":
        return _rotation_channel(name, m, keys, ctx, where, angle_scale, warnings)
    for only in ("order", "shortest", "ease"):
        if only in m:
            raise ctx.error(m[only], f"{where}.{only}", f"'{only}' applies to rotation channels only")
    return ParsedChannel(_scalar_channel(name, m, keys, ctx, where, kind, warnings))


# --- keys read as arrays: the same checks over whole arrays --------------------------------------
# Each returns ``None`` when a key needs the per-key reader (a refused value, a missing option):
# that reader then gives the message, with its location, exactly as for any other clip.


def _key_arrays(node: yaml.Node) -> KeyArrays | None:
    if "animcli.loader.numeric_runs" not in sys.modules:
        return None  # nothing was read as an array (a small clip): no need to import the readers
    from .key_arrays import key_arrays

    return key_arrays(node, ARRAY_KEY_FIELDS)


def _channel_from_arrays(
    name: str,
    m: dict[str, yaml.Node],
    keys: KeyArrays,
    ctx: N.Ctx,
    where: str,
    angle_scale: float,
    warnings: list[ClipWarning],
) -> ParsedChannel | None:
    t = keys.times
    if not len(t) or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        return None
    kind = N.choice(m["type"], ctx, f"{where}.type", CHANNEL_TYPES, "channel type") if "type" in m else None
    if kind == "path":
        return None  # the per-key reader says what a path needs
    forms = [f for f in keys.numbers if f in ROTATION_FORMS]
    if kind == "rotation" or (kind is None and forms):
        return _rotation_from_arrays(name, m, keys, forms, ctx, where, angle_scale, warnings)
    if forms or keys.words or set(keys.numbers) != {"v"}:
        return None
    for only in ("order", "shortest", "ease"):
        if only in m:
            raise ctx.error(m[only], f"{where}.{only}", f"'{only}' applies to rotation channels only")
    v = keys.numbers["v"]
    if v.ndim > 2 or (kind == "vector" and v.ndim != 2) or (kind == "scalar" and v.ndim != 1):
        return None
    if not np.all(np.isfinite(v)):
        return None
    interp, extrapolate, channel_opts = _scalar_settings(m, ctx, where)
    if any(f not in channel_opts for f in SCALAR_MODE_TABLE[interp].required) and len(t) > 1:
        return None
    curve = ScalarChannel(t, v, interp, extrapolate, [channel_opts] * len(t))
    width = v.shape[1] if v.ndim == 2 else 1
    return ParsedChannel(Channel(name, "vector" if v.ndim == 2 else "scalar", curve, width, t, [interp] * len(t)))


def _rotation_from_arrays(
    name: str,
    m: dict[str, yaml.Node],
    keys: KeyArrays,
    forms: list[str],
    ctx: N.Ctx,
    where: str,
    angle_scale: float,
    warnings: list[ClipWarning],
) -> ParsedChannel | None:
    fields = set(keys.numbers)
    if "v" in fields:
        if forms:
            return None
        forms = ["v"]
    if len(forms) != 1:
        return None
    field = forms[0]
    form = FORM_BY_KEY["quat" if field == "v" else field]
    if fields - {field, "angle"} or ("angle" in fields) != (form.name == "axis-angle"):
        return None
    interp, extrapolate, channel_order, shortest, channel_ease, channel_css = _rotation_settings(m, ctx, where)
    order = ""
    if form.ordered:
        node = keys.words.get("order")
        order = channel_order if node is None else str(node.value)
        if order not in rot.EULER_ORDERS:
            return None
    elif keys.words:
        return None
    k = len(keys.times)
    written = keys.numbers[field].reshape(k, -1)
    if form.name == "axis-angle":
        written = np.concatenate((written, keys.numbers["angle"].reshape(k, 1)), axis=1)
    if written.shape[1] != form.width or (channel_ease == "cubic-bezier" and channel_css is None and k > 1):
        return None
    clean, needs = form.checked_rows(written)
    for i in np.flatnonzero(needs).tolist():
        try:
            row, note = form.checked(written[i].tolist())
        except ValueError:
            return None
        clean[i] = row
        if note:
            node = keys.field_node(field, i)
            warnings.append(ClipWarning(note, ctx.file, *_mark(node), f"{where}.keys[{i}].{field}", _note_code(note)))
    info = RotationInfo(channel_order, form.continuity == "euler", shortest)
    mask = np.array(form.angle_mask)
    numbers = np.where(mask, clean * angle_scale, clean) if mask.any() else clean
    qa = Representation(form.name, order).to_quat(numbers, 1.0)
    if form.continuity == "sign":
        info.written_index, info.written_quats = np.arange(k), qa
    if not shortest:
        for i in (np.flatnonzero(np.einsum("ij,ij->i", qa[1:], qa[:-1]) < 0) + 1).tolist():
            warnings.append(ClipWarning(
                "more than 180 degrees from the previous key; with 'shortest: false' it turns the long way",
                ctx.file, *_mark(keys.key_node(i)), f"{where}.keys[{i}]", "long-way"))  # fmt: skip
    euler_rows = written if form.ordered and order == channel_order else np.full((k, 3), np.nan)
    options = [{"bezier": channel_css}] * k if channel_css is not None else None
    # quaternions made from Euler angles are unit already
    curve = RotationChannel(keys.times, qa, interp, extrapolate, shortest, uniform_list(channel_ease, k), channel_order,
                            options=options, unit=form.ordered, **_written_euler(euler_rows, angle_scale))  # fmt: skip
    angles = euler_rows if info.euler_keyed else None
    channel = Channel(name, "rotation", curve, 4, keys.times, curve.modes, angles)
    return ParsedChannel(channel, info)


def _columns_to_keys(node: yaml.MappingNode, ctx: N.Ctx, where: str) -> list[yaml.Node]:
    """The columnar key form ``{t: [...], v: [...], interp: [...], ...}`` as one mapping key per
    entry, built from the columns' own item nodes, so every check and every error location is the
    mapping form's (a bad number is reported at its own line and column). Every column has one
    entry per time; ``null`` in an option column means the key has none; an ``order:`` that is not
    a list applies to every key."""
    columns = N.mapping(node, ctx, where)
    if "t" not in columns:
        raise ctx.error(node, where, "columnar keys need a 't' list of times")
    times = N.sequence(columns["t"], ctx, f"{where}.t")
    lists: list[tuple[yaml.Node, list[yaml.Node] | None, yaml.Node]] = []
    for name, col in columns.items():
        name_node = N.key_node(node, name)
        if name == "order" and not isinstance(col, yaml.SequenceNode):
            lists.append((name_node, None, col))  # one written order for every key
            continue
        items = N.sequence(col, ctx, f"{where}.{name}")
        if len(items) != len(times):
            raise ctx.error(col, f"{where}.{name}", f"'{name}' has {len(items)} entries and 't' has {len(times)}; "
                            "columns have one entry per key")  # fmt: skip
        lists.append((name_node, items, col))
    keys: list[yaml.Node] = []
    for i, t in enumerate(times):
        pairs = []
        for name_node, items, col in lists:
            value = col if items is None else items[i]
            if items is not None and name_node.value not in ("t", "v") and N.is_null(value):
                continue  # this key has no such option
            pairs.append((name_node, value))
        keys.append(yaml.MappingNode("tag:yaml.org,2002:map", pairs, t.start_mark, t.end_mark))
    return keys


def _key_time(node: yaml.Node, ctx: N.Ctx, where: str, prev: float | None) -> float:
    t = N.number(node, ctx, where)
    if prev is not None and not t > prev:
        raise ctx.error(node, where, f"key times must increase ({t:g} after {prev:g})")
    return t


def _split_key(
    key: yaml.Node, ctx: N.Ctx, where: str, fields: tuple[str, ...]
) -> tuple[yaml.Node, yaml.Node | None, dict[str, yaml.Node]]:
    """``(t node, value node or None, other fields)`` of a ``[t, v]`` or mapping key."""
    if isinstance(key, yaml.SequenceNode):
        if len(key.value) != 2:
            raise ctx.error(key, where, f"a key is [t, value], found a list of {len(key.value)}")
        return key.value[0], key.value[1], {}
    if isinstance(key, yaml.MappingNode):
        km = N.mapping(key, ctx, where, fields)
        if "t" not in km:
            raise ctx.error(key, where, "missing 't'")
        t = km.pop("t")
        return t, km.pop("v", None), km
    raise ctx.error(key, where, f"a key is [t, value] or a mapping with t, found {N.describe(key)}")


# --- scalar and vector ---------------------------------------------------------------------


def _value(node: yaml.Node, ctx: N.Ctx, where: str) -> float | list[float]:
    if isinstance(node, yaml.SequenceNode):
        if not node.value:
            raise ctx.error(node, where, "a vector value needs at least one component")
        return N.numbers(node, ctx, where)
    return N.number(node, ctx, where)


def _scalar_channel(
    name: str,
    m: dict[str, yaml.Node],
    keys: list[yaml.Node],
    ctx: N.Ctx,
    where: str,
    kind: str | None,
    warnings: list[ClipWarning],
) -> Channel:
    default_interp, extrapolate, channel_opts = _scalar_settings(m, ctx, where)
    times: list[float] = []
    values: list[Any] = []
    modes: list[str] = []
    raw_opts: list[dict[str, yaml.Node]] = []
    dim: int | None = None
    prev: float | None = None
    for i, key in enumerate(keys):
        kw = f"{where}.keys[{i}]"
        tn, vn, extra = _split_key(key, ctx, kw, SCALAR_KEY_FIELDS)
        t = _key_time(tn, ctx, f"{kw}.t" if isinstance(key, yaml.MappingNode) else f"{kw}[0]", prev)
        prev = t
        if vn is None:
            raise ctx.error(key, kw, "missing 'v'")
        vw = f"{kw}.v" if isinstance(key, yaml.MappingNode) else f"{kw}[1]"
        v = _value(vn, ctx, vw)
        this_dim = len(v) if isinstance(v, list) else 0
        if dim is None:
            dim = this_dim
            if kind == "vector" and dim == 0:
                raise ctx.error(vn, vw, "a vector channel needs list values")
            if kind == "scalar" and dim > 0:
                raise ctx.error(vn, vw, "a scalar channel needs number values")
        elif this_dim != dim:
            expect = f"a list of {dim}" if dim else "a number"
            raise ctx.error(vn, vw, f"expected {expect} like the first key, found {N.describe(vn)}")
        mode = default_interp
        if "interp" in extra:
            mode = N.choice(extra.pop("interp"), ctx, f"{kw}.interp", SCALAR_MODES, "interpolation mode")
        times.append(t)
        values.append(v)
        modes.append(mode)
        raw_opts.append(extra)
    assert dim is not None
    width = max(dim, 1)
    options = [_scalar_options(i, raw_opts, modes, channel_opts, ctx, f"{where}.keys[{i}]", width, dim > 0, warnings)
               for i in range(len(keys))]  # fmt: skip
    _note_end_tangents([i for i, f in ((0, "in"), (len(keys) - 1, "out")) if f in raw_opts[i]], len(keys),
                       extrapolate == "linear", keys, ctx, where, warnings)  # fmt: skip
    curve = ScalarChannel(np.array(times), np.array(values, dtype=np.float64), modes, extrapolate, options)
    return Channel(name, "vector" if dim else "scalar", curve, width, np.array(times), modes)


def _note_end_tangents(ends: list[int], count: int, linear: bool, keys: Any, ctx: N.Ctx, where: str,
                       warnings: list[ClipWarning]) -> None:  # fmt: skip
    """One note (level info) when the first key has an ``in`` or the last an ``out``: no segment
    uses them, so they are kept and ignored (under ``extrapolate: linear``, they set the slope)."""
    if not ends or count < 2:
        return
    names = " and ".join(f"keys[{i}].{'in' if i == 0 else 'out'}" for i in ends)
    use = "they set the slope beyond the ends (extrapolate: linear)" if linear else "they are kept and ignored"
    node = keys[ends[0]] if isinstance(keys, list) else None
    line, col = _mark(node) if node is not None else (None, None)
    warnings.append(ClipWarning(f"{names}: no segment uses an end key's outer tangent; {use}", ctx.file, line, col,
                                where, "end-tangent", "info"))  # fmt: skip


def _scalar_settings(m: dict[str, yaml.Node], ctx: N.Ctx, where: str) -> tuple[str, str, dict[str, Any]]:
    """A scalar channel's own mode, extrapolation and options (``tension``, ``bezier``, ...)."""
    default_interp = DEFAULT_SCALAR_MODE
    if "interp" in m:
        default_interp = N.choice(m["interp"], ctx, f"{where}.interp", SCALAR_MODES, "interpolation mode")
    extrapolate = "constant"
    if "extrapolate" in m:
        extrapolate = N.choice(m["extrapolate"], ctx, f"{where}.extrapolate", SCALAR_EXTRAPOLATION, "extrapolation")
    channel_opts: dict[str, Any] = {}
    for f in ("tension", "continuity", "bias"):
        if f in m:
            channel_opts[f] = N.number(m[f], ctx, f"{where}.{f}")
    if "bezier" in m:
        channel_opts["bezier"] = _css(m["bezier"], ctx, f"{where}.bezier")
    return default_interp, extrapolate, channel_opts


def _css(node: yaml.Node, ctx: N.Ctx, where: str) -> list[float]:
    x1, y1, x2, y2 = N.numbers(node, ctx, where, 4)
    if not (0 <= x1 <= 1 and 0 <= x2 <= 1):
        raise ctx.error(node, where, f"cubic-bezier x1 and x2 must lie in [0, 1], found {x1:g} and {x2:g}")
    return [x1, y1, x2, y2]


def _slope(node: yaml.Node, ctx: N.Ctx, where: str, width: int, dim_is_vector: bool) -> Any:
    if dim_is_vector:
        return N.numbers(node, ctx, where, width)
    return N.number(node, ctx, where)


def _handle(node: yaml.Node, ctx: N.Ctx, where: str, width: int, vector: bool, incoming: bool) -> tuple[float, Any]:
    items = N.sequence(node, ctx, where)
    if len(items) != 2:
        raise ctx.error(node, where, "a bezier handle is [dt, dv]")
    dt = N.number(items[0], ctx, f"{where}[0]")
    dv = _slope(items[1], ctx, f"{where}[1]", width, vector)
    if incoming and dt > 0:
        raise ctx.error(items[0], f"{where}[0]", f"an 'in' handle points back in time (dt <= 0), found {dt:g}")
    if not incoming and dt < 0:
        raise ctx.error(items[0], f"{where}[0]", f"an 'out' handle points forward in time (dt >= 0), found {dt:g}")
    return dt, dv


def _scalar_options(
    i: int,
    raw: list[dict[str, yaml.Node]],
    modes: list[str],
    channel_opts: dict[str, Any],
    ctx: N.Ctx,
    kw: str,
    width: int,
    vector: bool,
    warnings: list[ClipWarning],
) -> dict[str, Any]:
    """Key ``i``'s options, each read by the kind the governing mode's table entry gives it: a
    key's ``out`` (and ``bezier``) belongs to the segment leaving it, its ``in`` to the one
    arriving, the others to either. An option no governing mode takes is refused."""
    opts: dict[str, Any] = dict(channel_opts)
    extra = raw[i]
    arriving = modes[i - 1] if i > 0 else None
    leaving = modes[i] if i < len(modes) - 1 else None
    for f, node in extra.items():
        side = OPTION_SIDES.get(f)
        candidates = [leaving] if side == "leaving" else [arriving] if side == "arriving" else [arriving, leaving]
        governing = [m for m in candidates if m is not None and f in SCALAR_MODE_TABLE[m].options]
        end = (f == "in" and arriving is None) or (f == "out" and leaving is None)
        if not governing and end:
            # the first key's in, the last key's out: no segment uses them (exporters write them on
            # every key); kept, read as the segment on the other side reads its own, and under
            # extrapolate: linear they set the slope beyond the key, as Blender's end handles do
            other = leaving if f == "in" else arriving
            governing = [other] if other is not None and f in SCALAR_MODE_TABLE[other].options else []
        if not governing:
            raise ctx.error(node, f"{kw}.{f}", _not_taken(f, side, arriving, leaving))
        kind = SCALAR_MODE_TABLE[governing[0]].options[f]
        opts[f] = _option_value(kind, node, ctx, f"{kw}.{f}", width, vector, incoming=(f == "in"))
    if leaving is not None:
        for f in SCALAR_MODE_TABLE[leaving].required:
            if f not in opts:
                raise ctx.error(None, kw, f"{leaving} needs '{f}' on the key or the channel")
    return opts


def _option_value(kind: str, node: yaml.Node, ctx: N.Ctx, where: str, width: int, vector: bool,
                  incoming: bool) -> Any:  # fmt: skip
    if kind == "slope":
        return _slope(node, ctx, where, width, vector)
    if kind == "handle":
        return _handle(node, ctx, where, width, vector, incoming)
    if kind == "css":
        return _css(node, ctx, where)
    return N.number(node, ctx, where)


def _not_taken(f: str, side: str | None, arriving: str | None, leaving: str | None) -> str:
    takers = [n for n, m in SCALAR_MODE_TABLE.items() if f in m.options]
    if side is not None:
        seg = leaving if side == "leaving" else arriving
        where = f"the segment {side} this key is {seg}" if seg else f"no segment is {side} this key"
        where = where.replace("arriving this", "arriving at this")
    else:
        around = " and ".join(f"{m} {s}" for m, s in ((arriving, "arriving"), (leaving, "leaving")) if m)
        where = f"the segments here are {around or 'none'}"
    return f"'{f}' is an option of {', '.join(takers)} segments, and {where}"


# --- rotations -----------------------------------------------------------------------------


def _rotation_channel(
    name: str,
    m: dict[str, yaml.Node],
    keys: list[yaml.Node],
    ctx: N.Ctx,
    where: str,
    angle_scale: float,
    warnings: list[ClipWarning],
) -> ParsedChannel:
    interp, extrapolate, order, shortest, channel_ease, channel_css = _rotation_settings(m, ctx, where)

    times: list[float] = []
    key_forms: list[tuple[str, str]] = []
    key_numbers: list[list[float]] = []
    euler_rows: list[list[float]] = []
    modes: list[str] = []
    eases: list[str | None] = []
    options: list[dict[str, Any]] = []
    info = RotationInfo(order, False, shortest)
    prev: float | None = None
    for i, key in enumerate(keys):
        kw = f"{where}.keys[{i}]"
        tn, vn, extra = _split_key(key, ctx, kw, ROTATION_KEY_FIELDS)
        t = _key_time(tn, ctx, f"{kw}.t" if isinstance(key, yaml.MappingNode) else f"{kw}[0]", prev)
        prev = t
        if vn is not None:
            extra["quat"] = vn
        form, values, euler = _orientation(key, extra, ctx, kw, order, angle_scale, warnings, info, i)
        mode = (
            N.choice(extra["interp"], ctx, f"{kw}.interp", ROTATION_MODES, "rotation interpolation mode")
            if "interp" in extra
            else interp
        )
        e = N.choice(extra["ease"], ctx, f"{kw}.ease", EASES, "easing") if "ease" in extra else channel_ease
        css = _css(extra["bezier"], ctx, f"{kw}.bezier") if "bezier" in extra else channel_css
        if e == "cubic-bezier" and css is None and i < len(keys) - 1:
            raise ctx.error(key, kw, "ease: cubic-bezier needs 'bezier: [x1, y1, x2, y2]' on the key or the channel")
        opts: dict[str, Any] = {"bezier": css} if css is not None else {}
        for side in ("in", "out"):
            if side in extra:
                opts[side] = N.numbers(extra[side], ctx, f"{kw}.{side}", 4)
        times.append(t)
        key_forms.append(form)
        key_numbers.append(values)
        euler_rows.append(euler)
        modes.append(mode)
        eases.append(e)
        options.append(opts)
    for i, o in enumerate(options):
        for side, seg in (("in", modes[i - 1] if i > 0 else None), ("out", modes[i] if i < len(modes) - 1 else None)):
            if seg is None and len(modes) > 1:  # an end key's outer tangent: kept and unused, beside hermite
                seg = modes[0] if side == "in" else modes[-2]
            if side in o and seg != "hermite":
                where_ = f"{where}.keys[{i}].{side}"
                node = N.mapping(keys[i], ctx, where_)[side]
                raise ctx.error(node, where_, f"'{side}' (a quaternion tangent, w, x, y, z per second) is an option of "
                                f"hermite segments, and the segment {'arriving at' if side == 'in' else 'leaving'} "
                                f"this key is {seg or 'none'}")  # fmt: skip
    _note_end_tangents([i for i, f in ((0, "in"), (len(keys) - 1, "out")) if f in options[i]], len(keys), False,
                       keys, ctx, where, warnings)  # fmt: skip
    qa = _to_quats(key_forms, key_numbers)
    # the keys written as quaternions, with their written signs, for check's sign-flip warnings
    info.written_index = np.array([i for i, (f, _) in enumerate(key_forms)
                                   if ROTATION_FORM_TABLE[f].continuity == "sign"], dtype=np.intp)  # fmt: skip
    info.written_quats = qa[info.written_index]
    if not shortest:
        for i in range(1, len(qa)):
            if float(np.dot(qa[i - 1], qa[i])) < 0:
                warnings.append(ClipWarning(
                    "more than 180 degrees from the previous key; with 'shortest: false' it turns the long way",
                    ctx.file, *_mark(keys[i]), f"{where}.keys[{i}]", "long-way"))  # fmt: skip
    rows = np.array(euler_rows)
    unit = all(ROTATION_FORM_TABLE[f].ordered for f, _ in key_forms)
    curve = RotationChannel(np.array(times), qa, modes, extrapolate, shortest, eases, order, options=options,
                            unit=unit, **_written_euler(rows, angle_scale))  # fmt: skip
    written = rows if info.euler_keyed else None
    channel = Channel(name, "rotation", curve, 4, np.array(times), modes, written)
    return ParsedChannel(channel, info)


def _rotation_settings(
    m: dict[str, yaml.Node], ctx: N.Ctx, where: str
) -> tuple[str, str, str, bool, str | None, list[float] | None]:
    """A rotation channel's own mode, extrapolation, Euler order, ``shortest``, ease and bezier."""
    for f in ("tension", "continuity", "bias"):
        if f in m:
            raise ctx.error(m[f], f"{where}.{f}", f"'{f}' applies to scalar tcb channels only")
    interp = DEFAULT_ROTATION_MODE
    if "interp" in m:
        interp = N.choice(m["interp"], ctx, f"{where}.interp", ROTATION_MODES, "rotation interpolation mode")
    extrapolate = "constant"
    if "extrapolate" in m:
        extrapolate = N.choice(m["extrapolate"], ctx, f"{where}.extrapolate", ROTATION_EXTRAPOLATION,
                               "rotation extrapolation")  # fmt: skip
    order = "ZYX"
    if "order" in m:
        order = N.choice(m["order"], ctx, f"{where}.order", rot.EULER_ORDERS, "Euler order")
    shortest = N.boolean(m["shortest"], ctx, f"{where}.shortest") if "shortest" in m else True
    channel_ease = N.choice(m["ease"], ctx, f"{where}.ease", EASES, "easing") if "ease" in m else None
    channel_css = _css(m["bezier"], ctx, f"{where}.bezier") if "bezier" in m else None
    return interp, extrapolate, order, shortest, channel_ease, channel_css


def _note_code(note: str) -> str:
    """The code of an input rule's note: a quaternion renormalised or a matrix projected."""
    return "projected" if "project" in note else "renormalised"


def _mark(node: yaml.Node) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


def _orientation(
    key: yaml.Node,
    extra: dict[str, yaml.Node],
    ctx: N.Ctx,
    kw: str,
    channel_order: str,
    scale: float,
    warnings: list[ClipWarning],
    info: RotationInfo,
    index: int,
) -> tuple[tuple[str, str], list[float], list[float]]:
    """The key's orientation as ``((form, order), numbers, euler)``, checked here and turned into
    quaternions for all keys at once by ``_to_quats``. ``euler`` holds the written angles (file
    units) when the key is written as Euler angles in the channel's order (NaN otherwise)."""
    fields = [f for f in ROTATION_FORMS if f in extra]
    if "angle" in extra and "axis" not in extra:
        raise ctx.error(extra["angle"], f"{kw}.angle", "'angle' goes with 'axis'")
    if len(fields) != 1:
        msg = (
            "needs an orientation: one of " + ", ".join(ROTATION_FORMS)
            if not fields
            else f"has more than one orientation ({', '.join(fields)}); keep one"
        )
        raise ctx.error(key, kw, msg)
    field = fields[0]
    form = FORM_BY_KEY[field]
    node = extra[field]
    fw = f"{kw}.{field}"
    nan = [math.nan] * 3
    if "order" in extra and not form.ordered:
        raise ctx.error(extra["order"], f"{kw}.order", "'order' goes with 'euler'")
    order = ""
    if form.ordered:
        order = N.choice(extra["order"], ctx, f"{kw}.order", rot.EULER_ORDERS, "Euler order") if "order" in extra \
            else channel_order  # fmt: skip
    # the numbers as written (file units), laid out as the form's row
    if form.name == "matrix":
        rows = N.sequence(node, ctx, fw)
        if len(rows) != 3:
            raise ctx.error(node, fw, f"a matrix is 3 rows of 3 numbers, found {len(rows)} rows")
        written = [x for j, r in enumerate(rows) for x in N.numbers(r, ctx, f"{fw}[{j}]", 3)]
    elif form.name == "axis-angle":
        if "angle" not in extra:
            raise ctx.error(node, fw, "'axis' needs an 'angle'")
        written = [*N.numbers(node, ctx, fw, 3), N.number(extra["angle"], ctx, f"{kw}.angle")]
    else:
        written = N.numbers(node, ctx, fw, form.width)
    try:
        clean, note = form.checked(written)
    except ValueError as exc:
        raise ctx.error(node, fw, str(exc)) from None
    if note:
        warnings.append(ClipWarning(note, ctx.file, *_mark(node), fw, _note_code(note)))
    numbers = [x * scale if a else x for x, a in zip(clean, form.angle_mask, strict=True)]
    if form.continuity == "euler":
        info.euler_keyed = True
    euler = written if form.ordered and order == channel_order else nan
    return (form.name, order), numbers, euler


def _to_quats(forms: list[tuple[str, str]], numbers: list[list[float]]) -> np.ndarray:
    """Unit quaternions ``(K, 4)`` for keys given as ``(form, order)`` and their numbers (angles
    in radians), converted form by form in whole arrays."""
    out = np.empty((len(forms), 4))
    groups: dict[tuple[str, str], list[int]] = {}
    for k, f in enumerate(forms):
        groups.setdefault(f, []).append(k)
    for (form, order), rows in groups.items():
        v = np.array([numbers[k] for k in rows], dtype=np.float64)
        out[rows] = Representation(form, order).to_quat(v, 1.0)
    return out
