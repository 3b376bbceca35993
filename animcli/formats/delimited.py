"""Writers of CSV and TSV sample tables: a header row, then one row per sample, streamed.

Numbers are written in the shortest form that reads back to the same float (Python's
``repr``), or with ``precision`` significant digits (the ``t`` column keeps enough digits to
tell the samples apart). Each block is flushed, so rows reach a pipe as they are made.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import IO

import numpy as np
from numpy.typing import NDArray

from ..number_text import formatted_blocks

Array = NDArray[np.float64]


def write_delimited(fh: IO[str], header: list[str], blocks: Iterable[Array], sep: str, precision: int | None,
                    expected_rows: int = 0) -> None:  # fmt: skip
    """Rows separated by ``sep``, written block by block (each block flushed, for pipes)."""
    fh.write(sep.join(header) + "\n")
    texts = formatted_blocks(blocks, sep, precision, expected_rows * len(header))
    try:
        for text in texts:
            fh.write(text)
            fh.flush()
    finally:
        # a write that fails (a closed pipe) stops the formatting helpers here and now, not
        # whenever the generator happens to be collected
        texts.close()


def write_csv(fh: IO[str], header: list[str], blocks: Iterable[Array], precision: int | None,
              expected_rows: int = 0) -> None:  # fmt: skip
    """A CSV table (comma-separated)."""
    write_delimited(fh, header, blocks, ",", precision, expected_rows)


def write_tsv(fh: IO[str], header: list[str], blocks: Iterable[Array], precision: int | None,
              expected_rows: int = 0) -> None:  # fmt: skip
    """A TSV table (tab-separated)."""
    write_delimited(fh, header, blocks, "\t", precision, expected_rows)
