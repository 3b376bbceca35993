"""Reading a sample table back (CSV or TSV as ``animcli interpolate`` writes it)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..errors import ClipError


def looks_like_table(text: str) -> bool:
    """Whether text starts with a header row whose first column is ``t``."""
    first = text.lstrip("\ufeff").split("\n", 1)[0].strip()
    return first == "t" or first.startswith(("t,", "t\t"))


def parse_table(text: str, source: str) -> tuple[list[str], NDArray[np.float64]]:
    """Header and data ``(M, C)``; a ``ClipError`` pointing at the first row that is not numbers."""
    lines = [ln for ln in text.lstrip("\ufeff").splitlines() if ln.strip()]
    if not lines:
        raise ClipError("empty table", file=source, line=1)
    sep = "\t" if "\t" in lines[0] else ","
    header = [h.strip() for h in lines[0].split(sep)]
    if "t" not in header:
        raise ClipError("no 't' column: expected a table as 'animcli interpolate' writes it", file=source, line=1)
    rows = [ln.split(sep) for ln in lines[1:]]
    for n, row in enumerate(rows, 2):
        if len(row) != len(header):
            raise ClipError(f"expected {len(header)} columns, found {len(row)}", file=source, line=n)
    try:
        data = np.array(rows, dtype=np.float64).reshape(len(rows), len(header))
    except ValueError:
        for n, row in enumerate(rows, 2):
            for c, cell in enumerate(row):
                try:
                    float(cell)
                except ValueError:
                    raise ClipError(f"column {header[c]!r}: expected a number, found {cell.strip()!r}",
                                    file=source, line=n, col=c + 1) from None  # fmt: skip
        raise
    if not len(data):
        raise ClipError("the table has a header but no rows", file=source, line=1)
    return header, data
