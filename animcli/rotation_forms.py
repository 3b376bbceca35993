"""The table of rotation forms: the one place that knows how each way of writing an orientation
is read, written, checked and named.

A form has a name (as in ``--rotations``, ``convert`` and clip keys), a width, its column
suffixes, which of its numbers are angles, conversions to and from unit quaternions
(``(M, 4)`` w, x, y, z) on whole arrays, and the input rule of ``rotation_input`` for written
values. :class:`Representation` is a form with its Euler order (``euler:ZXY``). The loader,
``convert``, ``--rotations`` and the sample tables all read this table; a new form is one
entry here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from . import rotations as rot
from .rotation_input import (
    axis_angle_input,
    axis_angle_rows_input,
    matrix_input,
    matrix_rows_input,
    quat_input,
    quat_rows_input,
)

Array = NDArray[np.float64]


def _quat_rows(rows: Array, order: str) -> Array:
    return rows


def _xyzw_rows(rows: Array, order: str) -> Array:
    return np.roll(rows, 1, axis=-1)


def _from_xyzw(q: Array, order: str) -> Array:
    return np.roll(q, -1, axis=-1)


def _matrix_rows(rows: Array, order: str) -> Array:
    return rot.quat_from_matrix(rows.reshape(-1, 3, 3))


def _axis_angle_rows(rows: Array, order: str) -> Array:
    return rot.quat_from_axis_angle(rows[:, :3], rows[:, 3])


def _axis_angle_of(q: Array, order: str) -> Array:
    axis, angle = rot.axis_angle_from_quat(q)
    return np.concatenate((axis, angle[:, None]), axis=1)


def _check_xyzw(row: list[float]) -> tuple[list[float], str | None]:
    q, note = quat_input([row[3], row[0], row[1], row[2]])
    return [q[1], q[2], q[3], q[0]], note


def _check_xyzw_rows(rows: Array) -> tuple[Array, NDArray[np.bool_]]:
    unit, needs = quat_rows_input(rows[:, [3, 0, 1, 2]])
    return unit[:, [1, 2, 3, 0]], needs


def _check_matrix(row: list[float]) -> tuple[list[float], str | None]:
    m, note = matrix_input(np.array(row))
    return m.reshape(-1).tolist(), note


def _check_axis_angle(row: list[float]) -> tuple[list[float], str | None]:
    axis_angle_input(row[:3], row[3])
    return row, None


class RotationForm(NamedTuple):
    """One way of writing an orientation. ``angles`` is ``none``, ``all`` or ``last`` (which
    numbers are angles, in the clip's units); ``key`` is its field name in a clip's keys."""

    name: str
    width: int
    suffixes: tuple[str, ...]
    angles: str
    to_quat: Callable[[Array, str], Array]  # rows (M, width), angles in radians -> (M, 4)
    from_quat: Callable[[Array, str], Array]  # (M, 4) -> principal rows (M, width), radians
    help: str
    check: Callable[[list[float]], tuple[list[float], str | None]] | None = None
    key: str = ""
    ordered: bool = False  # takes an Euler order (euler:ORDER)
    continuity: str = "none"  # how columns stay continuous along time: sign, euler, rotvec, axis-angle, none
    check_rows: Callable[[Array], tuple[Array, NDArray[np.bool_]]] | None = None  # ``check`` on (K, width)

    @property
    def key_field(self) -> str:
        """The key's field name in a clip (``axis`` for axis-angle)."""
        return self.key or self.name

    def checked_rows(self, rows: Array) -> tuple[Array, NDArray[np.bool_]]:
        """Rows ``(K, width)`` through the input rule at once: the cleaned rows, and a mask of the
        rows that must go through :meth:`checked` one by one (for a note or a refusal)."""
        if self.check_rows is None:
            return rows, ~np.all(np.isfinite(rows), axis=1)
        return self.check_rows(rows)

    def checked(self, row: list[float]) -> tuple[list[float], str | None]:
        """One written row through the form's input rule: the clean row and a note for a warning
        (``ValueError`` when it is no orientation)."""
        return self.check(row) if self.check else (row, None)

    @property
    def angle_mask(self) -> tuple[bool, ...]:
        """Which of the ``width`` numbers are angles (in the clip's units)."""
        return tuple(self.angles == "all" or (self.angles == "last" and i == self.width - 1) for i in range(self.width))


def _table(*forms: RotationForm) -> dict[str, RotationForm]:
    return {f.name: f for f in forms}


ROTATION_FORM_TABLE: dict[str, RotationForm] = _table(
    RotationForm("quat", 4, ("w", "x", "y", "z"), "none", _quat_rows, _quat_rows,
                 "unit quaternion w, x, y, z (renormalised on input)", quat_input, continuity="sign",
                 check_rows=quat_rows_input),
    RotationForm("xyzw", 4, ("x", "y", "z", "w"), "none", _xyzw_rows, _from_xyzw,
                 "unit quaternion x, y, z, w (glTF, ROS and SciPy order)", _check_xyzw, continuity="sign",
                 check_rows=_check_xyzw_rows),
    RotationForm("matrix", 9, tuple(f"m{i}{j}" for i in range(3) for j in range(3)), "none", _matrix_rows,
                 lambda q, order: rot.matrix_from_quat(q).reshape(len(q), 9),
                 "3x3 rotation matrix, row-major (projected if nearly orthonormal)", _check_matrix,
                 check_rows=matrix_rows_input),
    RotationForm("rotvec", 3, ("rx", "ry", "rz"), "all", lambda r, o: rot.quat_from_rotvec(r),
                 lambda q, o: rot.rotvec_from_quat(q), "rotation vector (exponential map): axis times angle",
                 continuity="rotvec"),
    RotationForm("axis-angle", 4, ("ax", "ay", "az", "angle"), "last", _axis_angle_rows, _axis_angle_of,
                 "axis (any length) and angle", _check_axis_angle, key="axis", continuity="axis-angle",
                 check_rows=axis_angle_rows_input),
    RotationForm("euler", 3, ("e1", "e2", "e3"), "all", lambda r, o: rot.quat_from_euler(r, o),
                 lambda q, o: rot.euler_from_quat(q, o), "Euler angles in ORDER (euler:ZYX; lower case extrinsic)",
                 ordered=True, continuity="euler"),
    RotationForm("rpy", 3, ("e1", "e2", "e3"), "all", lambda r, o: rot.quat_from_rpy(r),
                 lambda q, o: rot.rpy_from_quat(q), "roll, pitch, yaw: Rz(yaw) Ry(pitch) Rx(roll)", continuity="euler"),
)  # fmt: skip
FORM_NAMES = tuple(f"{n}:ORDER" if f.ordered else n for n, f in ROTATION_FORM_TABLE.items())


FORM_ALIASES = {"quat-xyzw": "xyzw", "quat-wxyz": "quat"}  # the names robotics and graphics users type


class Representation(NamedTuple):
    """A rotation form with its Euler order, as ``--rotations`` and ``convert`` name it:
    ``quat``, ``xyzw``, ``matrix``, ``rotvec``, ``axis-angle``, ``euler:ORDER`` or ``rpy``."""

    kind: str
    order: str = ""

    @classmethod
    def parse(cls, text: str) -> Representation:
        """The representation named ``text``; ``ValueError`` (listing the valid names) else."""
        kind, _, order = text.partition(":")
        kind = FORM_ALIASES.get(kind, kind)
        form = ROTATION_FORM_TABLE.get(kind)
        if form is not None and form.ordered:
            rot.check_euler_order(order or "ZYX")
            return cls(kind, order or "ZYX")
        if form is not None and not order:
            return cls(kind)
        raise ValueError(f"unknown rotation representation {text!r}; expected one of {', '.join(FORM_NAMES)}")

    @property
    def form(self) -> RotationForm:
        """The form table's entry."""
        return ROTATION_FORM_TABLE[self.kind]

    @property
    def width(self) -> int:
        """How many numbers a row has."""
        return self.form.width

    def suffixes(self) -> list[str]:
        """The column suffixes, ``name.w`` ... ``name.z`` for ``quat``."""
        return list(self.form.suffixes)

    def angle_columns(self) -> NDArray[np.bool_]:
        """Which of the ``width`` numbers are angles (in the clip's units)."""
        return np.array(self.form.angle_mask)

    def convert(self, q: Array, angle_scale: float) -> Array:
        """Quaternions ``(M, 4)`` to principal rows ``(M, width)``, angles in file units
        (``angle_scale`` radians each)."""
        rows = self.form.from_quat(q, self.order)
        return np.where(self.angle_columns(), rows / angle_scale, rows)

    def to_quat(self, rows: Array, angle_scale: float) -> Array:
        """Rows ``(M, width)`` (angles in file units) to unit quaternions ``(M, 4)``; rows are
        expected to have passed :meth:`check`."""
        rows = np.where(self.angle_columns(), rows * angle_scale, rows)
        return self.form.to_quat(rows, self.order)

    def check(self, row: list[float]) -> tuple[list[float], str | None]:
        """The form's input rule for one written row (``ValueError`` when it is no orientation)."""
        return self.form.checked(row)
