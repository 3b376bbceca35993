"""Shortest round-trip text of many doubles at once: the characters of Python's ``repr``, by array.

CPython's ``repr`` of a float (David Gay's shortest round trip) costs about a microsecond a
number; a table of joint positions has millions. Here the same digits come from numpy
operations on whole blocks, exactly, in about a third of that:

- a double ``a`` with decimal exponent ``e`` (``10**e <= a < 10**(e+1)``) is scaled by
  ``10**k``, ``k = 16 - e``, as ``hi + lo`` exactly (Dekker's product; ``10**k`` is exact for
  ``k <= 22``), so ``hi`` is an integer above 2**53 and ``lo`` the rest;
- the nearest 17-, 16- and 15-digit decimals ``D_p`` follow from integer parts of ``hi`` and
  comparisons of ``lo`` with integers; ``D_p`` reads back as ``a`` when ``10**(17-p) D_p`` is
  within half a unit in the last place of ``a``, scaled by ``10**k`` (an exact double, as is
  every bound it is compared with), a read-back landing exactly halfway keeping ``a`` when its
  last bit is 0 (round half to even, as the reader does);
- the shortest ``p`` that reads back is ``repr``'s: a decimal of at most 15 digits that reads
  back is the only 15-digit one that can, so it is the nearest; at 16 digits ``repr`` takes
  the nearest of those that read back, which is ``D_16``;
- the text is laid out per exponent with fixed columns (``repr`` writes ``1e-05`` and
  ``1e+16`` in exponent form; those, ``nan``, ``inf`` and the rare decimals exactly halfway
  between two candidates are left to ``repr`` itself).

The result is checked against ``repr`` on random doubles of every magnitude in the tests.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

CHUNK = 1 << 15  # numbers laid out at a time (about 1 MB of work arrays)
WIDTH = 25  # bytes a number's row holds: the longest repr of a double (24) and its separator
E_MIN, E_MAX = -4, 14  # decimal exponents written here; repr uses fixed notation for -4 <= e < 16
_ZERO, _OTHER = 99, 100  # groups for 0.0 and for what is left to repr
_SPLIT = 134217729.0  # 2**27 + 1, Dekker's splitter
_FOURS = np.arange(10_000)
# "0000".."9999" as 4-byte words, and the trailing zeros of each written with 4 digits
_QUADS = ((_FOURS[:, None] // np.array([1000, 100, 10, 1])) % 10 + 48).astype(np.uint8).view("<u4").ravel()
_TRAILING_ZEROS = sum((_FOURS % 10**j == 0).astype(np.int8) for j in range(1, 5))
_columns = np.arange(WIDTH)
# _KEEP[code]: 0xFF on the bytes a row keeps, code = last + WIDTH * (no sign): columns
# 0|1 .. last (the separator's column)
_kept = (_columns[None, None, :] >= np.arange(2)[:, None, None]) & (_columns[None, None, :] <= _columns[None, :, None])
_KEEP = np.where(_kept, np.uint8(255), np.uint8(0)).reshape(2 * WIDTH, WIDTH).view(f"V{WIDTH}").ravel()


def repr_lines(block: NDArray[np.float64], sep: str = ",") -> str:
    """Rows of ``block (m, C)`` as lines of ``C`` numbers joined by ``sep`` (one ASCII character),
    each line ending in a newline; every number is written exactly as ``repr(float(x))`` would,
    except that ``-0.0`` is written ``0.0``."""
    with np.errstate(invalid="ignore"):  # a signalling NaN stays NaN
        values = np.ascontiguousarray(block, dtype=np.float64) + 0.0
    m, width = values.shape
    if m == 0 or width == 0:
        return "\n" * m
    rows = max(1, CHUNK // width)
    seps = np.full(rows * width, ord(sep), np.uint8)
    seps[width - 1 :: width] = 10
    flat = values.reshape(-1)
    step = rows * width
    pieces = [_text(flat[i : i + step], seps[: min(step, flat.shape[0] - i)]) for i in range(0, flat.shape[0], step)]
    return np.concatenate(pieces).tobytes().decode("ascii")


def _text(x: NDArray[np.float64], seps: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """``x (N,)`` (no ``-0.0``) as ASCII bytes, each number followed by its ``seps`` byte."""
    n = x.shape[0]
    a = np.abs(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        e_float = np.floor(np.log10(a))
    exps = np.where((e_float >= E_MIN) & (e_float <= E_MAX), e_float, _OTHER).astype(np.int8)
    exps[a == 0] = _ZERO
    # numbers grouped by exponent (a stable order, undone at the end) so that each group's
    # scale and layout are constants
    order = np.argsort(exps, kind="stable")
    sorted_exps = exps[order]
    sorted_a = a[order]
    bounds = (np.flatnonzero(np.diff(sorted_exps)) + 1).tolist()
    groups = [(s, t, int(sorted_exps[s])) for s, t in zip([0, *bounds], [*bounds, n], strict=True)]
    digits = np.zeros(n, np.int64)
    sure = np.ones(n, bool)
    for s, t, e in groups:
        if e == _OTHER:
            sure[s:t] = False
        elif e != _ZERO:
            digits[s:t], sure[s:t] = _shortest_digits(sorted_a[s:t], e)
    chars, significant = _digit_chars(digits)
    rows = np.empty((n, WIDTH), np.uint8)
    rows[:, 0] = 45  # "-", kept for negative numbers
    last = np.zeros(n, np.int64)  # the separator's column
    for s, t, e in groups:
        if e == _ZERO:
            rows[s:t, 1:4] = (48, 46, 48)  # 0.0
            last[s:t] = 4
        elif e == _OTHER:
            continue
        elif e >= 0:  # integer digits, the point, the other digits (at least one)
            whole = e + 1
            rows[s:t, 1 : 1 + whole] = chars[s:t, :whole]
            rows[s:t, 1 + whole] = 46
            rows[s:t, 2 + whole : 19] = chars[s:t, whole:]
            last[s:t] = 2 + whole + np.maximum(significant[s:t] - whole, 1)
        else:  # 0.000 then the digits
            zeros = -e - 1
            rows[s:t, 1:3] = (48, 46)
            rows[s:t, 3 : 3 + zeros] = 48
            rows[s:t, 3 + zeros : 20 + zeros] = chars[s:t]
            last[s:t] = 3 + zeros + significant[s:t]
    rows.reshape(-1)[np.arange(0, n * WIDTH, WIDTH) + last] = seps[order]
    rows &= _KEEP[last + WIDTH * (x[order] >= 0)].view(np.uint8).reshape(n, WIDTH)
    placed = np.empty(n, f"V{WIDTH}")
    placed[order] = rows.view(f"V{WIDTH}").ravel()
    text = placed.view(np.uint8).reshape(n, WIDTH)
    if not sure.all():
        left = np.sort(order[~sure])
        written = [repr(v) for v in x[left].tolist()]
        padded = "".join(w.ljust(WIDTH, "\0") for w in written).encode("ascii")
        text[left] = np.frombuffer(padded, np.uint8).reshape(-1, WIDTH)
        text[left, [len(w) for w in written]] = seps[left]
    return text[text != 0]


def _shortest_digits(a: NDArray[np.float64], e: int) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """For positive doubles ``a`` of decimal exponent ``e``: their shortest round-trip digits as
    a 17-digit integer (trailing zeros pad it), and where that is decided exactly (elsewhere
    the caller asks ``repr``)."""
    k = 16 - e
    scale = 10.0**k
    c = _SPLIT * scale
    s_hi = c - (c - scale)
    s_lo = scale - s_hi
    c = _SPLIT * a
    a_hi = c - (c - a)
    a_lo = a - a_hi
    hi = a * scale  # a * 10**k == hi + lo exactly
    lo = ((a_hi * s_hi - hi) + a_hi * s_lo + a_lo * s_hi) + a_lo * s_lo
    whole = hi.astype(np.int64)
    rounded_lo = np.rint(lo)
    digits = whole + rounded_lo.astype(np.int64)  # D_17
    # D_p reads back as a when unit * D_p - a * 10**k = m - lo lies in (-half_down, half_up)
    half_up = np.spacing(a) * (0.5 * scale)  # above 0.55: 17 digits always read back
    power_of_two = (a.view(np.int64) & ((1 << 52) - 1)) == 0
    half_down = np.where(power_of_two, half_up * 0.5, half_up) if power_of_two.any() else half_up
    tie = np.abs(lo - rounded_lo) == 0.5  # a * 10**k halfway between two 17-digit decimals
    if tie.any():  # both read back (unless a is a power of two): repr takes the even one
        digits += (tie & (digits % 2 == 1)).view(np.int8) * np.where(lo > rounded_lo, 1, -1)
        tie &= half_down <= 0.5
    sure = digits >= 10**16  # the exponent was right
    exact = bool(np.any(lo == rounded_lo))  # a * 10**k an integer: ties at 16 or 15 digits possible
    hundreds = whole // 100
    below_100 = (whole - hundreds * 100).astype(np.float64)
    tens = np.floor(below_100 * 0.1)
    below_10 = below_100 - 10.0 * tens
    odd = None
    for rest, unit, base in ((below_10, 10.0, hundreds * 10 + tens.astype(np.int64)), (below_100, 100.0, hundreds)):
        # D_p = base + carry, carry = round((rest + lo) / unit), rest + lo in (-8, unit + 8)
        up_at = 0.5 * unit - rest
        down_at = -0.5 * unit - rest
        carry = (lo > up_at).view(np.int8) - (lo < down_at).view(np.int8)
        if unit == 10.0:
            carry += (lo > up_at + unit).view(np.int8)
        m = unit * carry - rest
        low_end = m - half_up
        high_end = m + half_down
        reads_back = (lo > low_end) & (lo < high_end)
        edge = (lo == low_end) | (lo == high_end)
        if edge.any():
            if odd is None:
                odd = (a.view(np.int64) & 1).astype(bool)
            reads_back |= edge & ~odd
        if exact:  # a * 10**k halfway between two p-digit decimals: where both read back, repr
            # takes the even one (as Gay's dtoa does); where only one might, this route is not sure
            rises = (lo == up_at) | ((lo == up_at + unit) if unit == 10.0 else False)
            falls = lo == down_at
            halfway = rises | falls
            if halfway.any():
                both = halfway & (half_down > 0.5 * unit)
                carry += (both & rises & ((base + carry) % 2 == 1)).view(np.int8)
                carry -= (both & falls & ((base + carry) % 2 == 1)).view(np.int8)
                reads_back |= both
                tie &= ~reads_back  # a tie matters only where no shorter digits read back
                tie |= halfway & ~both & (half_up >= 0.5 * unit)
            else:
                tie &= ~reads_back
        else:
            tie &= ~reads_back
        digits = np.where(reads_back, (base + carry) * int(unit), digits)
    sure &= ~tie
    sure &= digits < 10**17
    return digits, sure


def _digit_chars(digits: NDArray[np.int64]) -> tuple[NDArray[np.uint8], NDArray[np.int64]]:
    """17-digit integers ``(N,)`` as ASCII ``(N, 17)``, and how many digits each has up to its
    last nonzero one (1..17)."""
    n = digits.shape[0]
    top = digits // 10**8
    g4 = (digits - top * 10**8).astype(np.uint32)
    top = top.astype(np.uint32)
    g0 = top // 10**8  # the leading digit
    top -= g0 * 10**8
    g1 = top // 10**4
    g2 = top - g1 * 10**4
    g3 = g4 // 10**4
    g4 -= g3 * 10**4
    quads = np.empty((n, 5), "<u4")
    for j, g in enumerate((g0, g1, g2, g3, g4)):
        quads[:, j] = _QUADS[g]
    chars = quads.view(np.uint8).reshape(n, 20)[:, 3:]
    zeros = _TRAILING_ZEROS[g4].astype(np.int64)  # type: ignore[index]
    more = g4 == 0
    for count, g in ((4, g3), (8, g2), (12, g1)):
        if not more.any():
            break
        zeros[more] = count + _TRAILING_ZEROS[g[more]]  # type: ignore[index]
        more &= g == 0
    zeros[more] = 16
    return chars, 17 - zeros
