"""``animcli convert``: any orientation representation to any other, row by row."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import rotations as rot
from .output.table import Representation
from .rotation_input import axis_angle_input, matrix_input, quat_input

Array = NDArray[np.float64]
WIDTH = {"quat": 4, "matrix": 9, "rotvec": 3, "axis-angle": 4, "euler": 3, "rpy": 3}


def parse_form(text: str) -> Representation:
    """A representation name as in ``--rotations`` (``ValueError`` when unknown)."""
    return Representation.parse(text)


def to_quat(form: Representation, rows: Array, scale: float) -> tuple[Array, list[str]]:
    """Quaternions ``(M, 4)`` from rows ``(M, width)``; notes about renormalising or projecting."""
    notes: list[str] = []
    if form.kind == "quat":
        checked = [quat_input(row) for row in rows.tolist()]
        notes += sorted({"quaternion renormalised" for _, note in checked if note})
        return np.array([q for q, _ in checked]).reshape(-1, 4), notes
    if form.kind == "matrix":
        mats = []
        for row in rows:
            m, note = matrix_input(row.reshape(3, 3))
            mats.append(m)
            if note and "matrix not orthonormal: projected onto the nearest rotation" not in notes:
                notes.append("matrix not orthonormal: projected onto the nearest rotation")
        return rot.quat_from_matrix(np.array(mats).reshape(-1, 3, 3)), notes
    if form.kind == "axis-angle":
        for row in rows.tolist():
            axis_angle_input(row[:3], row[3])
    if form.kind == "rotvec":
        return rot.quat_from_rotvec(rows * scale), notes
    if form.kind == "axis-angle":  # checked above
        return rot.quat_from_axis_angle(rows[:, :3], rows[:, 3] * scale), notes
    if form.kind == "euler":
        return rot.quat_from_euler(rows * scale, form.order), notes
    return rot.quat_from_rpy(rows * scale), notes


def convert_rows(src: Representation, dst: Representation, rows: list[list[float]],
                 degrees: bool = True) -> tuple[Array, list[str]]:  # fmt: skip
    """Convert rows of numbers from ``src`` to ``dst`` (angles in degrees unless not ``degrees``);
    returns the rows and notes for warnings. Raises ``ClipError`` (file ``convert``) for a row of
    the wrong width, a non-finite number or a value that is no orientation."""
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
