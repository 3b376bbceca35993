"""Sample tables: the columns of SPEC §2 and their CSV, TSV and JSON forms.

Numbers are written in the shortest form that reads back to the same float (Python's
``repr``), or with ``precision`` significant digits. Tables are built and written in chunks,
so a long table streams to a pipe and never sits whole in memory.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import IO

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot
from ..clip import Clip
from ..curves.rotation import RotationChannel
from ..rotation_forms import Representation
from .angle_columns import axis_angle_columns, continuous_rotvecs, continuous_triples
from .formatting import formatted_blocks, number_formatter, times_distinct

Array = NDArray[np.float64]
CHUNK = 65536


class RotationColumns:
    """One rotation channel's columns in ``rep``, continuous along time from block to block
    (see ``angle_columns``); angles in file units (``angle_scale`` radians each).

    An ``euler``-mode channel shown in its own order gives the angles it interpolates, so its
    written angles come back at its keys."""

    def __init__(self, rep: Representation, curve: RotationChannel, angle_scale: float,
                 written: Array | None = None) -> None:  # fmt: skip
        self.rep, self.curve, self.scale, self.written = rep, curve, angle_scale, written
        self.direct = rep.kind == "euler" and rep.order == curve.order and curve.interpolates_angles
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
            if self.direct:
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
        if self.written is None or len(t) == 0:
            return angles
        keys = self.curve.times
        i = np.clip(np.searchsorted(keys, t), 0, len(keys) - 1)
        hit = (keys[i] == t) & np.all(np.isfinite(self.written[i]), axis=1)
        angles[hit] = self.written[i[hit]]
        return angles


@dataclass
class TableSpec:
    """What goes into a table: the channels (in file order), the representation and extras."""

    clip: Clip
    names: list[str]
    rep: Representation
    derivative: bool = False
    extra: Callable[[Array], list[tuple[str, Array]]] | None = None

    def header(self) -> list[str]:
        cols = ["t"]
        for name in self.names:
            ch = self.clip.channels[name]
            if ch.kind == "scalar":
                cols.append(name)
            elif ch.kind == "vector":
                cols += [f"{name}.{i}" for i in range(ch.dim)]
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
                else:
                    cols += [f"{name}.wx", f"{name}.wy", f"{name}.wz"]
        return cols

    def chunks(self, times: Iterable[Array]) -> Iterator[Array]:
        """Blocks ``(m, C)`` of the table, one per block of times, rotation columns continuous."""
        columns = {name: RotationColumns(self.rep, ch.curve, self.clip.angle_scale, ch.written_angles)
                   for name, ch in self.clip.channels.items() if isinstance(ch.curve, RotationChannel)}  # fmt: skip
        for t in times:
            values = self.clip.sample(t, self.names)
            blocks: list[Array] = [t[:, None]]
            for name in self.names:
                v = values[name]
                if name in columns:
                    v = columns[name](t, v)
                blocks.append(v.reshape(len(t), -1))
            if self.extra is not None:
                blocks += [col.reshape(len(t), 1) for _, col in self.extra(t)]
            if self.derivative:
                d = self.clip.derivative(t, self.names)
                blocks += [d[name].reshape(len(t), -1) for name in self.names]
            yield np.concatenate(blocks, axis=1) if blocks else np.zeros((len(t), 0))


def write_delimited(fh: IO[str], header: list[str], blocks: Iterable[Array], sep: str, precision: int | None,
                    expected_rows: int = 0) -> None:  # fmt: skip
    """CSV (``sep=","``) or TSV rows, written block by block (each block flushed, for pipes)."""
    fh.write(sep.join(header) + "\n")
    for text in formatted_blocks(blocks, sep, precision, expected_rows):
        fh.write(text)
        fh.flush()


def write_json(fh: IO[str], header: list[str], blocks: Iterable[Array], precision: int | None) -> None:
    """One object with an array per column; non-finite numbers (an infinite slope) as null."""
    import json

    fmt = number_formatter(precision)
    data = [b for b in blocks if len(b)]
    table = np.concatenate(data) if data else np.zeros((0, len(header)))
    parts = []
    keep_t = precision is None or times_distinct(table[:, 0], precision) if len(header) else True
    for j, (name, col) in enumerate(zip(header, (table.T + 0.0).tolist(), strict=True)):
        f = fmt if j or keep_t else float.__repr__  # the time column tells the samples apart
        items = ",".join(f(x) if np.isfinite(x) else "null" for x in col)
        parts.append(f"{json.dumps(name)}:[{items}]")
    fh.write("{" + ",".join(parts) + "}\n")
