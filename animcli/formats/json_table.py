"""The writer of JSON sample tables: one object with an array per column, in CSV's order."""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import IO

import numpy as np
from numpy.typing import NDArray

from ..number_text import number_formatter, times_distinct

Array = NDArray[np.float64]


def write(fh: IO[str], header: list[str], blocks: Iterable[Array], precision: int | None,
          expected_rows: int = 0) -> None:  # fmt: skip
    """``{"t": [...], "x": [...], ...}``; non-finite numbers (an infinite slope) as null. The
    table is built whole (one array per column)."""
    fmt = number_formatter(precision)
    data = [b for b in blocks if len(b)]
    table = np.concatenate(data) if data else np.zeros((0, len(header)))
    keep_t = precision is None or times_distinct(table[:, 0], precision) if len(header) else True
    parts = []
    for j, (name, col) in enumerate(zip(header, (table.T + 0.0).tolist(), strict=True)):
        f = fmt if j or keep_t else float.__repr__  # the time column tells the samples apart
        items = ",".join(f(x) if np.isfinite(x) else "null" for x in col)
        parts.append(f"{json.dumps(name)}:[{items}]")
    fh.write("{" + ",".join(parts) + "}\n")
