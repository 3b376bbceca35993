"""The rules for orientations as people write them, in one place for every reader.

The loader (keys and skeleton rotations) and ``animcli convert`` check written orientations
with these functions, so a value that one accepts the other accepts too. Each returns the
cleaned value and a note (or ``None``) for a warning, and raises ``ValueError`` with a message
fit for a location prefix when the value has no orientation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from . import rotations as rot

Array = NDArray[np.float64]
QUAT_TOLERANCE = 1e-3  # |length - 1| beyond this is renormalised with a warning (glTF-Validator's order);
# four-digit quaternions like 0.7071 0 0 0.7071 are normalised silently
MATRIX_TOLERANCE = 1e-6  # |RᵀR - I| beyond this is projected onto the nearest rotation, with a warning
MATRIX_FAR = 0.1  # |RᵀR - I| beyond this is no rotation at all: refused


def quat_input(q: Sequence[float]) -> tuple[list[float], str | None]:
    """A written quaternion (w, x, y, z) made unit length. The length is taken without overflow
    or underflow (``1e200 0 0 0`` and ``1e-200 0 0 0`` are both the identity); only a true zero or
    a non-finite component is refused."""
    w, x, y, z = q
    n2 = w * w + x * x + y * y + z * z
    if 1e-200 < n2 < 1e200:  # the usual case: no overflow or underflow in the squares
        length = math.sqrt(n2)
        unit = [w / length, x / length, y / length, z / length]
    else:
        if not all(math.isfinite(c) for c in q):
            raise ValueError("a quaternion's components must be finite")
        big = max(abs(c) for c in q)
        if big == 0:
            raise ValueError("a zero quaternion has no orientation")
        scaled = [c / big for c in q]
        length = math.hypot(*scaled)
        unit = [c / length for c in scaled]
        length *= big
    note = f"quaternion of length {length:.6g} renormalised" if abs(length - 1) > QUAT_TOLERANCE else None
    return unit, note


def matrix_input(m: Array) -> tuple[Array, str | None]:
    """A written 3×3 rotation matrix: refused when its determinant is not positive or it is far
    from every rotation (``|RᵀR - I| > 0.1``), projected onto the nearest rotation (polar
    decomposition) with a note when it is not orthonormal to 1e-6."""
    m = np.asarray(m, dtype=np.float64).reshape(3, 3)
    if not np.all(np.isfinite(m)):
        raise ValueError("a matrix's entries must be finite")
    det = float(np.linalg.det(m))
    if not det > 0:
        raise ValueError(f"det = {det:.6g} <= 0: a reflection or singular matrix is not a rotation")
    err = float(rot.orthonormality_error(m))
    if err > MATRIX_FAR:
        raise ValueError(f"not a rotation matrix (|RᵀR - I| = {err:.3g}, far from any rotation)")
    if err > MATRIX_TOLERANCE:
        return rot.nearest_rotation(m), f"matrix not orthonormal (|RᵀR - I| = {err:.3g}); projected onto the " \
            "nearest rotation"  # fmt: skip
    return m, None


def axis_angle_input(axis: Sequence[float], angle: float) -> None:
    """A written axis and angle: a zero axis is allowed only with a zero angle (the identity)."""
    if not (all(math.isfinite(c) for c in axis) and math.isfinite(angle)):
        raise ValueError("an axis and angle must be finite")
    if not any(axis) and angle != 0:
        raise ValueError("a zero axis with a non-zero angle has no direction to turn about")


# --- the same rules over whole arrays: which rows need the one-row rule -----------------------
# Each returns the rows that pass untouched, cleaned exactly as the one-row rule cleans them, and
# a mask of the rows to put through that rule (for its note or its refusal). The margins keep
# every row near a threshold on the one-row side, so both agree to the bit.

_MARGIN = 0.5


def quat_rows_input(q: Array) -> tuple[Array, NDArray[np.bool_]]:
    """Quaternions ``(K, 4)`` w, x, y, z: unit rows and the rows ``quat_input`` must see."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    n2 = w * w + x * x + y * y + z * z
    with np.errstate(invalid="ignore", over="ignore"):
        length = np.sqrt(n2)
        needs = ~(np.abs(length - 1) <= QUAT_TOLERANCE * _MARGIN)
        unit = q / np.where(needs, 1.0, length)[:, None]
    return unit, needs


def matrix_rows_input(m: Array) -> tuple[Array, NDArray[np.bool_]]:
    """Matrices ``(K, 9)`` row-major: the rows as they are and the rows ``matrix_input`` must see."""
    with np.errstate(invalid="ignore", over="ignore"):
        stack = np.nan_to_num(m.reshape(-1, 3, 3))
        err = rot.orthonormality_error(stack)
        needs = ~(err <= MATRIX_TOLERANCE * _MARGIN) | ~(np.linalg.det(stack) > 0.5) | ~np.all(np.isfinite(m), axis=1)
    return m, needs


def axis_angle_rows_input(rows: Array) -> tuple[Array, NDArray[np.bool_]]:
    """Axes and angles ``(K, 4)``: the rows as they are and the rows ``axis_angle_input`` must see."""
    needs = ~np.all(np.isfinite(rows), axis=1) | (~np.any(rows[:, :3] != 0, axis=1) & (rows[:, 3] != 0))
    return rows, needs
