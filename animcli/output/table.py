"""Sample tables: the columns of SPEC §2, built block by block.

A :class:`TableSpec` names the columns (``t``, then each channel's, the joints' and the
derivatives') and yields the table in blocks of rows, so a long table streams to a pipe and
never sits whole in memory. Writing the blocks as CSV, TSV or JSON is the job of the table
writers in ``animcli.formats``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot
from ..clip import Clip
from ..curves.rotation import RotationChannel
from ..errors import ClipError
from ..rotation_forms import Representation
from .angle_columns import axis_angle_columns, continuous_rotvecs, continuous_triples

if TYPE_CHECKING:
    from ..skeleton import Skeleton

Array = NDArray[np.float64]


class RotationColumns:
    """One rotation channel's columns in ``rep``, continuous along time from block to block
    (see ``angle_columns``); angles in file units (``angle_scale`` radians each).

    An ``euler``-mode channel shown in its own order gives the angles it interpolates, so its
    written angles come back at its keys."""

    def __init__(self, rep: Representation, curve: RotationChannel | None, angle_scale: float,
                 written: Array | None = None) -> None:  # fmt: skip
        """``curve`` is ``None`` for orientations that are not a rotation channel's (a path's frame)."""
        self.rep, self.curve, self.scale, self.written = rep, curve, angle_scale, written
        self.direct = (curve is not None and rep.kind == "euler" and rep.order == curve.order
                       and curve.interpolates_angles)  # fmt: skip
        self.proper = rep.kind == "euler" and rep.order[0].lower() == rep.order[2].lower()
        self.last_quat: Array | None = None
        self.last: Array | None = None  # last angles or rotation vector, radians
        self.last_axis: Array | None = None

    def __call__(self, t: Array, q: Array) -> Array:
        """Columns ``(M, C)`` for samples at ``t (M,)`` with quaternions ``q (M, 4)``."""
        rep = self.rep
        rule = rep.form.continuity
        if rule == "sign":
            v = rot.quat_sign_continuous(q if self.last_quat is None else np.concatenate((self.last_quat[None], q)))
            v = v if self.last_quat is None else v[1:]
            if len(v):
                self.last_quat = v[-1]
            return rep.form.from_quat(v, rep.order)
        if rule == "none":
            return rep.convert(q, self.scale)
        if rule == "euler":
            if self.direct and self.curve is not None:
                out = self.curve.euler_angles(t)
            else:
                out = continuous_triples(rep.form.from_quat(q, rep.order), self.proper, self.last)
        else:
            out = continuous_rotvecs(q, self.last)
        if len(out):
            self.last = out[-1]
        if self.direct:
            return self._at_keys(t, out / self.scale)
        if rule == "axis-angle":
            columns = axis_angle_columns(out, self.last_axis)
            if len(columns):
                self.last_axis = columns[-1, :3]
            columns[:, 3] /= self.scale
            return columns
        return out / self.scale

    def _at_keys(self, t: Array, angles: Array) -> Array:
        """The written angles (file units, exactly as in the file) at the keys' own times."""
        if self.written is None or len(t) == 0 or self.curve is None:
            return angles
        keys = self.curve.times
        i = np.clip(np.searchsorted(keys, t), 0, len(keys) - 1)
        hit = (keys[i] == t) & np.all(np.isfinite(self.written[i]), axis=1)
        angles[hit] = self.written[i[hit]]
        return angles


def joint_columns(clip: Clip, skeleton: Skeleton, t: Array) -> list[tuple[str, Array]]:
    """``(column, values)`` of each joint's world origin at times ``t``: ``NAME.px``, ``.py``
    (``.pz`` in 3D), in skeleton order."""
    axes = "xyz"[: skeleton.dim]
    if len(t) == 0:
        return [(f"{j.name}.p{a}", t) for j in skeleton.joints for a in axes]
    samples = clip.sample(t, sorted(skeleton.channels_used()))
    poses = skeleton.poses(samples, len(t), clip.angle_scale)
    return [(f"{j.name}.p{a}", np.broadcast_to(poses[k].t[i], (len(t),))) for k, j in enumerate(skeleton.joints)
            for i, a in enumerate(axes)]  # fmt: skip


def _has_frame(curve: object) -> bool:
    """Whether a path channel has an orientation (``orient`` set)."""
    return getattr(curve, "orient", "none") != "none"


class TableSpec:
    """What goes into a table: the channels (in file order), the representation, the joints'
    world origins (``joints``) and the derivatives (``derivative`` 0, 1 for velocities or 2 for
    accelerations too; ``angular``: the frame of rotations' angular velocity, world or body)."""

    def __init__(self, clip: Clip, names: list[str], rep: Representation, derivative: int = 0,
                 joints: bool = False, angular: str = "world") -> None:  # fmt: skip
        self.clip = clip
        self.names = names
        self.rep = rep
        self.derivative = derivative
        self.joints = joints
        self.angular = angular
        self.extra: Callable[[Array], list[tuple[str, Array]]] | None = None
        if self.joints:
            skeleton = self.clip.skeleton
            if skeleton is None:
                raise ClipError("--joints needs a skeleton, and this clip has none", file=self.clip.source)
            self.extra = lambda t: joint_columns(self.clip, skeleton, t)

    def header(self) -> list[str]:
        """The column names: ``t``, the channels', the joints', the derivatives'."""
        cols = ["t"]
        for name in self.names:
            ch = self.clip.channels[name]
            if ch.kind == "scalar":
                cols.append(name)
            elif ch.kind == "vector":
                cols += [f"{name}.{i}" for i in range(ch.dim)]
            elif ch.kind == "path":
                cols += [f"{name}.{i}" for i in range(ch.dim)]
                if _has_frame(ch.curve):
                    cols += [f"{name}.{s}" for s in self.rep.suffixes()]
            else:
                cols += [f"{name}.{s}" for s in self.rep.suffixes()]
        if self.extra is not None:
            cols += [c for c, _ in self.extra(np.zeros(0))]
        if self.derivative:
            for name in self.names:
                ch = self.clip.channels[name]
                if ch.kind == "scalar":
                    cols.append(f"{name}.d")
                elif ch.kind == "vector":
                    cols += [f"{name}.{i}.d" for i in range(ch.dim)]
                elif ch.kind == "path":
                    cols += [f"{name}.{i}.d" for i in range(ch.dim)]
                    if _has_frame(ch.curve):
                        cols += [f"{name}.wx", f"{name}.wy", f"{name}.wz"]
                    cols += [f"{name}.s", f"{name}.speed"]
                else:
                    cols += [f"{name}.wx", f"{name}.wy", f"{name}.wz"]
        if self.derivative >= 2:
            for name in self.names:
                ch = self.clip.channels[name]
                if ch.kind == "scalar":
                    cols.append(f"{name}.dd")
                elif ch.kind in ("vector", "path"):
                    cols += [f"{name}.{i}.dd" for i in range(ch.dim)]
                    if ch.kind == "path" and _has_frame(ch.curve):
                        cols += [f"{name}.dwx", f"{name}.dwy", f"{name}.dwz"]
                else:
                    cols += [f"{name}.dwx", f"{name}.dwy", f"{name}.dwz"]
        return cols

    def chunks(self, times: Iterable[Array]) -> Iterator[Array]:
        """Blocks ``(m, C)`` of the table, one per block of times, rotation columns continuous."""
        columns = {name: RotationColumns(self.rep, ch.curve, self.clip.angle_scale, ch.written_angles)
                   for name, ch in self.clip.channels.items() if isinstance(ch.curve, RotationChannel)}  # fmt: skip
        frames = {name: RotationColumns(self.rep, None, self.clip.angle_scale)
                  for name, ch in self.clip.channels.items() if ch.kind == "path" and _has_frame(ch.curve)}  # fmt: skip
        for t in times:
            values = self.clip.sample(t, self.names)
            blocks: list[Array] = [t[:, None]]
            for name in self.names:
                v = values[name]
                if name in columns:
                    v = columns[name](t, v)
                blocks.append(v.reshape(len(t), -1))
                if name in frames:
                    blocks.append(frames[name](t, self.clip.channels[name].curve.orientation(t)))  # type: ignore[union-attr]
            if self.extra is not None:
                blocks += [col.reshape(len(t), 1) for _, col in self.extra(t)]
            if self.derivative:
                d = self.clip.derivative(t, self.names, self.angular)
                blocks += [d[name].reshape(len(t), -1) for name in self.names]
            if self.derivative >= 2:
                dd = self.clip.second_derivative(t, self.names, self.angular)
                blocks += [dd[name].reshape(len(t), -1) for name in self.names]
            yield np.concatenate(blocks, axis=1) if blocks else np.zeros((len(t), 0))
