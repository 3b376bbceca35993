"""Transformation hierarchies: joints bound to channels, and forward kinematics over all frames.

Each joint's local transform is ``T(translate) · R(rotate) · S(scale)`` and
``world(child) = world(parent) · local(child)`` — glTranslate/glRotate/glScale between
glPushMatrix/glPopMatrix. Transforms are 4×4 homogeneous matrices acting on column vectors; a 2D
skeleton lives in the z = 0 plane and rotates about z. Forward kinematics works on all frames at
once: one batched matrix product per joint, never a loop over frames.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from . import rotations as rot

Array = NDArray[np.float64]

# A bound value: a number, or the name of a scalar channel
Value = float | str
# A matrix entry over all frames: a row of F numbers, or a constant
Entry = Array | float


def _zeros() -> list[Value]:
    return [0.0, 0.0, 0.0]


def _ones() -> list[Value]:
    return [1.0, 1.0, 1.0]


@dataclass
class Shape:
    """Something drawn in a joint's frame. ``kind`` is ``polyline`` (``points (P, 3)``),
    ``box`` (``size (3,)``, depth 0 in 2D, centred at ``at``) or ``circle`` (``radius`` at ``at``).
    ``faces`` is ``shaded`` or ``distinct`` (a colour per box face, for orientation boxes)."""

    kind: str
    points: Array = field(default_factory=lambda: np.zeros((0, 3)))
    size: Array = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    at: Array = field(default_factory=lambda: np.zeros(3))
    faces: str = "shaded"
    fill: str | None = None  # ``#rrggbb`` inside a box, a circle or a closed polyline


@dataclass
class Rotate:
    """A joint's rotation: ``angle`` (about z), ``channel`` (a rotation channel), ``euler``
    (three values and an order), ``axis`` (three values) with ``angle``, or ``quat`` (a constant
    unit quaternion w, x, y, z, as imported files give it)."""

    kind: str = "none"
    channel: str = ""
    values: list[Value] = field(default_factory=list)
    angle: Value = 0.0
    order: str = "ZYX"


@dataclass
class Joint:
    """One joint: its parent, bound translate/rotate/scale, shapes, colour and label."""

    name: str
    parent: int  # index into Skeleton.joints, -1 for a root
    translate: list[Value] | str = field(default_factory=_zeros)  # values, or a vector channel
    rotate: Rotate = field(default_factory=Rotate)
    scale: list[Value] | str = field(default_factory=_ones)
    shapes: list[Shape] = field(default_factory=list)
    color: str = "#3366cc"
    label: str = ""


@dataclass
class Pose:
    """A world transform over ``frames`` frames as separate entries: ``rs`` the 3×3 linear part
    (rotation times scale), ``t`` the translation; each entry a row ``(F,)`` or a constant.
    Entries stay separate arrays (no ``(F, 4, 4)`` stack) so composing them is plain arithmetic."""

    rs: list[list[Entry]]
    t: list[Entry]
    frames: int

    def matrices(self) -> Array:
        """``(F, 4, 4)`` homogeneous matrices."""
        m = np.zeros((self.frames, 4, 4))
        for r in range(3):
            for c in range(3):
                m[:, r, c] = self.rs[r][c]
            m[:, r, 3] = self.t[r]
        m[:, 3, 3] = 1.0
        return m

    def origin(self) -> Array:
        """``(F, 3)`` the joint's origin in world coordinates."""
        return np.stack([np.broadcast_to(v, (self.frames,)) for v in self.t], axis=1)

    def apply(self, points: Array) -> Array:
        """Points ``(P, 3)`` in the joint's frame to world ``(F, P, 3)``."""
        out = np.empty((self.frames, len(points), 3))
        for r in range(3):
            acc = np.broadcast_to(np.asarray(self.t[r], dtype=np.float64), (self.frames,))[:, None]
            for c in range(3):
                acc = acc + np.multiply.outer(np.broadcast_to(self.rs[r][c], (self.frames,)), points[:, c])
            out[:, :, r] = acc
        return out


@dataclass
class Skeleton:
    """Joints in parent-before-child order; ``dim`` is 2 or 3."""

    joints: list[Joint]
    dim: int

    def channels_used(self) -> set[str]:
        """The names of the channels the skeleton's joints are bound to."""
        used: set[str] = set()
        for j in self.joints:
            for part in (j.translate, j.scale):
                if isinstance(part, str):
                    used.add(part)
                else:
                    used |= {v for v in part if isinstance(v, str)}
            used |= {v for v in [*j.rotate.values, j.rotate.angle] if isinstance(v, str)}
            if j.rotate.channel:
                used.add(j.rotate.channel)
        return used

    def poses(self, samples: Mapping[str, Array], frames: int, angle_scale: float) -> list[Pose]:
        """Each joint's world transform over all frames, from sampled channels (``name -> (F,)``,
        ``(F, D)`` or ``(F, 4)`` quaternions); angles in file units (``angle_scale`` radians each)."""
        return [Pose(rs, t, frames) for _, rs, t in self._transforms(samples, frames, angle_scale)]

    def origins(
        self, samples: Mapping[str, Array], frames: int, angle_scale: float
    ) -> Iterator[tuple[int, list[Entry]]]:
        """Each joint's world origin (its translation entries), as ``(joint index, entries)`` in
        joint order; inputs as for :meth:`poses`. Only the chains in progress are held."""
        for k, _, t in self._transforms(samples, frames, angle_scale):
            yield k, t

    def _transforms(
        self, samples: Mapping[str, Array], frames: int, angle_scale: float
    ) -> Iterator[tuple[int, list[list[Entry]], list[Entry]]]:
        """``(joint index, rs, t)`` of each joint's world transform in joint order; a joint's
        transform is let go here once its last child has been composed."""
        last_child = [-1] * len(self.joints)
        for k, joint in enumerate(self.joints):
            if joint.parent >= 0:
                last_child[joint.parent] = k
        held: dict[int, tuple[list[list[Entry]], list[Entry]]] = {}
        for k, joint in enumerate(self.joints):
            rs, t = _local(joint, samples, frames, angle_scale)
            if joint.parent >= 0:
                parent_rs, parent_t = held[joint.parent]
                rs, t = _compose(parent_rs, parent_t, rs, t)
                if last_child[joint.parent] == k:
                    del held[joint.parent]
            if last_child[k] >= 0:
                held[k] = (rs, t)
            yield k, rs, t

    def world(self, samples: Mapping[str, Array], frames: int, angle_scale: float) -> Array:
        """World transforms ``(J, F, 4, 4)``; see ``poses`` for the inputs."""
        return np.stack([p.matrices() for p in self.poses(samples, frames, angle_scale)])


def _mul(a: Entry, b: Entry) -> Entry:
    if (isinstance(a, float) and a == 0.0) or (isinstance(b, float) and b == 0.0):
        return 0.0
    if isinstance(a, float) and a == 1.0:
        return b
    if isinstance(b, float) and b == 1.0:
        return a
    return a * b


def _add(a: Entry, b: Entry) -> Entry:
    if isinstance(a, float) and a == 0.0:
        return b
    if isinstance(b, float) and b == 0.0:
        return a
    return a + b


def _compose(pr: list[list[Entry]], pt: list[Entry], lr: list[list[Entry]], lt: list[Entry]):  # type: ignore[no-untyped-def]
    """``parent · local`` for affine transforms given as 3×3 entries and a translation."""
    if all(type(e) is np.ndarray for row in (*pr, *lr) for e in row):  # two full rotations: no constants to skip
        rs = [[pr[r][0] * lr[0][c] + pr[r][1] * lr[1][c] + pr[r][2] * lr[2][c] for c in range(3)] for r in range(3)]
    else:
        rs = [[_add(_add(_mul(pr[r][0], lr[0][c]), _mul(pr[r][1], lr[1][c])), _mul(pr[r][2], lr[2][c]))
               for c in range(3)] for r in range(3)]  # fmt: skip
    t = [_add(_add(_add(_mul(pr[r][0], lt[0]), _mul(pr[r][1], lt[1])), _mul(pr[r][2], lt[2])), pt[r]) for r in range(3)]
    return rs, t


def _entries(values: list[Value] | str, samples: Mapping[str, Array], width: int, fill: float) -> list[Entry]:
    """Bound values as entries: channel rows, or constants."""
    if isinstance(values, str):
        v = np.asarray(samples[values], dtype=np.float64)
        v = v.reshape(len(v), -1)
        return [np.ascontiguousarray(v[:, i]) if i < v.shape[1] else fill for i in range(width)]
    out: list[Entry] = []
    for i in range(width):
        v = values[i] if i < len(values) else fill
        out.append(np.asarray(samples[v], dtype=np.float64).reshape(-1) if isinstance(v, str) else float(v))
    return out


def _scalar(v: Value, samples: Mapping[str, Array], frames: int) -> Array:
    return np.broadcast_to(np.asarray(samples[v] if isinstance(v, str) else v, dtype=np.float64), (frames,))


def _about_z(angle: Array) -> list[list[Entry]]:
    c, s = rot.cos_sin_of_double(0.5 * angle)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def _matrix_entries(q: Array) -> list[list[Entry]]:
    """Rotation matrix entries of unit quaternions ``(F, 4)`` w, x, y, z, each a row ``(F,)``."""
    w, x, y, z = np.ascontiguousarray(q.T)
    x2, y2, z2 = 2 * x, 2 * y, 2 * z
    xx, yy, zz = x * x2, y * y2, z * z2
    xy, xz, yz = x * y2, x * z2, y * z2
    wx, wy, wz = w * x2, w * y2, w * z2
    return [
        [1 - (yy + zz), xy - wz, xz + wy],
        [xy + wz, 1 - (xx + zz), yz - wx],
        [xz - wy, yz + wx, 1 - (xx + yy)],
    ]


def _rotation(r: Rotate, samples: Mapping[str, Array], frames: int, scale: float) -> list[list[Entry]]:
    if r.kind == "none":
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    if r.kind == "channel":
        return _matrix_entries(samples[r.channel])
    if r.kind == "quat":  # a constant unit quaternion w, x, y, z
        return _matrix_entries(np.array([r.values], dtype=np.float64))
    if r.kind == "angle":
        return _about_z(_scalar(r.angle, samples, frames) * scale)
    if r.kind == "euler":
        angles = np.stack([_scalar(v, samples, frames) for v in r.values], axis=1) * scale
        return _matrix_entries(rot.quat_from_euler(angles, r.order))
    axis = np.stack([_scalar(v, samples, frames) for v in r.values], axis=1)
    angle = _scalar(r.angle, samples, frames) * scale
    zero = np.linalg.norm(axis, axis=1) == 0
    axis = np.where(zero[:, None], [0.0, 0.0, 1.0], axis)
    angle = np.where(zero, 0.0, angle)
    return _matrix_entries(rot.quat_from_axis_angle(axis, angle))


def rotation_quats(r: Rotate, samples: Mapping[str, Array], frames: int, angle_scale: float) -> Array:
    """A joint's local rotation over ``frames`` frames as unit quaternions ``(frames, 4)`` w, x, y, z
    (from sampled channels as :meth:`Skeleton.poses` takes them; angles in file units)."""
    m = _rotation(r, samples, frames, angle_scale)
    mat = np.stack([np.stack([np.broadcast_to(np.asarray(e, dtype=np.float64), (frames,)) for e in row], axis=1)
                    for row in m], axis=1)  # fmt: skip
    return rot.quat_from_matrix(mat)


def _local(joint: Joint, samples: Mapping[str, Array], frames: int, angle_scale: float):  # type: ignore[no-untyped-def]
    """``T · R · S`` as 3×3 entries ``R·S`` (columns scaled) and the translation."""
    t = _entries(joint.translate, samples, 3, 0.0)
    s = _entries(joint.scale, samples, 3, 1.0)
    if not isinstance(joint.scale, str) and len(joint.scale) == 1:
        s = [s[0], s[0], s[0]]
    r = _rotation(joint.rotate, samples, frames, angle_scale)
    rs = [[_mul(r[i][c], s[c]) for c in range(3)] for i in range(3)]
    return rs, t


def shows_its_turn(joint: Joint) -> bool:
    """Whether a joint draws something that turns with it (a shape that is not a disc at its origin)."""
    return any(s.kind != "circle" or np.any(s.at != 0) for s in joint.shapes)


def turns(joint: Joint) -> bool:
    """Whether a joint's rotation is bound to channels (animated), not a constant."""
    r = joint.rotate
    return r.kind == "channel" or any(isinstance(v, str) for v in [*r.values, r.angle])
