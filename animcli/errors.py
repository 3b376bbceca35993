"""The one exception family of the library, and the warnings it collects."""

from __future__ import annotations

from collections.abc import Iterable
from typing import NamedTuple


class AnimcliError(Exception):
    """The base of every error animcli raises on purpose; the command line prints its one-line
    ``str()`` and exits with ``exit_code`` (1: bad input or failed work, 2: bad usage)."""

    exit_code = 1


class UsageError(AnimcliError):
    """Options that contradict each other or ask for the impossible (exit 2)."""

    exit_code = 2


class LimitError(AnimcliError):
    """The job asks for more than a safety limit allows (too many samples or frames)."""


class OutputError(AnimcliError):
    """The output could not be written (a missing folder, no permission, a full disk)."""


class ClipError(AnimcliError):
    """A clip that cannot be used, with where it went wrong.

    ``file``, ``line`` and ``col`` (1-based, ``None`` when unknown) point into the source text;
    ``where`` is the path inside the document, like ``channels.theta1.keys[2].t``.
    ``str(err)`` is the one-line form ``FILE:LINE:COL: WHERE: WHAT``.
    """

    def __init__(
        self, message: str, *, file: str = "<clip>", line: int | None = None, col: int | None = None, where: str = ""
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.col = col
        self.where = where

    def __str__(self) -> str:
        parts = [self.file]
        if self.line is not None:
            parts.append(str(self.line))
            if self.col is not None:
                parts.append(str(self.col))
        head = ":".join(parts)
        return f"{head}: {self.where}: {self.message}" if self.where else f"{head}: {self.message}"


class ClipWarning(NamedTuple):
    """Something in a clip that works but is probably not what its author meant."""

    message: str
    file: str = "<clip>"
    line: int | None = None
    col: int | None = None
    where: str = ""
    code: str = "warning"  # what kind of surprise, for machines (``check --format json``)
    level: str = "warning"  # or "info": worth knowing, never a problem (``check --strict`` passes)

    def __str__(self) -> str:
        return str(ClipError(self.message, file=self.file, line=self.line, col=self.col, where=self.where))


ALIASES = {  # names people type for the names animcli uses
    "quaternion": "quat", "quaternions": "quat", "q": "quat", "wxyz": "quat", "euler_angles": "euler",
    "eulers": "euler", "rotation_vector": "rotvec", "rot_vec": "rotvec", "exp": "rotvec", "expmap": "rotvec",
    "rotation_matrix": "matrix", "mat": "matrix", "axis_angle": "axis", "value": "v", "time": "t",
    "values": "v", "times": "t", "interpolation": "interp", "extrapolation": "extrapolate", "rot": "rotation",
    "vec": "vector", "float": "scalar", "number": "scalar", "loop": "cycle", "repeat": "cycle",
    "clamp": "constant", "hold": "constant", "mirror": "pingpong", "ping-pong": "pingpong", "bounce": "pingpong",
}  # fmt: skip


def unknown(word: str, choices: Iterable[str], listing: str = "") -> str:
    """The tail of an "unknown value" message: the nearest valid name and what is valid (all of
    them when few, else the nearest three and the ``animcli list LISTING`` that shows the rest)."""
    import difflib

    options = list(choices)
    alias = ALIASES.get(word)
    if alias is not None:
        return f" (did you mean {alias!r}?)"
    hint = suggestion(word, options)
    if len(options) <= 12:
        return f"{hint}; expected one of {', '.join(options)}"
    near = difflib.get_close_matches(word, options, n=3, cutoff=0.0)
    where = f"animcli list {listing}" if listing else "animcli list"
    return f"{hint}; the nearest are {', '.join(near)} ({where} shows all {len(options)})"


def suggestion(word: str, choices: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices``, or an empty string."""
    import difflib

    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def counted(n: int, noun: str) -> str:
    """``1 key``, ``2 keys``, ``20,000 frames``: a count with its noun in the right number."""
    return f"{n:,} {noun}" if n == 1 else f"{n:,} {noun}s"
