"""``animcli convert``: any orientation representation to any other, row by row."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import rotations as rot
from .output.table import Representation

Array = NDArray[np.float64]
WIDTH = {"quat": 4, "matrix": 9, "rotvec": 3, "axis-angle": 4, "euler": 3, "rpy": 3}


def parse_form(text: str) -> Representation:
    """A representation name as in ``--rotations`` (``ValueError`` when unknown)."""
    return Representation.parse(text)


def to_quat(form: Representation, rows: Array, scale: float) -> tuple[Array, list[str]]:
    """Quaternions ``(M, 4)`` from rows ``(M, width)``; notes about renormalising or projecting."""
    notes: list[str] = []
    if form.kind == "quat":
        n = np.linalg.norm(rows, axis=1)
        if np.any(n == 0):
            raise ValueError("a zero quaternion has no orientation")
        if np.any(np.abs(n - 1) > 1e-6):
            notes.append("quaternion renormalised")
        return rows / n[:, None], notes
    if form.kind == "matrix":
        m = rows.reshape(-1, 3, 3)
        if np.any(np.linalg.det(m) <= 0):
            raise ValueError("matrix has det <= 0: a reflection or singular matrix is not a rotation")
        if np.any(rot.orthonormality_error(m) > 1e-6):
            notes.append("matrix not orthonormal: projected onto the nearest rotation")
            m = rot.nearest_rotation(m)
        return rot.quat_from_matrix(m), notes
    if form.kind == "rotvec":
        return rot.quat_from_rotvec(rows * scale), notes
    if form.kind == "axis-angle":
        return rot.quat_from_axis_angle(rows[:, :3], rows[:, 3] * scale), notes
    if form.kind == "euler":
        return rot.quat_from_euler(rows * scale, form.order), notes
    return rot.quat_from_rpy(rows * scale), notes


def convert_rows(src: Representation, dst: Representation, rows: list[list[float]],
                 degrees: bool = True) -> tuple[Array, list[str]]:  # fmt: skip
    """Convert rows of numbers from ``src`` to ``dst``; raises ``ValueError`` on a bad row."""
    from .errors import ClipError

    width = WIDTH[src.kind]
    for i, row in enumerate(rows, 1):
        if len(row) != width:
            raise ClipError(f"row {i}: {src.kind} takes {width} numbers, found {len(row)}", file="convert")
    data = np.array(rows, dtype=np.float64).reshape(-1, width)
    if not np.all(np.isfinite(data)):
        raise ClipError("numbers must be finite", file="convert")
    scale = np.pi / 180 if degrees else 1.0
    try:
        q, notes = to_quat(src, data, scale)
    except ValueError as exc:
        raise ClipError(str(exc), file="convert") from None
    if dst.kind in ("euler", "rpy"):
        _, lock = rot.euler_from_quat_gimbal(q, dst.order if dst.kind == "euler" else "xyz")
        if np.any(lock):
            notes.append("gimbal lock: the third angle is set to 0")
    return dst.convert(q, scale), notes
