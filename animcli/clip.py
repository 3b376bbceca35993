"""A loaded clip: its settings and its channels, ready to sample. No YAML here."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .curves.rotation import RotationChannel
from .curves.scalar import ScalarChannel
from .errors import ClipWarning

if TYPE_CHECKING:
    from .curves.path import PathChannel
    from .skeleton import Skeleton

Array = NDArray[np.float64]
UP_AXES = ("z", "y")  # the world axis that points up: animcli's own clips z, glTF and BVH y
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # -90° about x: z up -> y up
Z_UP_TO_Y_UP_Q = np.array([np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0])  # the same turn, w, x, y, z
Y_UP_TO_Z_UP = Z_UP_TO_Y_UP.T  # +90° about x: how render stands a y-up figure in its z-up frame
PATH_PARTS = ("orientation", "heading")  # what a skeleton may take from a path besides its position
FK_BLOCK = 4096  # samples per block of joint_positions (the chains being composed are held for one block)
NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*\Z")  # channel and joint names: safe as column names
_UNSAFE = re.compile(r"[^A-Za-z0-9_-]")


def channel_names(written: list[str | None], unnamed: str) -> list[str]:
    """Names from other tools (glTF nodes, BVH joints) as channel and joint names: characters outside
    ``[A-Za-z0-9_-]`` become ``_``, a leading digit or ``-`` gets a ``_`` in front, a missing name is
    ``<unnamed><index>``, and a name already taken (or ``t``) gets ``_2``, ``_3``, ... in order."""
    out: list[str] = []
    taken: set[str] = set()
    for i, raw in enumerate(written):
        name = _UNSAFE.sub("_", raw) if raw else f"{unnamed}{i}"
        if not re.match(r"[A-Za-z_]", name):
            name = "_" + name
        base, n = name, 1
        while name in taken or name == "t":
            n += 1
            name = f"{base}_{n}"
        taken.add(name)
        out.append(name)
    return out


class Channel:
    """One named channel: ``kind`` is ``scalar``, ``vector``, ``rotation`` or ``path``; ``dim`` its
    width (1, D, 4 quaternion components, or a path's 2 or 3 coordinates).

    (Plain classes here, not dataclasses: building those costs start-up time.)"""

    __slots__ = ("curve", "dim", "key_times", "kind", "modes", "name", "written_angles")

    def __init__(self, name: str, kind: str, curve: ScalarChannel | RotationChannel | PathChannel, dim: int,
                 key_times: Array, modes: Sequence[str], written_angles: Array | None = None) -> None:  # fmt: skip
        self.name = name
        self.kind = kind
        self.curve = curve
        self.dim = dim
        self.key_times = key_times
        self.modes = tuple(modes)  # per-key data a caller can reach is immutable
        self.written_angles = written_angles  # (K, 3) Euler keys as written in the channel's order, file units

    def __repr__(self) -> str:
        return f"Channel(name={self.name!r}, kind={self.kind!r}, dim={self.dim}, keys={len(self.key_times)})"


class Clip:
    """A clip of format 1. ``units`` applies to angles; times are seconds.

    ``sample(times)`` returns ``{name: array}`` with shapes ``(M,)`` (scalar), ``(M, D)``
    (vector) and ``(M, 4)`` (rotation, unit quaternions w, x, y, z).

    ``contents`` lists what else the source file holds (a glTF file's animations); ``marks``
    maps a channel's name to its line and column in the source. ``up`` is the world axis that
    points up, ``"z"`` (animcli's own clips by default) or ``"y"`` (glTF and BVH files).
    ``origins`` names where the source itself came from, as its header says (a clip that
    ``import`` wrote through a pipe: the file it was imported from).
    """

    def __init__(
        self,
        channels: dict[str, Channel],
        name: str = "",
        fps: float = 30.0,
        units: str = "degrees",
        start: float = 0.0,
        end: float = 0.0,
        source: str = "<clip>",
        warnings: list[ClipWarning] | None = None,
        skeleton: Skeleton | None = None,
        render: dict[str, Any] | None = None,
        rotation_info: dict[str, Any] | None = None,
        contents: list[str] | None = None,
        marks: Mapping[str, tuple[int, int]] | None = None,
        up: str = "z",
        origins: list[str] | None = None,
        verbatim: Mapping[str, str] | None = None,
    ) -> None:
        self.origins: list[str] = [] if origins is None else origins  # where the source itself came from
        # sections as the source file wrote them (``skeleton``, ``render``), each with a fingerprint of
        # what it describes: written back as they were while the clip's own data still matches them
        self._verbatim = {k: (text, self._fingerprint(k, skeleton, render or {}))
                          for k, text in (verbatim or {}).items()}  # fmt: skip
        if up not in UP_AXES:
            raise ValueError(f"up is one of {', '.join(UP_AXES)}, not {up!r}")
        self.up = up
        self.channels = channels
        self.name = name
        self.fps = fps
        self.units = units
        self.start = start
        self.end = end
        self.source = source
        self.warnings: list[ClipWarning] = [] if warnings is None else warnings
        self.skeleton = skeleton
        self.render: dict[str, Any] = {} if render is None else render
        self.rotation_info: dict[str, Any] = {} if rotation_info is None else rotation_info
        self.contents: list[str] = [] if contents is None else contents
        self.marks: Mapping[str, tuple[int, int]] = {} if marks is None else marks

    @staticmethod
    def _fingerprint(section: str, skeleton: Skeleton | None, render: Mapping[str, Any]) -> str:
        return repr(skeleton) if section == "skeleton" else repr(sorted(render.items(), key=lambda kv: kv[0]))

    @property
    def verbatim(self) -> dict[str, str]:
        """The ``skeleton:`` and ``render:`` sections as the source file wrote them, those whose data
        the clip still holds unchanged (a clip changed since loading is written from its data)."""
        return {k: text for k, (text, mark) in self._verbatim.items()
                if mark == self._fingerprint(k, self.skeleton, self.render)}  # fmt: skip

    def __repr__(self) -> str:
        return (f"Clip(name={self.name!r}, channels={list(self.channels)!r}, fps={self.fps}, units={self.units!r}, "
                f"start={self.start}, end={self.end}, source={self.source!r})")  # fmt: skip

    @property
    def angle_scale(self) -> float:
        """Radians per file unit of angle."""
        return float(np.pi / 180.0) if self.units == "degrees" else 1.0

    @classmethod
    def from_channels(
        cls,
        channels: Mapping[str, ScalarChannel | RotationChannel],
        *,
        name: str = "",
        fps: float = 30.0,
        units: str = "degrees",
        start: float | None = None,
        end: float | None = None,
        skeleton: Skeleton | None = None,
        render: Mapping[str, Any] | None = None,
        source: str = "<clip>",
        up: str = "z",
    ) -> Clip:
        """A clip built from curves, without YAML (importers, the reducer and large data use it).

        Names follow the clip grammar (letters, digits, ``_``, ``-``; ``t`` is reserved); a
        :class:`ScalarChannel` with ``(K, D)`` values is a vector channel. ``start``/``end``
        default to the earliest and latest key. ``ValueError`` for a bad name, an empty
        mapping, ``fps <= 0`` or unknown ``units``.
        """
        if not channels:
            raise ValueError("a clip needs at least one channel")
        if not (fps > 0 and np.isfinite(fps)):
            raise ValueError(f"fps must be a positive number, found {fps}")
        if units not in ("degrees", "radians"):
            raise ValueError(f"units must be degrees or radians, found {units!r}")
        built: dict[str, Channel] = {}
        for key, curve in channels.items():
            if not NAME_RE.match(key) or key == "t":
                raise ValueError(f"bad channel name {key!r}: letters, digits, _ and -, starting with a letter or _; "
                                 "'t' is reserved")  # fmt: skip
            if isinstance(curve, RotationChannel):
                built[key] = Channel(key, "rotation", curve, 4, curve.times, curve.modes)
            elif isinstance(curve, ScalarChannel):
                kind = "vector" if curve.vector else "scalar"
                built[key] = Channel(key, kind, curve, curve.values.shape[1], curve.times, curve.modes)
            else:
                raise ValueError(f"channel {key!r} is a {type(curve).__name__}, not a ScalarChannel or RotationChannel")
        first = min(float(c.key_times[0]) for c in built.values())
        last = max(float(c.key_times[-1]) for c in built.values())
        t0 = first if start is None else float(start)
        t1 = max(last if end is None else float(end), t0)
        return cls(built, name=name, fps=float(fps), units=units, start=t0, end=t1, source=source,
                   skeleton=skeleton, render=dict(render or {}), up=up)  # fmt: skip

    def sample(self, times: ArrayLike, names: list[str] | None = None) -> dict[str, Array]:
        """Values at ``times (M,)``: ``{name: (M,) | (M, D) | (M, 4) quaternions w, x, y, z}``
        for the channels ``names`` (all by default); a path gives its positions ``(M, D)``.

        ``names`` may also ask for a path's frame, as a skeleton binds it: ``NAME.orientation``
        (quaternions ``(M, 4)``) and ``NAME.heading`` (2D: the turn about z in file angle units);
        without ``names`` those the skeleton binds are included."""
        t = np.asarray(times, dtype=np.float64)
        out: dict[str, Array] = {}
        for name, ch in self.channels.items():
            if names is None or name in names:
                out[name] = ch.curve.sample(t)
        wanted = names if names is not None else sorted(self.skeleton.channels_used()) if self.skeleton else []
        for name in wanted:
            base, _, part = name.rpartition(".")
            ch = self.channels.get(base) if base else None  # type: ignore[assignment]
            if ch is not None and ch.kind == "path" and part in PATH_PARTS:
                path = ch.curve
                out[name] = path.orientation(t) if part == "orientation" else path.heading(t) / self.angle_scale  # type: ignore[union-attr]
        return out

    def joint_positions(self, times: ArrayLike) -> dict[str, Array]:
        """World origin of every skeleton joint at ``times (M,)``: ``{joint: (M, 2) | (M, 3)}``
        (the skeleton's dimension), in the clip's length units. ``ValueError`` without a skeleton."""
        if self.skeleton is None:
            raise ValueError("the clip has no skeleton")
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        used = sorted(self.skeleton.channels_used())
        joints, dim = self.skeleton.joints, self.skeleton.dim
        out = {j.name: np.empty((len(t), dim)) for j in joints}
        # block by block, so the samples and the chains being composed are held for one block only
        for a in range(0, len(t), FK_BLOCK):
            block = t[a : a + FK_BLOCK]
            for k, origin in self.skeleton.origins(self.sample(block, used), len(block), self.angle_scale):
                rows = out[joints[k].name][a : a + len(block)]
                for i in range(dim):
                    rows[:, i] = origin[i]
        return out

    def derivative(self, times: ArrayLike, names: list[str] | None = None, angular: str = "world") -> dict[str, Array]:
        """Time derivatives: value units per second, or angular velocity ``(M, 3)`` in the clip's
        angle units per second for rotation channels, in the ``world`` frame or the ``body``'s own
        (``R^T ω``)."""
        t = np.asarray(times, dtype=np.float64)
        out: dict[str, Array] = {}
        for name, ch in self.channels.items():
            if names is not None and name not in names:
                continue
            if isinstance(ch.curve, RotationChannel):
                w = ch.curve.angular_velocity(t) / self.angle_scale
                out[name] = _in_body(w, ch.curve.sample(t)) if angular == "body" else w
            elif ch.kind == "path":
                out[name] = self._path_derivative(ch.curve, t, angular)  # type: ignore[arg-type]
            else:
                out[name] = ch.curve.sample(t, derivative=True)
        return out

    def second_derivative(self, times: ArrayLike, names: list[str] | None = None,
                          angular: str = "world") -> dict[str, Array]:  # fmt: skip
        """Second time derivatives, the rate of :meth:`derivative`'s values (value units per s²;
        angular acceleration ``(M, 3)`` for rotations, in the frame ``angular`` names; a path's
        acceleration and, with a frame, its angular acceleration). Scalar and vector channels give
        it analytically (:meth:`ScalarChannel.sample` with ``order=2``: at a key, the segment
        leaving it); rotations and paths by a forward difference of the analytic first derivative
        over 1e-6 s (backward at and after the last key)."""
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        out = {}
        wanted = [n for n in self.channels if names is None or n in names]
        for name in wanted:
            curve = self.channels[name].curve
            if isinstance(curve, ScalarChannel):
                out[name] = curve.sample(t, order=2)
        rest = [n for n in wanted if n not in out]
        if not rest:
            return out
        h = 1e-6 * np.maximum(1.0, np.abs(t))
        now, later = self.derivative(t, rest, angular), self.derivative(t + h, rest, angular)
        earlier = self.derivative(t - h, rest, angular)
        for name in now:
            ch = self.channels[name]
            back = (t >= ch.key_times[-1])[:, None]
            a = np.where(back, earlier[name].reshape(len(t), -1), now[name].reshape(len(t), -1))
            b = np.where(back, now[name].reshape(len(t), -1), later[name].reshape(len(t), -1))
            if ch.kind == "path":  # velocity and angular velocity only (not s and speed)
                keep = ch.dim + (3 if getattr(ch.curve, "orient", "none") != "none" else 0)
                a, b = a[:, :keep], b[:, :keep]
            out[name] = ((b - a) / h[:, None]).reshape(now[name].shape if ch.kind == "scalar" else (len(t), -1))
        return out

    def _path_derivative(self, path: PathChannel, t: Array, angular: str = "world") -> Array:
        """A path's derivative columns ``(M, C)``: velocity, the frame's angular velocity (file
        angle units per second, when it has a frame), the distance along it and the speed."""
        t = t.reshape(-1)
        parts = [path.sample(t, derivative=True)]
        if path.orient != "none":
            w = path.angular_velocity(t) / self.angle_scale
            parts.append(_in_body(w, path.orientation(t)) if angular == "body" else w)
        rate = path.distance_rate(t)
        parts += [path.distance(t)[:, None], np.abs(rate)[:, None]]
        return np.concatenate(parts, axis=1)


def _in_body(w: Array, q: Array) -> Array:
    """World angular velocities ``(M, 3)`` in the body frame of orientations ``q (M, 4)``: ``R^T ω``."""
    from . import rotations as rot

    return rot.quat_rotate(rot.quat_conjugate(q), w)
