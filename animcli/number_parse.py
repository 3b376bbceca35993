"""Numbers from text, fast and correctly rounded: whitespace-separated decimals to float64.

Mocap frames and other tables written with a fixed format (``%.4f``: ``-12.3456``) are read
as integers (the points removed, parsed by numpy's C integer reader at about three times the
speed of its float reader) and divided by ``10**k``. While the integer is below 2**53 and
``k <= 22`` both operands are exact, so the one IEEE division is the correctly rounded value,
the same double ``float()`` gives (Clinger's fast path). Anything else (numbers of different
lengths, exponents, 17 or more digits, ``inf``) is parsed by ``numpy.fromstring``, whose count
is checked (or held to the count the caller knows). Text is parsed in blocks of about a megabyte,
so the temporaries stay small whatever the file's size; a long table's second half is parsed by
a forked helper (:mod:`animcli.forked`) meanwhile.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterator
from typing import IO

import numpy as np
from numpy.typing import NDArray

from . import forked

Array = NDArray[np.float64]
BLOCK = 1 << 20  # bytes parsed at a time
PARALLEL_BYTES = 4 << 20  # a table this long is parsed by two processes
_EXACT = 2**53  # integers below this are exact doubles
_POW10 = 10.0 ** np.arange(23)  # exact doubles up to 1e22
_PLAIN_BYTES = b"0123456789.+- \t\r\n"  # the bytes of plain decimals and the spaces between them
_BREAK = re.compile(rb"[ \t\r\n]")
_NEWLINE = re.compile(rb"\n")
_PLACES = re.compile(rb"\.([0-9]*)")  # a point and the digits after it


def parse_numbers(data: bytes, expected: int | None = None) -> Array | None:
    """The whitespace-separated numbers of ``data`` as ``(N,)`` float64, each correctly rounded
    (as ``float()`` rounds it, ``-0`` kept negative); ``None`` when a token is no number, or when
    there are not ``expected`` numbers (a caller that knows how many there must be saves the
    count of tokens that otherwise guards against numpy's reader stopping quietly)."""
    parts = []
    for block in _blocks(data, _BREAK):
        parsed = _parse_block(block, counted=expected is None)
        if parsed is None:
            return None
        parts.append(parsed[0])
    values = parts[0] if len(parts) == 1 else np.concatenate(parts) if parts else np.zeros(0)
    return values if expected is None or len(values) == expected else None


def parse_rows(data: bytes, size: int, start: int = 0) -> tuple[Array, NDArray[np.intp]] | None:
    """Lines of numbers from ``data[start:]`` (a table such as BVH's MOTION): ``(values (size,),
    numbers on each line that has any)``, or ``None`` when a token is no number or there are not
    ``size`` numbers. The values are written into one array as the blocks are parsed (no second
    copy of anything large); a long table's second half is parsed by a forked helper process
    meanwhile, its numbers read from a pipe straight into the array."""
    out = np.empty(size)
    middle = _middle_line(data, start)
    helper = _fork_rows(data, middle) if middle is not None else None
    stop = len(data) if helper is None else middle
    mine = _rows_into(out, data, start, stop)  # type: ignore[arg-type]
    at = mine[0] if mine else size
    theirs: tuple[int, list[NDArray[np.intp]]] | None = (0, [])
    if helper is not None:
        try:
            theirs = _rows_from(helper, out, at)
        except OSError:  # the helper died: its half is parsed here
            theirs = _rows_into(out[at:], data, stop, len(data))  # type: ignore[arg-type]
    if mine is None or theirs is None or mine[0] + theirs[0] != size:
        return None
    counts = mine[1] + theirs[1]
    return out, np.concatenate(counts) if counts else np.zeros(0, dtype=np.intp)


def _rows_into(out: Array, data: bytes, start: int, stop: int) -> tuple[int, list[NDArray[np.intp]]] | None:
    """Parse the lines of ``data[start:stop]`` into ``out`` from its start: ``(numbers, numbers
    per non-blank line in blocks)``, or ``None`` (a bad token, or more numbers than ``out``)."""
    counts = []
    at = 0
    for block in _blocks(data, _NEWLINE, start, stop):
        parsed = _parse_block(block, with_ends=True)
        if parsed is None:
            return None
        values, ends = parsed
        if ends is None or at + len(values) > len(out):
            return None
        out[at : at + len(values)] = values
        at += len(values)
        text = np.frombuffer(block, dtype=np.uint8)
        lines = np.append(np.flatnonzero(text == 10), len(text))
        per_line = np.diff(np.searchsorted(ends, lines), prepend=0)
        counts.append(per_line[per_line > 0])
    return at, counts


def _middle_line(data: bytes, start: int) -> int | None:
    """Where a long table is cut in two (just after a newline near its middle), or ``None`` when
    it is short or no helper process can be forked here."""
    if len(data) - start < PARALLEL_BYTES or not forked.can_fork():
        return None
    cut = data.find(b"\n", start + (len(data) - start) // 2)
    return cut + 1 if 0 <= cut < len(data) - 1 else None


def _fork_rows(data: bytes, start: int) -> forked.Forked | None:
    """A forked helper parsing ``data[start:]``: it sends its count of numbers and of lines, then
    the numbers' bytes and the line counts (a count of -1: a bad token)."""

    def work(pipe: IO[bytes]) -> None:
        buffer = np.empty(len(data) // 2 + 1)  # at least two bytes a number: room for all
        parsed = _rows_into(buffer, data, start, len(data))
        if parsed is None:
            pipe.write(np.array([-1, 0], dtype=np.int64).tobytes())
            return
        counts = np.concatenate(parsed[1]) if parsed[1] else np.zeros(0, dtype=np.intp)
        pipe.write(np.array([parsed[0], len(counts)], dtype=np.int64).tobytes())
        pipe.write(buffer[: parsed[0]].tobytes())
        pipe.write(counts.astype(np.int64).tobytes())

    return forked.start(work)


def _rows_from(helper: forked.Forked, out: Array, at: int) -> tuple[int, list[NDArray[np.intp]]] | None:
    """The helper's numbers, read into ``out[at:]``, and its line counts; ``None`` when it found
    a bad token or they do not fit."""
    try:
        head = np.frombuffer(forked.read_exactly(helper.pipe, 16), dtype=np.int64)
        n, lines = int(head[0]), int(head[1])
        if n < 0 or at + n > len(out):
            return None
        view = memoryview(out[at : at + n]).cast("B")  # type: ignore[arg-type]
        got = 0
        while got < len(view):
            k = helper.pipe.readinto(view[got:])  # type: ignore[attr-defined]
            if not k:
                return None
            got += k
        counts = np.frombuffer(forked.read_exactly(helper.pipe, 8 * lines), dtype=np.int64).astype(np.intp)
        return n, [counts]
    finally:
        helper.close()


def _blocks(data: bytes, cut: re.Pattern[bytes], start: int = 0, stop: int | None = None) -> Iterator[bytes]:
    """``data[start:stop]`` in pieces of about ``BLOCK`` bytes, each ending just after a match of
    ``cut`` (``stop`` itself just after one, or the end)."""
    end = len(data) if stop is None else stop
    while start < end:
        found = cut.search(data, min(start + BLOCK, end), end)
        piece = found.start() + 1 if found else end
        yield data[start:piece]
        start = piece


def _parse_block(
    data: bytes, with_ends: bool = False, counted: bool = True
) -> tuple[Array, NDArray[np.intp] | None] | None:
    """One block's numbers, and with ``with_ends`` the position of each one's last byte;
    ``counted``: check numpy's reader read every token (else the caller checks the total)."""
    fast = _plain_decimals(data)
    if fast is not None:
        return fast
    if not data.strip():
        return np.zeros(0), np.zeros(0, dtype=np.intp)
    values = _strtod(data)
    if values is None:
        return None
    if not (with_ends or counted):
        return values, None
    ends = _token_ends(np.frombuffer(data, dtype=np.uint8))  # numpy's reader can stop quietly ("0 .")
    if len(ends) != len(values):
        return None
    return values, ends if with_ends else None


def _strtod(data: bytes) -> Array | None:
    """``numpy.fromstring``, its complaint about a token that is no number an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return np.fromstring(data, sep=" ")  # type: ignore[no-any-return]
        except (ValueError, DeprecationWarning):
            return None


def _token_ends(text: NDArray[np.uint8]) -> NDArray[np.intp]:
    """The position of each whitespace-separated token's last byte."""
    word = (text != 32) & (text != 10) & (text != 13) & (text != 9)
    last = word.copy()
    last[:-1] &= ~word[1:]
    return np.flatnonzero(last)


def _plain_decimals(data: bytes) -> tuple[Array, NDArray[np.intp]] | None:
    """The numbers and each one's last byte when the block is a fixed-point table: every token a
    sign, digits, a point and the same number ``k <= 22`` of digits after it, below 2**53 without
    the point (mocap frames, tables written with ``%.4f``); ``None`` otherwise. Text that is not
    such a table is refused by the cheapest test first (the points), since numpy's own reader is
    as fast as this one where each number needs its own scale."""
    if not data:
        return None
    head = _PLACES.findall(data, 0, 256)[:-1]  # the first numbers (the last may be cut off)
    if len({len(p) for p in head}) > 1:
        return None  # differing places in the first numbers: no fixed-point table, in microseconds
    text = np.frombuffer(data, dtype=np.uint8)
    dots = np.flatnonzero(text == 46)
    ends = _equal_places_ends(text, dots)
    if ends is None or data.translate(None, _PLAIN_BYTES) or not _signs_lead_digits(text):
        return None
    places = int(ends[0] - dots[0])
    if places > 22:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            digits = np.fromstring(data.translate(None, b"."), dtype=np.int64, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    # as many integers as points: no token without a point (two in one were refused above)
    if len(digits) != len(ends) or max(int(digits.max()), -int(digits.min())) >= _EXACT:
        return None
    values: Array = digits / _POW10[places]
    zero = np.flatnonzero(digits == 0)
    if len(zero):
        values[zero[_negative(text, ends[zero])]] = -0.0
    return values, ends


def _is_digit(c: NDArray[np.uint8]) -> NDArray[np.bool_]:
    return (c - np.uint8(48)) < 10  # type: ignore[no-any-return]


def _signs_lead_digits(text: NDArray[np.uint8]) -> bool:
    """Whether every sign starts a token and is followed by a digit or by a point and a digit
    (numpy's integer reader would take ``-`` alone as 0 and ``- 6`` as -6)."""
    signs = np.flatnonzero((text == 45) | (text == 43))
    if not len(signs):
        return True
    n = len(text)
    if signs[-1] + 1 >= n or (signs[0] > 0 and not np.all(text[signs[signs > 0] - 1] <= 32)):
        return False  # only spaces and number bytes are left: <= 32 is a space
    after = text[signs + 1]
    ok = _is_digit(after)
    if ok.all():
        return True
    point = np.flatnonzero(~ok)
    at = signs[point] + 2
    return bool(np.all(after[point] == 46) and np.all(at < n) and np.all(_is_digit(text[np.minimum(at, n - 1)])))


def _equal_places_ends(text: NDArray[np.uint8], dots: NDArray[np.intp]) -> NDArray[np.intp] | None:
    """Each token's last byte when every token holds one point followed by the same number of
    digits (a fixed-point table): no token search needed. ``None`` when that is not so."""
    if not len(dots):
        return None
    n = len(text)
    k = 0
    while dots[0] + k + 1 < n and 48 <= text[dots[0] + k + 1] <= 57:
        k += 1
    ends = dots + k
    if ends[-1] >= n:
        return None
    if k == 0 and (dots[0] == 0 or not _is_digit(text[dots - 1]).all()):
        return None  # a point with no digit after it needs one before it: "." alone is no number
    for j in range(1, k + 1):
        if not _is_digit(text[dots + j]).all():
            return None
    if not np.all(text[ends[:-1] + 1] <= 32) or (ends[-1] + 1 < n and text[ends[-1] + 1] > 32):
        return None
    return ends


def _negative(text: NDArray[np.uint8], ends: NDArray[np.intp]) -> NDArray[np.bool_]:
    """Which zero-valued tokens ending at ``ends`` are written with a minus sign: walk back over
    their zeros and point to the byte before."""
    at = ends.copy()
    inside = np.ones(len(at), dtype=bool)
    while True:
        c = text[at]
        inside &= (c == 48) | (c == 46)
        if not inside.any():
            break
        at[inside] -= 1
        inside &= at >= 0
        at[at < 0] = 0
    return text[at] == 45  # type: ignore[no-any-return]
