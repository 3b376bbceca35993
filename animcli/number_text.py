"""Numbers to text, fast: shortest round-trip (``repr``) or fixed significant digits.

The shortest round trip is written by ``float_text`` with array operations (the characters of
``repr``, about three times faster than calling it); fixed digits use ``format``. A long
table's blocks are formatted by two helper processes (forked, so they start in milliseconds;
``forked.Helpers``: a pipe pair each, one block at a time, no threads) while this process
samples the next blocks and writes the text. The blocks come back in order, so output still
streams in bounded memory, and a closed pipe stops the helpers at once.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Generator, Iterable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .forked import Helpers, can_fork

PARALLEL_CELLS = 800_000  # numbers in the table below which helper processes are not worth starting
ARRAY_CELLS = 1_500  # numbers in a block from which the array formatter beats calling repr
HELPERS = 2  # formatting processes for a long table (formatting is nearly all of the work)


def number_formatter(precision: int | None) -> Callable[[float], str]:
    """``repr`` (shortest round trip) or ``precision`` significant digits."""
    if precision is None:
        return float.__repr__
    spec = f".{precision}g"
    return lambda x: format(x, spec)


def format_block(block: NDArray[np.float64], sep: str, precision: int | None, time_column: bool = True) -> str:
    """Rows of ``block (m, C)`` as text lines, each ending in a newline; ``-0.0`` is written ``0.0``.

    With ``time_column`` the first column is the sample time, which keeps enough digits to tell
    the samples apart: ``precision`` digits where they already do, else the shortest round trip."""
    if precision is None and len(sep) == 1 and block.size >= ARRAY_CELLS:
        from .float_text import repr_lines  # its tables are built on first use: not at start-up

        return repr_lines(block, sep)
    fmt = number_formatter(precision)
    rows = (block + 0.0).tolist()
    if not rows:
        return ""
    if precision is None or not time_column or times_distinct(block[:, 0], precision):
        return "\n".join([sep.join(map(fmt, r)) for r in rows]) + "\n"
    rt = float.__repr__
    return "\n".join([rt(r[0]) + sep + sep.join(map(fmt, r[1:])) if len(r) > 1 else rt(r[0]) for r in rows]) + "\n"


def times_distinct(t: NDArray[np.float64], precision: int) -> bool:
    """Whether ``precision`` significant digits keep distinct neighbouring times distinct."""
    if len(t) < 2:
        return True
    spec = f".{precision}g"
    printed = np.array([float(format(x, spec)) for x in (t + 0.0).tolist()])
    differ = t[1:] != t[:-1]
    return bool(np.all(printed[1:][differ] != printed[:-1][differ]))


def _format_request(args: tuple[Any, str, int | None]) -> bytes:
    return format_block(*args).encode("ascii")


def formatted_blocks(blocks: Iterable[NDArray[np.float64]], sep: str, precision: int | None,
                     expected_cells: int = 0) -> Generator[str, None, None]:  # fmt: skip
    """Text of each block, in order; for large tables (``expected_cells``: rows times columns)
    the blocks are formatted by helper processes, each with one block at a time, while this
    process samples the next block and writes the text. Closing the generator (a failed write)
    stops the helpers at once; a helper that fails leaves its blocks to this process."""
    helpers = _helpers() if expected_cells >= PARALLEL_CELLS else None
    if helpers is None:
        for block in blocks:
            yield format_block(block, sep, precision)
        return
    blocks = iter(blocks)
    waiting: deque[tuple[int, NDArray[np.float64]]] = deque()  # helper and the block sent to it, in order
    try:
        failed = False
        try:
            for i in range(HELPERS):
                block = next(blocks, None)
                if block is None:
                    break
                waiting.append((i, block))
                helpers.send(i, (block, sep, precision))
        except OSError:
            failed = True
        while waiting and not failed:
            i, block = waiting[0]
            try:
                text = helpers.receive(i).decode("ascii")
            except OSError:
                break
            waiting.popleft()
            following = next(blocks, None)
            if following is not None:
                waiting.append((i, following))
                try:
                    helpers.send(i, (following, sep, precision))
                except OSError:
                    failed = True
            yield text
        # a helper failed (or all is done): what is left is formatted here, in order
        helpers.close()
        for _, block in waiting:
            yield format_block(block, sep, precision)
        for block in blocks:
            yield format_block(block, sep, precision)
    finally:
        helpers.close()


def _helpers() -> Helpers | None:
    if not can_fork():
        return None
    try:
        return Helpers(_format_request, HELPERS)
    except OSError:
        return None
