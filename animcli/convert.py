"""``animcli convert``: any orientation form to any other, row by row (see ``rotation_forms``)."""

from __future__ import annotations

from collections.abc import Iterable, Iterator

import numpy as np
from numpy.typing import NDArray

from . import rotations as rot
from .errors import ClipError
from .rotation_forms import Representation

Array = NDArray[np.float64]


def to_quat(form: Representation, rows: Array, scale: float) -> tuple[Array, list[str]]:
    """Quaternions ``(M, 4)`` from rows ``(M, width)`` (angles in units of ``scale`` radians),
    each checked by the form's input rule; notes about renormalising or projecting."""
    notes: dict[str, str] = {}  # one note per kind (the first row's words), not one per row
    checked = []
    for row in rows.tolist():
        clean, note = form.check(row)
        checked.append(clean)
        if note:
            notes.setdefault(note.split(" ")[0], note)
    return form.to_quat(np.array(checked, dtype=np.float64).reshape(-1, form.width), scale), list(notes.values())


def read_rows(lines: Iterable[str], source: str = "<stdin>") -> list[list[float]]:
    """One orientation per line: numbers separated by spaces or commas; blank lines and lines
    starting with ``#`` are skipped. ``ClipError`` names the first line that is not numbers."""
    rows = []
    for n, line in enumerate(lines, 1):
        line = line.replace(",", " ").strip()
        if not line or line.startswith("#"):
            continue
        try:
            rows.append([float(x) for x in line.split()])
        except ValueError:
            raise ClipError(f"expected numbers, found {line!r}", file=source, line=n) from None
    return rows


def format_rows(rows: Array, precision: int | None) -> Iterator[str]:
    """Each row as one line of space-separated numbers (shortest round trip, or ``precision``
    significant digits; ``-0.0`` as ``0.0``)."""
    from .number_text import number_formatter

    fmt = number_formatter(precision)
    for row in rows:
        yield " ".join(fmt(float(x) + 0.0) for x in row) + "\n"


def convert_rows(src: Representation, dst: Representation, rows: list[list[float]],
                 degrees: bool = True) -> tuple[Array, list[str]]:  # fmt: skip
    """Convert rows of numbers from ``src`` to ``dst`` (angles in degrees unless not ``degrees``);
    returns the rows and notes for warnings. Raises ``ClipError`` (file ``convert``) for a row of
    the wrong width, a non-finite number or a value that is no orientation."""
    width = src.width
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
