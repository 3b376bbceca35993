"""What ``animcli check`` reports: a summary of the clip and warnings found along its motion."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from . import rotations as rot
from .clip import Clip
from .curves.keyframe_curve import codes_of, distinct
from .curves.rotation import RotationChannel
from .curves.rotation_modes import ROTATION_MODE_TABLE
from .curves.scalar import ScalarChannel
from .curves.scalar_modes import CUBIC_MODES, SCALAR_MODE_TABLE
from .errors import ClipWarning, counted
from .skeleton import turns

SAMPLES_PER_SEGMENT = 64
MAX_CHECK_SAMPLES = 1_000_000
NEAR_LOCK = np.deg2rad(1.0)


def summary(clip: Clip) -> list[str]:
    """Lines describing the clip: name, time range, and each channel's kind, keys and modes."""
    lines = [f"{clip.source}: clip {clip.name!r}, {counted(len(clip.channels), 'channel')}, "
             f"{clip.start:g} s to {clip.end:g} s at {clip.fps:g} fps, angles in {clip.units}"]  # fmt: skip
    for name, ch in clip.channels.items():
        modes = sorted(set(ch.modes[:-1] or ch.modes[:1]))
        if ch.kind == "path":
            lines += path_summary(clip, name)
            continue
        kind = f"vector of {ch.dim}" if ch.kind == "vector" else ch.kind
        lines.append(f"  {name}: {kind}, {counted(len(ch.key_times), 'key')} from {ch.key_times[0]:g} to "
                     f"{ch.key_times[-1]:g} s, {', '.join(modes)}")  # fmt: skip
    lines += [f"  {line}" for line in clip.contents]
    if clip.skeleton is not None:
        sk = clip.skeleton
        roots = [j.name for j in sk.joints if j.parent < 0]
        lines.append(f"  skeleton: {sk.dim}D, {counted(len(sk.joints), 'joint')} under {', '.join(roots)}")
    return lines


def clip_warnings(clip: Clip) -> list[ClipWarning]:
    """The loader's warnings, then those found by sampling each channel. The gimbal-lock
    prefilter runs once for every group of Euler-keyed channels that share their key times, order
    and modes (a take's joints), so a channel that cannot come near lock costs no sampling."""
    out = list(clip.warnings)
    unseen = _nothing_shown(clip)
    if unseen is not None:
        out.append(unseen)
    near = _near_lock_all(clip)
    for name, ch in clip.channels.items():
        if ch.kind == "rotation":
            out += _rotation_warnings(clip, name, near.get(name))
        elif ch.kind != "path":
            out += _overshoot(clip, name)
        out += _silent_surprises(clip, name)
    return out


def _nothing_shown(clip: Clip) -> ClipWarning | None:
    """A warning when a render of the clip shows no motion: no joint's origin moves, and no joint
    turns (a turn shows through its shapes, or through the axes render draws for a joint that has
    none); the channels then drive only what is not drawn (scales of dots, morph weights), or
    nothing."""
    sk = clip.skeleton
    if sk is None or not clip.channels:
        return None
    if any(turns(j) for j in sk.joints):
        return None
    t = np.linspace(clip.start, clip.end, 9)
    if any(np.ptp(p, axis=0).max() > 0 for p in clip.joint_positions(t).values()):
        return None
    used = sk.channels_used()
    unbound = [n for n in clip.channels if n not in used and n.split(".")[0] not in used]
    hint = f"; {', '.join(unbound[:5])} drive{'s' if len(unbound) == 1 else ''} no joint" if unbound else ""
    return ClipWarning(f"a render shows no motion: no joint moves or turns{hint} (meshes and morph weights are not "
                       "drawn)", clip.source, where="skeleton", code="nothing-shown")  # fmt: skip


def _singular(order: str) -> np.ndarray:
    """The middle Euler angles at gimbal lock of ``order``: 0 and π (proper), ±π/2 (Tait–Bryan)."""
    return np.array((0.0, np.pi) if order[0].lower() == order[2].lower() else (-np.pi / 2, np.pi / 2))


def _near_lock_all(clip: Clip) -> dict[str, np.ndarray]:
    """:func:`_near_lock_keys` of every Euler-keyed rotation channel, computed per group of channels
    with the same key times, order and modes on their stacked keys ``(J, K, 4)``."""
    groups: dict[tuple[int, str, int], list[str]] = {}
    for name, ch in clip.channels.items():
        info = clip.rotation_info.get(name)
        if ch.kind == "rotation" and info is not None and info.euler_keyed and len(ch.key_times) >= 2:
            groups.setdefault((id(ch.key_times), info.order, id(ch.modes)), []).append(name)
    out: dict[str, np.ndarray] = {}
    for (_, order, _), names in groups.items():
        first = clip.channels[names[0]]
        q = np.stack([clip.channels[n].curve.quats for n in names])  # type: ignore[union-attr]
        masks = _near_lock_keys(q, first.modes, order)
        out.update(zip(names, masks, strict=True))
    return out


def _near_lock_keys(q: np.ndarray, modes: Sequence[str], order: str) -> np.ndarray:
    """Which segments ``(J, K-1)`` of ``J`` channels' unit keys ``q (J, K, 4)`` may come within
    ``NEAR_LOCK`` of gimbal lock of ``order``.

    The middle Euler angle moves no more than the orientation does, so a segment on the great arc
    between its keys (angle θ) stays within θ/2 of a key's middle angle; segments of other modes
    get twice the angles of it and its neighbours. The rest need no samples."""
    j, k = q.shape[:2]
    key_dist = _lock_distance(rot.euler_middle_from_quat(q.reshape(-1, 4), order), _singular(order)).reshape(j, k)
    theta = 2 * np.arccos(np.clip(np.einsum("jki,jki->jk", q[:, 1:], q[:, :-1]), -1.0, 1.0))
    names = distinct(modes[:-1])
    arc = np.array([ROTATION_MODE_TABLE[m].on_arc for m in names])[codes_of(modes[:-1], names)]
    zero = np.zeros((j, 1))
    around = theta + np.concatenate((zero, theta[:, :-1]), axis=1) + np.concatenate((theta[:, 1:], zero), axis=1)
    reach = np.where(arc, theta / 2, 2 * around)
    return np.minimum(key_dist[:, :-1], key_dist[:, 1:]) - reach < 2 * NEAR_LOCK  # type: ignore[no-any-return]


def _silent_surprises(clip: Clip, name: str) -> list[ClipWarning]:
    """Things that work but rarely mean what was written: hermite keys without slopes, Euler
    angles beyond a whole turn in a clip whose angles are radians."""
    ch = clip.channels[name]
    out: list[ClipWarning] = []
    curve = ch.curve
    if isinstance(curve, (ScalarChannel, RotationChannel)) and "hermite" in ch.modes[:-1]:
        sides = ("in", "out", "slope") if isinstance(curve, ScalarChannel) else ("in", "out")
        opts = curve.options
        bare = [i for i, m in enumerate(ch.modes[:-1])
                if m == "hermite" and not any(s in opts[i] or s in opts[i + 1] for s in sides)]  # fmt: skip
        if bare:
            rule = "catmull-rom's slopes" if isinstance(curve, ScalarChannel) else "central-difference tangents"
            out.append(ClipWarning(f"hermite segment(s) from key(s) {', '.join(map(str, bare[:5]))} have no slopes "
                                   f"({', '.join(sides)}) on either key: they take {rule}",
                                   clip.source, **_located(clip, name), where=f"channels.{name}",
                                   code="hermite-no-slopes"))  # fmt: skip
    angles = ch.written_angles
    if clip.units == "radians" and angles is not None and np.any(np.abs(np.nan_to_num(angles)) > 2 * np.pi + 1e-9):
        big = float(np.nanmax(np.abs(angles)))
        out.append(ClipWarning(f"Euler angles up to {big:.6g} in a clip whose angles are radians (more than a whole "
                               "turn): were they degrees? (units: degrees)", clip.source, **_located(clip, name),
                               where=f"channels.{name}", code="radians-above-turn"))  # fmt: skip
    return out


def _located(clip: Clip, name: str) -> dict[str, Any]:
    """``line`` and ``col`` of channel ``name`` in its file (``None`` where unknown), for a warning."""
    line, col = clip.marks.get(name, (None, None))
    return {"line": line, "col": col}


def path_summary(clip: Clip, name: str) -> list[str]:
    """A path's lines: its shape, length, timing, speed range, cusps and (3D frames) how near
    the tangent comes to ``up``."""
    from .loader.path_node import closest_to_up

    ch = clip.channels[name]
    path = ch.curve
    from .curves.path import PathChannel

    assert isinstance(path, PathChannel)
    shape = f"{'closed ' if path.closed else ''}{path.interp} through {len(path.points)} points in {path.dim}D"
    t = np.linspace(clip.start, clip.end, 2001)
    speed = np.abs(path.distance_rate(t))
    s = np.linspace(0.0, path.length, 4001)
    tangent = np.linalg.norm(path.at_distance(s, 1), axis=1)
    cusps = s[1:-1][(tangent[1:-1] < 1e-9 * max(float(tangent.max()), 1e-300))]
    frame = "" if path.orient == "none" else f", orient {path.orient} (forward {path.forward_name})"
    lines = [f"  {name}: path, {shape}, length {path.length:.6g}{frame}",
             f"    timing: {counted(len(ch.key_times), 'key')} from {ch.key_times[0]:g} to {ch.key_times[-1]:g} s, "
             f"{', '.join(sorted(set(ch.modes[:-1] or ch.modes[:1])))}, as {path.units}; "
             f"speed {speed.min():.6g} to {speed.max():.6g} per s",
             f"    cusps (zero tangent): {', '.join(f's={c:.6g}' for c in cusps[:5]) or 'none'}"]  # fmt: skip
    if path.dim == 3:
        angle, at = closest_to_up(path)
        lines.append(f"    tangent's closest approach to up {path.up.tolist()}: {angle:.3g} degrees at s={at:.6g}")
    return lines


def _dense_times(key_times: np.ndarray, segments: np.ndarray | None = None) -> np.ndarray:
    """Times that resolve each segment's shape: 64 a segment, fewer for very many keys (only in
    the ``segments`` marked, when given), and the last key."""
    if len(key_times) < 2:
        return key_times.copy()
    per_segment = int(np.clip(MAX_CHECK_SAMPLES // len(key_times), 8, SAMPLES_PER_SEGMENT))
    u = np.linspace(0.0, 1.0, per_segment, endpoint=False)
    starts, lengths = key_times[:-1], np.diff(key_times)
    if segments is not None:
        starts, lengths = starts[segments], lengths[segments]
    t = (starts[:, None] + lengths[:, None] * u).ravel()
    return np.append(t, key_times[-1])


def _lock_distance(middle: np.ndarray, singular: np.ndarray) -> np.ndarray:
    """How far middle Euler angles ``(n,)`` are from the nearer of the two singular ones (radians)."""
    return np.minimum(np.abs(middle - singular[0]), np.abs(middle - singular[1]))  # type: ignore[no-any-return]


def _overshoot(clip: Clip, name: str) -> list[ClipWarning]:
    ch = clip.channels[name]
    if not any(SCALAR_MODE_TABLE[m].overshoots for m in ch.modes[:-1]):
        return []
    assert isinstance(ch.curve, ScalarChannel)
    keys = ch.curve.values
    turning = ch.curve.turning_times()  # polynomial segments: their extremes exactly, not sampled
    t = _dense_times(ch.key_times) if turning is None else np.sort(np.concatenate((turning, ch.key_times)))
    v = ch.curve.sample(t).reshape(len(t), -1)
    lo, hi = keys.min(axis=0), keys.max(axis=0)
    tol = 1e-9 * np.maximum(1.0, hi - lo)
    out = []
    for d in range(v.shape[1]):
        over = (v[:, d] > hi[d] + tol[d]) | (v[:, d] < lo[d] - tol[d])
        if np.any(over):
            j = int(np.argmax(np.abs(v[:, d] - np.clip(v[:, d], lo[d], hi[d]))))
            label = name if v.shape[1] == 1 or ch.kind == "scalar" else f"{name}.{d}"
            cubic = any(m in CUBIC_MODES for m in ch.modes[:-1])
            hint = "; pchip does not overshoot" if cubic else ""
            out.append(
                ClipWarning(
                    f"{label} overshoots its keys' range [{lo[d]:g}, {hi[d]:g}]: reaches "
                    f"{v[j, d]:.6g} at t={t[j]:.6g}{hint}",
                    clip.source,
                    **_located(clip, name),
                    where=f"channels.{name}",
                    code="overshoot",
                )
            )
    return out


def _rotation_warnings(clip: Clip, name: str, near: np.ndarray | None = None) -> list[ClipWarning]:
    """Sign flips between written quaternion keys, and gimbal lock along Euler-keyed channels
    (``near``: which segments may come near it, from :func:`_near_lock_all`; ``None``: all)."""
    info = clip.rotation_info.get(name)
    out: list[ClipWarning] = []
    if info is None:
        return out
    idx, q = info.written_index, info.written_quats
    flips = np.flatnonzero((idx[1:] == idx[:-1] + 1) & (np.einsum("ij,ij->i", q[1:], q[:-1]) < 0))
    for i0, i1 in zip(idx[flips].tolist(), idx[flips + 1].tolist(), strict=True):
        out.append(ClipWarning(f"quaternion key {i1} has the opposite sign of key {i0} (dot < 0); "
                                   + ("it is flipped to take the short way" if info.shortest else
                                      "with 'shortest: false' this turns the long way"),
                               clip.source, **_located(clip, name), where=f"channels.{name}.keys[{i1}]",
                               code="sign-flip"))  # fmt: skip
    if info.euler_keyed and not (near is not None and not near.any()):  # no segment can come near lock
        ch = clip.channels[name]
        singular = _singular(info.order)
        t = _dense_times(ch.key_times, near)
        q = ch.curve.sample(t)
        angles, lock = rot.euler_from_quat_gimbal(q, info.order)
        mid = angles[:, 1]
        dist = _lock_distance(mid, singular)
        if np.any(lock):
            j = int(np.argmax(lock))
            out.append(ClipWarning(f"passes through gimbal lock of {info.order} at t={t[j]:.6g} (the middle angle "
                                   "is singular; Euler output sets the third angle to 0)", clip.source,
                                   **_located(clip, name), where=f"channels.{name}",
                                   code="gimbal-lock"))  # fmt: skip
        elif np.any(dist < NEAR_LOCK):
            j = int(np.argmin(dist))
            out.append(ClipWarning(f"comes within {np.rad2deg(dist[j]):.3g} degrees of gimbal lock of {info.order} "
                                   f"at t={t[j]:.6g}", clip.source, **_located(clip, name),
                                   where=f"channels.{name}", code="near-gimbal-lock"))  # fmt: skip
    return out
