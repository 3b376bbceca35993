"""A clip written as a glTF 2.0 animation (``animcli export``): exact where the format allows,
baked to LINEAR keys within stated bounds elsewhere.

The skeleton becomes the node hierarchy (a 2D skeleton lies in the XY plane, its angles about +Z);
without one, each rotation or 3-vector channel drives a node of its own name. A channel is
written **exactly** when its curve is one glTF plays: ``step`` → STEP; scalar/vector ``linear`` →
LINEAR; rotation ``slerp``/``axis-angle`` → LINEAR (segments of half a turn or more split in
two); cubic modes with per-key slopes (catmull-rom, hermite, tcb, natural, pchip, akima) and
rotation ``hermite`` → CUBICSPLINE with their exact slopes. Anything else (easings, Bezier
handles, other rotation modes, 2D angles, extrapolation) is **baked**: sampled finely and
reduced to LINEAR keys until no sample is further than ``max_error`` (value units) or
``max_angle`` (degrees) from the curve.
"""

from __future__ import annotations

import base64
import json
import struct
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot
from ..clip import Z_UP_TO_Y_UP, Z_UP_TO_Y_UP_Q, Clip
from ..curves.rotation import RotationChannel
from ..curves.scalar import ScalarChannel
from ..curves.scalar_modes import SCALAR_MODE_TABLE
from ..errors import ClipError, LimitError, counted
from ..skeleton import Joint, rotation_quats

Array = NDArray[np.float64]
BAKE_RATE = 240.0  # samples per second of a baked channel's fine grid (at least 16 per segment)
MAX_BAKE_SAMPLES = 5_000_000  # samples of one baked track's grid (a 5.8-hour clip at BAKE_RATE)
BAKE_ROUNDS = 6  # rounds of adding times where the check between grid samples shows an excess
LINEAR_ROTATIONS = ("slerp", "axis-angle")


@dataclass
class Track:
    """One glTF channel: a node's ``path`` with keys ``times (K,)``, ``values (K, D)`` (rotations
    x, y, z, w) and, for CUBICSPLINE, ``tangents`` (in, out) of the same shape."""

    node: int
    path: str
    interpolation: str
    times: Array
    values: Array
    tangents: tuple[Array, Array] | None
    report: str


def needs_y_up(clip: Clip, up: str) -> bool:
    """Whether writing ``clip`` to a y-up format (glTF, BVH) turns it at its roots: a 3D clip that is
    z up, unless ``up`` is ``keep`` (a 2D skeleton lies in the XY plane, y already up)."""
    dim = clip.skeleton.dim if clip.skeleton is not None else 3
    return up != "keep" and clip.up == "z" and dim == 3


def export(clip: Clip, max_error: float = 1e-4, max_angle: float = 0.01, up: str = "y",
           meshes: bool = True) -> tuple[dict[str, Any], bytes, list[str]]:  # fmt: skip
    """The glTF JSON (without its buffer's uri), the binary buffer, and one report line per channel.
    With ``meshes``, the skeleton's ``draw:`` shapes are meshes on their joints' nodes
    (:mod:`.gltf_meshes`), so a viewer shows the figure.
    glTF is y up: a z-up 3D clip is turned -90° about x at its roots (each root node's translation
    and rotation, static or keyed, premultiplied), unless ``up="keep"``; a y-up clip is untouched."""
    nodes, tracks, unused = _nodes_and_tracks(clip, max_error, max_angle)
    if needs_y_up(clip, up):
        _turn_roots(nodes, tracks)
    if not nodes or not tracks:
        what = f"no channel of it drives a node ({', '.join(unused)})" if unused else "no channel of it moves a node"
        raise ClipError(f"nothing to export: {what}; give the clip a skeleton bound to its channels, or rotation "
                        "channels", file=clip.source)  # fmt: skip
    for tr in tracks:
        arrays = [tr.times, tr.values, *(tr.tangents or ())]
        if not all(np.all(np.isfinite(a)) for a in arrays):
            raise ClipError(f"cannot export {tr.report.split(':', 1)[0]}: its samples are not finite (NaN or "
                            "infinity), which glTF cannot hold", file=clip.source)  # fmt: skip
    blob = bytearray()
    views: list[dict[str, Any]] = []
    accessors: list[dict[str, Any]] = []

    def add(array: Array, kind: str, bounds: bool = False, target: int | None = None) -> int:
        data = np.ascontiguousarray(array, dtype="<f4")
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": data.nbytes})
        if target is not None:
            views[-1]["target"] = target
        blob.extend(data.tobytes())
        acc: dict[str, Any] = {"bufferView": len(views) - 1, "componentType": 5126, "count": len(data), "type": kind}
        if bounds:
            flat = data.reshape(len(data), -1)
            acc["min"], acc["max"] = flat.min(axis=0).tolist(), flat.max(axis=0).tolist()
        accessors.append(acc)
        return len(accessors) - 1

    samplers, channels = [], []
    for tr in tracks:
        kind = {1: "SCALAR", 3: "VEC3", 4: "VEC4"}[tr.values.shape[1]] if tr.path != "weights" else "SCALAR"
        out = tr.values if tr.tangents is None else np.stack((tr.tangents[0], tr.values, tr.tangents[1]), axis=1)
        out = out.reshape(-1, tr.values.shape[1])
        if tr.path == "weights":
            out = out.reshape(-1, 1)
        samplers.append({"input": add(tr.times, "SCALAR", bounds=True), "output": add(out, kind),
                         "interpolation": tr.interpolation})  # fmt: skip
        channels.append({"sampler": len(samplers) - 1, "target": {"node": tr.node, "path": tr.path}})
    roots = [i for i, n in enumerate(nodes) if not n.pop("_child", False)]
    doc: dict[str, Any] = {
        "asset": {"version": "2.0", "generator": "animcli"},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": nodes,
        "animations": [{"name": clip.name or "animation", "samplers": samplers, "channels": channels}],
        "buffers": [{"byteLength": len(blob)}],
        "bufferViews": views,
        "accessors": accessors,
    }
    if meshes:
        from .gltf_meshes import add_meshes

        add_meshes(doc, clip, add)
    doc["buffers"][0]["byteLength"] = len(blob)
    report = [tr.report for tr in tracks]
    if unused:
        report.append(f"warning: not exported, no node to drive: {', '.join(unused)}")
    return doc, bytes(blob), report


def _turn_roots(nodes: list[dict[str, Any]], tracks: list[Track]) -> None:
    """Premultiply every root node's translation and rotation by the z-up to y-up turn ``C``:
    ``C·T·R·S = T'·R'·S`` with ``T' = C t`` and ``R' = C R`` (tangents alike, both being linear)."""
    roots = {i for i, n in enumerate(nodes) if not n.get("_child")}
    for i in roots:
        node = nodes[i]
        if "translation" in node:
            node["translation"] = (Z_UP_TO_Y_UP @ np.asarray(node["translation"])).tolist()
        r = np.asarray(node.get("rotation", [0.0, 0.0, 0.0, 1.0]))[[3, 0, 1, 2]]
        node["rotation"] = rot.quat_multiply(Z_UP_TO_Y_UP_Q, r)[[1, 2, 3, 0]].tolist()
    for k, tr in enumerate(tracks):
        if tr.node not in roots or tr.path not in ("translation", "rotation"):
            continue
        if tr.path == "translation":
            turn = lambda v: v @ Z_UP_TO_Y_UP.T  # noqa: E731
        else:
            turn = lambda v: rot.quat_multiply(Z_UP_TO_Y_UP_Q, v[:, [3, 0, 1, 2]])[:, [1, 2, 3, 0]]  # noqa: E731
        tangents = None if tr.tangents is None else (turn(tr.tangents[0]), turn(tr.tangents[1]))
        tracks[k] = Track(tr.node, tr.path, tr.interpolation, tr.times, turn(tr.values), tangents, tr.report)
    for i in roots:  # a keyed rotation replaces the node's own: the static turn is in its keys
        if any(tr.node == i and tr.path == "rotation" for tr in tracks):
            nodes[i].pop("rotation", None)


def write(clip: Clip, path: str, max_error: float = 1e-4, max_angle: float = 0.01, up: str = "y",
          meshes: bool = True) -> tuple[bytes, list[str]]:  # fmt: skip
    """The bytes of ``path`` (``.glb`` binary, else ``.gltf`` with the buffer as a data URI) and the
    report; ``up``: ``y`` (glTF's convention: a z-up clip turned at its roots) or ``keep``;
    ``meshes``: the draw shapes as meshes (``False``: bare nodes)."""
    doc, blob, report = export(clip, max_error, max_angle, up, meshes)
    try:
        json.dumps(doc, allow_nan=False)
    except ValueError:
        raise ClipError("cannot export: a node's value is not finite (NaN or infinity), which glTF cannot hold",
                        file=clip.source) from None  # fmt: skip
    while len(blob) % 4:
        blob += b"\x00"
    if path.lower().endswith(".glb"):
        text = json.dumps(doc, separators=(",", ":")).encode()
        text += b" " * (-len(text) % 4)
        body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942) + blob
        return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body, report
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    return (json.dumps(doc, indent=1) + "\n").encode(), report


# --- what drives what ------------------------------------------------------------------------


def _nodes_and_tracks(clip: Clip, max_error: float, max_angle: float) -> tuple[list[dict[str, Any]], list[Track],
                                                                              list[str]]:  # fmt: skip
    nodes: list[dict[str, Any]] = []
    tracks: list[Track] = []
    used: set[str] = set()
    sk = clip.skeleton
    if sk is not None:
        for i, j in enumerate(sk.joints):
            node: dict[str, Any] = {"name": j.name}
            if j.parent >= 0:
                nodes[j.parent].setdefault("children", []).append(i)
                node["_child"] = True
            nodes.append(node)
            tracks += _joint_tracks(clip, i, j, sk.dim, node, used, max_error, max_angle)
    else:
        for name, ch in clip.channels.items():
            if ch.kind == "rotation":
                nodes.append({"name": name})
                tracks.append(_rotation_track(clip, len(nodes) - 1, name, ch.curve, max_angle))  # type: ignore[arg-type]
                used.add(name)
            elif ch.kind == "vector" and ch.dim == 3:
                nodes.append({"name": name})
                tracks.append(_vector_track(clip, len(nodes) - 1, "translation", name, ch.curve, max_error))  # type: ignore[arg-type]
                used.add(name)
            elif ch.kind == "path":  # a node that travels it (and turns with its frame)
                nodes.append({"name": name})
                tracks.append(_bake(clip, len(nodes) - 1, "translation", name, _path_positions(ch.curve, "translation"),
                                    max_error, False))  # fmt: skip
                if getattr(ch.curve, "orient", "none") != "none":
                    frame = _path_frame(clip, f"{name}.orientation")
                    tracks.append(_bake(clip, len(nodes) - 1, "rotation", name, frame, max_angle, True))
                used.add(name)
    unused = [n for n in clip.channels if n not in used]
    return nodes, tracks, unused


def _joint_tracks(clip: Clip, i: int, j: Joint, dim: int, node: dict[str, Any], used: set[str], max_error: float,
                  max_angle: float) -> list[Track]:  # fmt: skip
    out: list[Track] = []
    scale = np.pi / 180 if clip.units == "degrees" else 1.0
    for part, path in ((j.translate, "translation"), (j.scale, "scale")):
        if isinstance(part, str) and clip.channels[part].kind == "path":
            out.append(_bake(clip, i, path, part, _path_positions(clip.channels[part].curve, path), max_error, False))
            used.add(part)
        elif isinstance(part, str):
            ch = clip.channels[part]
            values = ch.curve
            out.append(_vector_track(clip, i, path, part, values, max_error, pad=dim == 2))  # type: ignore[arg-type]
            used.add(part)
        elif any(isinstance(v, str) for v in part):
            out.append(_baked_vector(clip, i, path, part, max_error))
            used.update(v for v in part if isinstance(v, str))
        else:
            v = [float(x) for x in part]
            v = v * 3 if len(v) == 1 else v + [0.0 if path == "translation" else 1.0] * (3 - len(v))
            if v != ([0.0] * 3 if path == "translation" else [1.0] * 3):
                node[path] = v
    r = j.rotate
    if r.kind == "channel" and r.channel not in clip.channels:  # a path's frame (NAME.orientation)
        base = r.channel.rpartition(".")[0]
        out.append(_bake(clip, i, "rotation", base, _path_frame(clip, r.channel), max_angle, True))
        used.add(base)
    elif r.kind == "channel":
        out.append(_rotation_track(clip, i, r.channel, clip.channels[r.channel].curve, max_angle))  # type: ignore[arg-type]
        used.add(r.channel)
    elif r.kind != "none":
        names = [v for v in [*r.values, r.angle] if isinstance(v, str)]
        if names:
            out.append(_baked_joint_rotation(clip, i, j, max_angle, scale))
            used.update(n.rpartition(".")[0] if n not in clip.channels else n for n in names)
        else:
            q = _constant_rotation(j, scale)
            if not np.allclose(q, [1, 0, 0, 0], atol=0, rtol=0):
                node["rotation"] = q[[1, 2, 3, 0]].tolist()
    return out


def _path_positions(curve: Any, path: str) -> Any:
    """A baking sampler of a path channel's positions as a node's ``(M, 3)`` translation."""
    return lambda t: _three(curve.sample(t), path)


def _path_frame(clip: Clip, bound: str) -> Any:
    """A baking sampler of a path's frame (``NAME.orientation``), sign-continuous."""
    return lambda t: rot.quat_shortest_path(clip.sample(t, [bound])[bound])


def _constant_rotation(j: Joint, scale: float) -> Array:
    return rotation_quats(j.rotate, {}, 1, scale)[0]


# --- exact tracks, or baked ones --------------------------------------------------------------


def _vector_track(clip: Clip, node: int, path: str, name: str, curve: ScalarChannel, max_error: float,
                  pad: bool = False) -> Track:  # fmt: skip
    modes = curve.modes[:-1] or curve.modes
    families = {SCALAR_MODE_TABLE[m].family for m in modes}
    width = curve.values.shape[1]
    if width not in (1, 3) and not pad:
        raise ClipError(f"channel {name!r} has {width} components; a node's {path} needs 3", file=clip.source)
    times, values = curve.times, _three(curve.values, path)
    exact = curve.extrapolate == "constant" and times[0] >= 0  # scalar easings are modes, baked below
    if exact and set(modes) == {"step"}:
        return Track(node, path, "STEP", times, values, None, f"{name}: exact, STEP, {counted(len(times), 'key')}")
    if (exact and families == {"linear"}) or (exact and len(times) == 1):
        return Track(node, path, "LINEAR", times, values, None, f"{name}: exact, LINEAR, {counted(len(times), 'key')}")
    if exact and families == {"cubic"}:
        coef = curve._coef  # c0 + c1 s + c2 s² + c3 s³ per segment, s in seconds
        h = np.diff(times)[:, None]
        out_slope = np.vstack((coef[:, 1], np.zeros((1, coef.shape[2]))))
        in_slope = np.vstack((np.zeros((1, coef.shape[2])), coef[:, 1] + 2 * coef[:, 2] * h + 3 * coef[:, 3] * h * h))
        tangents = (_three(in_slope, path, zero=True), _three(out_slope, path, zero=True))
        return Track(node, path, "CUBICSPLINE", times, values, tangents,
                     f"{name}: exact, CUBICSPLINE, {counted(len(times), 'key')}")  # fmt: skip
    return _bake(clip, node, path, name, lambda t: _three(curve.sample(t).reshape(len(t), -1), path), max_error, False)


def _three(values: Array, path: str, zero: bool = False) -> Array:
    """Values ``(K, 1)``, ``(K, 2)`` or ``(K, 3)`` as ``(K, 3)`` (a scale of one number is uniform)."""
    values = values.reshape(len(values), -1)
    if values.shape[1] == 3:
        return values
    if values.shape[1] == 1 and path == "scale":
        return np.repeat(values, 3, axis=1)
    fill = 0.0 if zero or path == "translation" else 1.0
    return np.hstack((values, np.full((len(values), 3 - values.shape[1]), fill)))


def _baked_vector(clip: Clip, node: int, path: str, part: list[Any], max_error: float) -> Track:
    def sample(t: Array) -> Array:
        cols = [clip.channels[v].curve.sample(t).reshape(-1) if isinstance(v, str) else np.full(len(t), float(v))
                for v in part]  # fmt: skip
        return _three(np.stack(cols, axis=1), path)

    return _bake(clip, node, path, f"{path} of node {node}", sample, max_error, False)


def _rotation_track(clip: Clip, node: int, name: str, curve: RotationChannel, max_angle: float) -> Track:
    modes = set(curve.modes[:-1] or curve.modes)
    exact = curve.extrapolate == "constant" and not curve._ease_names and curve.times[0] >= 0
    t, q = curve.times, curve.quats
    if exact and modes == {"step"}:
        return Track(node, "rotation", "STEP", t, _xyzw(q), None, f"{name}: exact, STEP, {counted(len(t), 'key')}")
    if exact and (modes <= set(LINEAR_ROTATIONS) or len(t) == 1):
        t, q = _split_half_turns(t, q)
        return Track(node, "rotation", "LINEAR", t, _xyzw(q), None, f"{name}: exact, LINEAR, {counted(len(t), 'key')}")
    if exact and modes == {"hermite"}:
        from ..curves.rotation import _tangents

        tin, tout = _tangents(t, curve.written, curve.options)
        return Track(node, "rotation", "CUBICSPLINE", t, _xyzw(curve.written), (_xyzw(tin), _xyzw(tout)),
                     f"{name}: exact, CUBICSPLINE, {counted(len(t), 'key')}")  # fmt: skip
    return _bake(clip, node, "rotation", name, curve.sample, max_angle, True)


def _baked_joint_rotation(clip: Clip, node: int, j: Joint, max_angle: float, scale: float) -> Track:
    names = [v for v in [*j.rotate.values, j.rotate.angle] if isinstance(v, str)]

    def sample(t: Array) -> Array:
        samples = clip.sample(t, names)  # scalar channels (M,); a path's heading too
        return rot.quat_shortest_path(rotation_quats(j.rotate, samples, len(t), scale))

    return _bake(clip, node, "rotation", f"rotation of joint {j.name}", sample, max_angle, True)


def _xyzw(q: Array) -> Array:
    return q[:, [1, 2, 3, 0]]


def _split_half_turns(t: Array, q: Array) -> tuple[Array, Array]:
    """Keys with a slerp midpoint inserted in every segment of half a turn or more (a dot below 0,
    possible with ``shortest: false``), so glTF's shortest-path LINEAR plays the same motion."""
    if len(t) < 2:
        return t, q
    long = np.flatnonzero(np.einsum("ij,ij->i", q[1:], q[:-1]) < 0)
    if not len(long):
        return t, q
    theta, perp = rot.great_arc(q[long], q[long + 1])
    mid = q[long] * np.cos(theta / 2)[:, None] + perp * np.sin(theta / 2)[:, None]
    times = np.insert(t, long + 1, (t[long] + t[long + 1]) / 2)
    quats = np.insert(q, long + 1, mid, axis=0)
    return _split_half_turns(times, quats)


# --- baking: sample finely, keep the keys the error bound needs -------------------------------


def bake_grid(clip: Clip) -> Array:
    """The times a baked track is sampled at: ``BAKE_RATE`` a second over the clip, with every key
    time of every channel inside it (a key is where a curve may kink: a grid that steps over it
    misses it); :class:`LimitError` past ``MAX_BAKE_SAMPLES``, before any is made."""
    start, end = max(clip.start, 0.0), max(clip.end, max(clip.start, 0.0))
    count = max(int(np.ceil((end - start) * BAKE_RATE)) + 1, 2)
    if count > MAX_BAKE_SAMPLES:
        raise LimitError(f"baking {end - start:g} s at {BAKE_RATE:g} samples a second takes {count:,} samples, more "
                         f"than the {MAX_BAKE_SAMPLES:,} animcli bakes; shorten the clip (start, end)")  # fmt: skip
    keys = [ch.key_times for ch in clip.channels.values()]
    t = np.unique(np.concatenate([np.linspace(start, end, count), *keys]))
    return t[(t >= start) & (t <= end)]


def _bake(clip: Clip, node: int, path: str, name: str, sample: Any, bound: float, rotation: bool) -> Track:
    """LINEAR (rotations: slerp) keys within ``bound`` of ``sample`` (degrees for rotations): keys
    chosen on :func:`bake_grid`, the error measured there and at three times between each pair
    of its samples; where those show an excess, they join the grid and the keys are chosen again."""
    from ..reduction.clip_reducer import check_grid

    limit = np.deg2rad(bound) if rotation else bound
    t = bake_grid(clip)
    for _ in range(BAKE_ROUNDS):
        v = _sampled(sample, t, rotation)
        keep = reduce_keys(t, v, limit, rotation)
        fine, _ = check_grid(t)
        dev = _deviation_at(fine, _sampled(sample, fine, rotation), t[keep], v[keep], rotation)
        err = float(np.max(dev)) if len(dev) else 0.0
        if err <= limit:
            break
        t = np.union1d(t, fine[dev > limit])
    err_text = f"{np.rad2deg(err):.3g} degrees" if rotation else f"{err:.3g}"
    values = _xyzw(v[keep]) if rotation else v[keep]
    return Track(node, path, "LINEAR", t[keep], values, None,
                 f"{name}: baked, LINEAR, {counted(len(keep), 'key')}, max error {err_text}")  # fmt: skip


def _sampled(sample: Any, t: Array, rotation: bool) -> Array:
    v = sample(t)
    return rot.quat_shortest_path(v) if rotation else v  # type: ignore[no-any-return]


def _between(key_t: Array, key_v: Array, t: Array, rotation: bool) -> Array:
    """The keys ``(key_t, key_v)`` interpolated at ``t``: linear, or slerp for rotations."""
    k = len(key_t)
    seg = np.clip(np.searchsorted(key_t, t, side="right") - 1, 0, max(k - 2, 0))
    nxt = np.minimum(seg + 1, k - 1)
    span = key_t[nxt] - key_t[seg]
    u = np.clip(np.where(span > 0, (t - key_t[seg]) / np.where(span > 0, span, 1.0), 0.0), 0.0, 1.0)
    a, b = key_v[seg], key_v[nxt]
    if not rotation:
        return a + (b - a) * u[:, None]  # type: ignore[no-any-return]
    theta, perp = rot.great_arc(a, b)
    return a * np.cos(u * theta)[:, None] + perp * np.sin(u * theta)[:, None]  # type: ignore[no-any-return]


def _deviation_at(t: Array, v: Array, key_t: Array, key_v: Array, rotation: bool) -> Array:
    """How far the keys' interpolation is from ``v`` at ``t`` (rotations: the angle, radians)."""
    w = _between(key_t, key_v, t, rotation)
    if rotation:
        return 2 * np.arccos(np.clip(np.abs(np.einsum("ij,ij->i", w, v)), 0.0, 1.0))  # type: ignore[no-any-return]
    return np.max(np.abs(w - v), axis=1)  # type: ignore[no-any-return]


def _deviation(t: Array, v: Array, keep: NDArray[np.intp], rotation: bool) -> Array:
    return _deviation_at(t, v, t[keep], v[keep], rotation)


def reduce_keys(t: Array, v: Array, bound: float, rotation: bool) -> NDArray[np.intp]:
    """Indices of the samples to keep so that linear (rotations: slerp) interpolation between them
    stays within ``bound`` of every sample: the ends, then in each round the worst sample of every
    segment that is off by more, until none is."""
    keep = np.array([0, len(t) - 1], dtype=np.intp) if len(t) > 1 else np.array([0], dtype=np.intp)
    while True:
        dev = _deviation(t, v, keep, rotation)
        if not np.any(dev > bound):
            return keep
        seg = np.clip(np.searchsorted(keep, np.arange(len(t)), side="right") - 1, 0, len(keep) - 2)
        bad = np.where(dev > bound, dev, -1.0)
        order = np.lexsort((-bad, seg))  # within each segment, the worst first
        first = order[np.r_[True, seg[order][1:] != seg[order][:-1]]]
        worst = first[bad[first] > bound]
        keep = np.union1d(keep, worst).astype(np.intp)
