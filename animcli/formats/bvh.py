"""BVH motion capture read as a clip.

HIERARCHY becomes a 3D skeleton: one joint per ROOT/JOINT, its OFFSET as the static translate, an
End Site drawn as a bone of its joint. Each joint's rotation channels, intrinsic in the order
listed and in degrees, are the rotation channel ``<joint>_rotation`` (its keys keep the joint's
Euler angles); its position channels are the vector channel ``<joint>_translation``, replacing
the OFFSET component by component (animcli's rule, and bvhio's reading; Blender sets the components
without a channel to 0 instead; ``offsets="add"`` adds them).
MOTION gives one key per frame at ``k · Frame Time``; a Frame Time within 1e-5 of ``1/N`` is
taken as exactly ``1/N`` (fps ``N``). Joint names are sanitised as glTF node names are.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot
from ..clip import Clip, channel_names
from ..curves.rotation import RotationChannel
from ..curves.scalar import ScalarChannel
from ..errors import ClipError
from ..number_parse import parse_rows
from ..skeleton import Joint, Rotate, Shape, Skeleton

Array = NDArray[np.float64]
AXES = ("X", "Y", "Z")
BATCH_FRAMES = 256  # takes of at most this many frames convert their joints' rotations in one call
MIN_FRAME_TIME = 1e-9  # seconds: a billion frames a second (a shorter time overflows its rate)
CHANNEL_NAMES = {f"{a}{kind}" for a in AXES for kind in ("position", "rotation")}


def sniff(data: bytes) -> bool:
    """A BVH file starts with its ``HIERARCHY`` line."""
    return data.lstrip(b"\xef\xbb\xbf \t\r\n")[:9].upper() == b"HIERARCHY"


@dataclass
class BvhJoint:
    """A ROOT or JOINT as written: its name, parent, OFFSET, CHANNELS and End Site offsets."""

    name: str
    parent: int
    offset: Array
    channels: list[str] = field(default_factory=list)
    ends: list[Array] = field(default_factory=list)
    first_channel: int = 0  # its channels' first column in a MOTION frame


class _Lines:
    """The file's lines with their numbers, for located errors."""

    def __init__(self, text: str, source: str) -> None:
        self.lines = text.splitlines()
        self.source = source
        self.i = 0

    def error(self, message: str, line: int | None = None, col: int | None = None) -> ClipError:
        return ClipError(message, file=self.source, line=line if line is not None else self.i, col=col)

    def next(self) -> list[str]:
        """The next non-blank line's words (``self.i`` is its 1-based number)."""
        while self.i < len(self.lines):
            self.i += 1
            words = self.lines[self.i - 1].split()
            if words:
                return words
        raise ClipError("unexpected end of file in HIERARCHY (a missing '}'?)", file=self.source,
                        line=len(self.lines))  # fmt: skip


def parse(data: bytes, source: str) -> tuple[list[BvhJoint], Array, float]:
    """``(joints in file order, frames (F, channels), frame time)``; ``ClipError`` with the line.

    Only the text up to the ``Frame Time`` line is decoded and split into lines; the frames
    are parsed from the bytes after it (:func:`~animcli.number_parse.parse_rows`)."""
    head_end = _head_end(data)
    text = _decode(data[:head_end])
    lines = _Lines(text, source)
    words = lines.next()
    if words[0].upper() != "HIERARCHY":
        raise lines.error("a BVH file starts with HIERARCHY", col=1)
    joints: list[BvhJoint] = []
    stack: list[int] = []
    columns = 0
    words = lines.next()
    while words[0].upper() != "MOTION":
        head = words[0].upper()
        if head in ("ROOT", "JOINT"):
            if (head == "ROOT") != (not stack):
                raise lines.error(f"{words[0]} {'inside a joint' if stack else 'outside any ROOT'}", col=1)
            name = lines.lines[lines.i - 1].strip()[len(words[0]) :].strip()
            if not name:
                raise lines.error(f"{words[0]} without a name", col=1)
            joints.append(BvhJoint(name, stack[-1] if stack else -1, np.zeros(3)))
            if lines.next() != ["{"]:
                raise lines.error(f"expected '{{' after {words[0]} {name}")
            stack.append(len(joints) - 1)
        elif head == "END":
            if not stack:
                raise lines.error("End Site outside any joint", col=1)
            if lines.next() != ["{"]:
                raise lines.error("expected '{' after End Site")
            end = lines.next()
            if end[0].upper() != "OFFSET" or len(end) != 4:
                raise lines.error("an End Site holds OFFSET x y z")
            joints[stack[-1]].ends.append(_floats(end[1:], lines))
            if lines.next() != ["}"]:
                raise lines.error("expected '}' to close the End Site")
        elif head == "OFFSET":
            if not stack or len(words) != 4:
                raise lines.error("OFFSET x y z belongs inside a joint", col=1)
            joints[stack[-1]].offset = _floats(words[1:], lines)
        elif head == "CHANNELS":
            if not stack:
                raise lines.error("CHANNELS belongs inside a joint", col=1)
            try:
                count = int(words[1])
            except (IndexError, ValueError):
                raise lines.error("CHANNELS needs a count", col=1) from None
            names = words[2:]
            if count != len(names) or count < 0:
                raise lines.error(f"CHANNELS says {count} and lists {len(names)}", col=1)
            bad = [n for n in names if n.capitalize() not in CHANNEL_NAMES]
            if bad:
                raise lines.error(f"unknown channel {bad[0]!r} (Xposition ... Zrotation)")
            joint = joints[stack[-1]]
            joint.channels = [n.capitalize() for n in names]
            joint.first_channel = columns
            columns += count
        elif head == "}":
            if not stack:
                raise lines.error("'}' without a joint to close", col=1)
            stack.pop()
        else:
            raise lines.error(f"unexpected {words[0]!r} in HIERARCHY", col=1)
        words = lines.next()
    if stack:
        raise lines.error(f"MOTION before joint {joints[stack[-1]].name!r} is closed (a missing '}}')", col=1)
    if not joints:
        raise lines.error("no ROOT in HIERARCHY", col=1)
    frames_words = lines.next()
    if [w.upper() for w in frames_words[:1]] != ["FRAMES:"] or len(frames_words) != 2:
        raise lines.error("expected 'Frames: N' after MOTION", col=1)
    try:
        count = int(frames_words[1])
    except ValueError:
        raise lines.error(f"the frame count {frames_words[1]!r} is not a whole number") from None
    if count < 1:
        raise lines.error(f"the frame count must be positive, found {count}")
    time_words = lines.next()
    if len(time_words) != 3 or [w.upper() for w in time_words[:2]] != ["FRAME", "TIME:"]:
        raise lines.error("expected 'Frame Time: SECONDS' after Frames", col=1)
    frame_time = float(_floats(time_words[2:], lines)[0])
    if not MIN_FRAME_TIME <= frame_time < float("inf"):
        raise lines.error(f"Frame Time must be a number of seconds from {MIN_FRAME_TIME:g}, found {frame_time:g}")
    frames = _motion(lines, data, head_end, count, columns)
    return joints, frames, frame_time


_MOTION = re.compile(rb"^[ \t]*MOTION[ \t]*\r?$", re.MULTILINE | re.IGNORECASE)


def _head_end(data: bytes) -> int:
    """Where the frames begin: just after the second non-blank line after ``MOTION`` (the whole
    file when there is no such place, so the hierarchy's reader reports what is missing)."""
    found = _MOTION.search(data)
    if not found:
        return len(data)
    at, seen = found.end(), 0
    while seen < 2:
        stop = data.find(b"\n", at + 1)
        if stop < 0:
            return len(data)
        seen += bool(data[at + 1 : stop].strip())
        at = stop
    return at + 1


def _decode(data: bytes) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def _floats(words: list[str], lines: _Lines) -> Array:
    try:
        values = np.array([float(w) for w in words])
    except ValueError:
        raise lines.error(f"expected numbers, found {' '.join(words)!r}") from None
    if not np.all(np.isfinite(values)):
        raise lines.error("expected finite numbers")
    return values


def _motion(lines: _Lines, data: bytes, start: int, count: int, columns: int) -> Array:
    """The frames ``(count, columns)`` from ``data[start:]``, the bytes after the ``Frame Time``
    line; a bad frame is found line by line."""
    parsed = parse_rows(data, count * columns, start)
    if parsed is not None:
        values, per_line = parsed
        if len(per_line) == count and np.all(per_line == columns) and np.all(np.isfinite(values)):
            return values.reshape(count, columns)
    first = len(lines.lines)
    lines.lines += _decode(data[start:]).splitlines()
    # locate the first frame line that is wrong
    frame = 0
    for k in range(first, len(lines.lines)):
        words = lines.lines[k].split()
        if not words:
            continue
        if frame >= count:
            raise lines.error(f"MOTION: more frame lines than Frames: {count}", line=k + 1, col=1)
        for w in words:
            try:
                ok = np.isfinite(float(w))
            except ValueError:
                ok = False
            if not ok:
                col = lines.lines[k].find(w) + 1
                raise lines.error(f"MOTION frame {frame}: {w!r} is not a finite number", line=k + 1, col=col)
        if len(words) != columns:
            raise lines.error(f"MOTION frame {frame}: expected {columns} numbers, found {len(words)}", line=k + 1,
                              col=1)  # fmt: skip
        frame += 1
    raise lines.error(f"MOTION: Frames says {count}, the file has {frame} frame lines", line=len(lines.lines))


def frame_rate(frame_time: float) -> tuple[float, float]:
    """``(fps, frame time)``: ``1/N`` when the written time is within 1e-5 of it."""
    n = round(1.0 / frame_time)
    if n >= 1 and abs(frame_time - 1.0 / n) <= 1e-5:
        return float(n), 1.0 / n
    return 1.0 / frame_time, frame_time


def read(data: bytes, source: str, bvh_offsets: str = "replace") -> Clip:
    """The clip of a BVH file (``bvh_offsets``: ``replace`` or ``add`` for position channels)."""
    if bvh_offsets not in ("replace", "add"):
        raise ClipError(f"bvh_offsets is 'replace' or 'add', found {bvh_offsets!r}", file=source)
    joints, frames, frame_time = parse(data, source)
    fps, frame_time = frame_rate(frame_time)
    names = channel_names([j.name for j in joints], "joint")
    # frame k at k / fps when the rate is a whole number (as sample grids place their times)
    times = np.arange(len(frames)) / fps if fps == round(fps) else np.arange(len(frames)) * frame_time
    times.flags.writeable = False  # shared by every channel (and so their segment lengths)
    curves: dict[str, ScalarChannel | RotationChannel] = {}
    skeleton: list[Joint] = []
    written: dict[str, tuple[str, Array]] = {}  # rotation channels: their order and the file's degrees
    child_offsets: dict[int, list[Array]] = {}  # each joint's children's OFFSETs, found in one pass
    for c in joints:
        child_offsets.setdefault(c.parent, []).append(c.offset)
    quats = _joint_quats(joints, frames) if len(frames) <= BATCH_FRAMES else {}
    for index, (j, name) in enumerate(zip(joints, names, strict=True)):
        cols = {c: j.first_channel + k for k, c in enumerate(j.channels)}
        translate: list[float | str] | str = list(j.offset.tolist())
        if any(c.endswith("position") for c in j.channels):
            pos = np.tile(j.offset, (len(frames), 1))  # components without a position channel keep the OFFSET
            for a, axis in enumerate(AXES):
                c = cols.get(f"{axis}position")
                if c is not None:
                    pos[:, a] = frames[:, c] + (j.offset[a] if bvh_offsets == "add" else 0.0)
            translate = f"{name}_translation"
            curves[translate] = ScalarChannel(times, pos, "linear")
        rotate = Rotate()
        order = "".join(c[0] for c in j.channels if c.endswith("rotation"))
        if order:
            if len(set(order)) != len(order):
                raise ClipError(f"joint {j.name!r} lists a rotation axis twice ({order})", file=source)
            full = order + "".join(a for a in "ZXY" if a not in order)  # missing axes turn by 0
            angles = _angles(frames, [cols[f"{a}rotation"] for a in order])
            q = quats[index] if index in quats else rot.quat_from_euler(angles, full, degrees=True)
            curves[f"{name}_rotation"] = RotationChannel(times, q, "slerp", order=full, euler_degrees=angles,
                                                         unit=True)  # fmt: skip
            written[f"{name}_rotation"] = (full, angles)
            rotate = Rotate("channel", channel=f"{name}_rotation")
        shapes = [Shape("polyline", points=np.array([[0.0, 0.0, 0.0], tip]))
                  for tip in [*child_offsets.get(index, ()), *j.ends]]  # fmt: skip
        skeleton.append(Joint(name, j.parent, translate, rotate, [1.0, 1.0, 1.0], shapes))
    if not curves:
        raise ClipError("the file has no channels", file=source)
    clip = Clip.from_channels(curves, name=source.rsplit("/", 1)[-1].rsplit(".", 1)[0] or "take", fps=fps,
                              start=0.0, end=float(times[-1]),
                              skeleton=Skeleton(skeleton, 3), source=source, up="y")  # fmt: skip
    for name, (full, angles) in written.items():
        clip.rotation_info[name] = _info(full)
        clip.channels[name].written_angles = angles  # the file's own degrees, in the joint's order
    return clip


def _joint_quats(joints: list[BvhJoint], frames: Array) -> dict[int, Array]:
    """Each rotating joint's quaternions ``(F, 4)``, converted for all joints of one order at once
    (a file of many joints and few frames: one conversion per joint cost ~80 µs each)."""
    groups: dict[str, list[tuple[int, Array]]] = {}
    for index, j in enumerate(joints):
        cols = {c: j.first_channel + k for k, c in enumerate(j.channels)}
        order = "".join(c[0] for c in j.channels if c.endswith("rotation"))
        if not order or len(set(order)) != len(order):
            continue  # no rotation, or one the caller refuses with its message
        full = order + "".join(a for a in "ZXY" if a not in order)
        groups.setdefault(full, []).append((index, _angles(frames, [cols[f"{a}rotation"] for a in order])))
    out: dict[int, Array] = {}
    for full, members in groups.items():
        stacked = np.stack([a for _, a in members], axis=1)  # (F, J, 3)
        q = rot.quat_from_euler(stacked.reshape(-1, 3), full, degrees=True).reshape(len(frames), len(members), 4)
        out.update((index, q[:, k]) for k, (index, _) in enumerate(members))
    return out


def _angles(frames: Array, columns: list[int]) -> Array:
    """A joint's rotation angles ``(F, 3)`` in degrees: a view of the frames when its three
    rotation channels are neighbours in order (the usual case), else a copy padded with zeros."""
    c = columns[0]
    if columns == [c, c + 1, c + 2]:
        return frames[:, c : c + 3]
    out = np.zeros((len(frames), 3))
    out[:, : len(columns)] = frames[:, columns]
    return out


def _info(order: str):  # type: ignore[no-untyped-def]
    from ..loader.channels import RotationInfo

    return RotationInfo(order, True, True)
