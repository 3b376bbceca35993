"""Transformation hierarchies: joints bound to channels, and forward kinematics over all frames.

Each joint's local transform is ``T(translate) · R(rotate) · S(scale)`` and
``world(child) = world(parent) · local(child)`` — glTranslate/glRotate/glScale between
glPushMatrix/glPopMatrix. Transforms are 4×4 homogeneous matrices acting on column vectors; a 2D
skeleton lives in the z = 0 plane and rotates about z. Forward kinematics works on all frames at
once: one batched matrix product per joint, never a loop over frames.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from . import rotations as rot

Array = NDArray[np.float64]

# A bound value: a number, or the name of a scalar channel
Value = float | str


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


@dataclass
class Rotate:
    """A joint's rotation: ``angle`` (about z), ``channel`` (a rotation channel), ``euler``
    (three values and an order) or ``axis`` (three values) with ``angle``."""

    kind: str = "none"
    channel: str = ""
    values: list[Value] = field(default_factory=list)
    angle: Value = 0.0
    order: str = "ZYX"


@dataclass
class Joint:
    name: str
    parent: int  # index into Skeleton.joints, -1 for a root
    translate: list[Value] | str = field(default_factory=_zeros)  # values, or a vector channel
    rotate: Rotate = field(default_factory=Rotate)
    scale: list[Value] | str = field(default_factory=_ones)
    shapes: list[Shape] = field(default_factory=list)
    color: str = "#3366cc"
    label: str = ""


@dataclass
class Skeleton:
    """Joints in parent-before-child order; ``dim`` is 2 or 3."""

    joints: list[Joint]
    dim: int

    def channels_used(self) -> set[str]:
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

    def world(self, samples: Mapping[str, Array], frames: int, angle_scale: float) -> Array:
        """World transforms ``(J, F, 4, 4)`` from sampled channels (``name -> (F,)``, ``(F, D)``
        or ``(F, 4)`` quaternions); angles are in file units (``angle_scale`` radians each)."""
        out = np.empty((len(self.joints), frames, 4, 4))
        for k, joint in enumerate(self.joints):
            local = _local(joint, samples, frames, angle_scale)
            out[k] = local if joint.parent < 0 else out[joint.parent] @ local
        return out

    def origins(self, world: Array) -> Array:
        """Joint origins ``(J, F, 3)`` in world coordinates."""
        return world[..., :3, 3]


def _values(values: list[Value] | str, samples: Mapping[str, Array], frames: int, width: int) -> Array:
    if isinstance(values, str):
        v = np.asarray(samples[values], dtype=np.float64).reshape(frames, -1)
        out = np.zeros((frames, width))
        out[:, : min(width, v.shape[1])] = v[:, :width]
        return out
    cols = [np.broadcast_to(np.asarray(samples[v] if isinstance(v, str) else v, dtype=np.float64), (frames,))
            for v in values]  # fmt: skip
    out = np.zeros((frames, width))
    for i, c in enumerate(cols[:width]):
        out[:, i] = c
    return out


def _scalar(v: Value, samples: Mapping[str, Array], frames: int) -> Array:
    return np.broadcast_to(np.asarray(samples[v] if isinstance(v, str) else v, dtype=np.float64), (frames,))


def _rotation_matrices(r: Rotate, samples: Mapping[str, Array], frames: int, scale: float) -> Array:
    if r.kind == "none":
        return np.broadcast_to(np.eye(3), (frames, 3, 3))
    if r.kind == "channel":
        return rot.matrix_from_quat(samples[r.channel])
    if r.kind == "angle":
        a = _scalar(r.angle, samples, frames) * scale
        c, s = np.cos(a), np.sin(a)
        m = np.zeros((frames, 3, 3))
        m[:, 0, 0], m[:, 0, 1], m[:, 1, 0], m[:, 1, 1], m[:, 2, 2] = c, -s, s, c, 1.0
        return m
    if r.kind == "euler":
        angles = np.stack([_scalar(v, samples, frames) for v in r.values], axis=1) * scale
        return rot.matrix_from_quat(rot.quat_from_euler(angles, r.order))
    axis = np.stack([_scalar(v, samples, frames) for v in r.values], axis=1)
    angle = _scalar(r.angle, samples, frames) * scale
    zero = np.linalg.norm(axis, axis=1) == 0
    axis = np.where(zero[:, None], [0.0, 0.0, 1.0], axis)
    angle = np.where(zero, 0.0, angle)
    return rot.matrix_from_quat(rot.quat_from_axis_angle(axis, angle))


def _local(joint: Joint, samples: Mapping[str, Array], frames: int, angle_scale: float) -> Array:
    t = _values(joint.translate, samples, frames, 3)
    s = _values(joint.scale, samples, frames, 3)
    if not isinstance(joint.scale, str) and len(joint.scale) == 1:
        s[:, 1] = s[:, 2] = s[:, 0]
    if not isinstance(joint.scale, str) and len(joint.scale) == 2:
        s[:, 2] = 1.0
    r = _rotation_matrices(joint.rotate, samples, frames, angle_scale)
    m = np.zeros((frames, 4, 4))
    m[:, :3, :3] = r * s[:, None, :]  # R · S: scale the columns
    m[:, :3, 3] = t
    m[:, 3, 3] = 1.0
    return m


def transform_points(world: Array, points: Array) -> Array:
    """Points ``(P, 3)`` in a joint frame to world ``(F, P, 3)`` by transforms ``(F, 4, 4)``."""
    return np.einsum("fij,pj->fpi", world[:, :3, :3], points) + world[:, None, :3, 3]


def joint_columns(clip, skeleton: Skeleton, t: Array) -> list[tuple[str, Array]]:  # type: ignore[no-untyped-def]
    """``(column, values)`` of each joint's world origin at times ``t``: ``NAME.px``, ``.py`` (``.pz`` in 3D)."""
    axes = "xyz"[: skeleton.dim]
    if len(t) == 0:
        return [(f"{j.name}.p{a}", t) for j in skeleton.joints for a in axes]
    samples = clip.sample(t, sorted(skeleton.channels_used()))
    origins = skeleton.origins(skeleton.world(samples, len(t), clip.angle_scale))
    return [(f"{j.name}.p{a}", origins[k, :, i]) for k, j in enumerate(skeleton.joints) for i, a in enumerate(axes)]
