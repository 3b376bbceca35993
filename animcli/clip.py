"""A loaded clip: its settings and its channels, ready to sample. No YAML here."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .curves.rotation import RotationChannel
from .curves.scalar import ScalarChannel
from .errors import ClipWarning

if TYPE_CHECKING:
    from .skeleton import Skeleton

Array = NDArray[np.float64]


@dataclass
class Channel:
    """One named channel: ``kind`` is ``scalar``, ``vector`` or ``rotation``; ``dim`` its width
    (1, D or 4 quaternion components)."""

    name: str
    kind: str
    curve: ScalarChannel | RotationChannel
    dim: int
    key_times: Array
    modes: list[str]
    written_angles: Array | None = None  # (K, 3) Euler keys as written in the channel's order, file units; NaN rows


@dataclass
class Clip:
    """A clip of format 1. ``units`` applies to angles; times are seconds.

    ``sample(times)`` returns ``{name: array}`` with shapes ``(M,)`` (scalar), ``(M, D)``
    (vector) and ``(M, 4)`` (rotation, unit quaternions w, x, y, z).
    """

    channels: dict[str, Channel]
    name: str = ""
    fps: float = 30.0
    units: str = "degrees"
    start: float = 0.0
    end: float = 0.0
    source: str = "<clip>"
    warnings: list[ClipWarning] = field(default_factory=list)
    skeleton: Skeleton | None = None
    render: dict[str, Any] = field(default_factory=dict)
    rotation_info: dict[str, Any] = field(default_factory=dict)

    @property
    def angle_scale(self) -> float:
        """Radians per file unit of angle."""
        return float(np.pi / 180.0) if self.units == "degrees" else 1.0

    def sample(self, times: ArrayLike, names: list[str] | None = None) -> dict[str, Array]:
        t = np.asarray(times, dtype=np.float64)
        out: dict[str, Array] = {}
        for name, ch in self.channels.items():
            if names is None or name in names:
                out[name] = ch.curve.sample(t)
        return out

    def derivative(self, times: ArrayLike, names: list[str] | None = None) -> dict[str, Array]:
        """Time derivatives: value units per second, or world angular velocity ``(M, 3)`` in
        the clip's angle units per second for rotation channels."""
        t = np.asarray(times, dtype=np.float64)
        out: dict[str, Array] = {}
        for name, ch in self.channels.items():
            if names is not None and name not in names:
                continue
            if isinstance(ch.curve, RotationChannel):
                out[name] = ch.curve.angular_velocity(t) / self.angle_scale
            else:
                out[name] = ch.curve.sample(t, derivative=True)
        return out
