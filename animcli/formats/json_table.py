"""The writer of JSON sample tables: one object with an array per column, in CSV's order.

A JSON table is column-major while samples arrive in row blocks, so each block's columns are
turned into text at once (orjson, shortest round-trip digits; or ``precision`` significant
digits) and kept per column: in memory up to :data:`SPOOL_MEMORY` bytes, past that in one
temporary file, read back column by column when the table is written. Memory stays bounded
however many samples there are (``--samples 10000000`` held 2.2 GB for one column when the
table was built whole).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

from ..number_text import times_distinct

Array = NDArray[np.float64]
SPOOL_MEMORY = 32 * 1024 * 1024  # bytes of column text held in memory before the rest goes to a temporary file


class ColumnSpool:
    """Chunks of bytes per column, in order: in memory, or past ``limit`` bytes in one temporary
    file with each chunk's place remembered."""

    def __init__(self, columns: int, limit: int = SPOOL_MEMORY) -> None:
        self.chunks: list[list[Any]] = [[] for _ in range(columns)]  # bytes, or (offset, length) in the file
        self.held, self.limit = 0, limit
        self.file: IO[bytes] | None = None

    def add(self, column: int, data: bytes) -> None:
        """Append ``data`` to ``column``."""
        if self.file is None and self.held + len(data) > self.limit:
            import tempfile

            self.file = tempfile.TemporaryFile(prefix="animcli-json-")
            for chunks in self.chunks:
                for k, held in enumerate(chunks):
                    chunks[k] = self._store(held)
            self.held = 0
        if self.file is None:
            self.chunks[column].append(data)
            self.held += len(data)
        else:
            self.chunks[column].append(self._store(data))

    def _store(self, data: bytes) -> tuple[int, int]:
        assert self.file is not None
        self.file.seek(0, 2)
        offset = self.file.tell()
        self.file.write(data)
        return offset, len(data)

    def read(self, column: int) -> Iterable[bytes]:
        """The chunks of ``column``, in order."""
        for chunk in self.chunks[column]:
            if isinstance(chunk, bytes):
                yield chunk
            else:
                assert self.file is not None
                self.file.seek(chunk[0])
                yield self.file.read(chunk[1])

    def close(self) -> None:
        """Remove the temporary file, if any."""
        if self.file is not None:
            self.file.close()


def numbers_text(values: Array, precision: int | None) -> bytes:
    """``values (n,)`` as comma-separated JSON numbers (non-finite as ``null``, ``-0`` as ``0.0``):
    shortest round trip by orjson, or ``precision`` significant digits."""
    values = np.ascontiguousarray(values, dtype=np.float64) + 0.0
    if precision is None:
        import orjson

        return orjson.dumps(values, option=orjson.OPT_SERIALIZE_NUMPY)[1:-1]
    spec = f".{precision}g"
    return ",".join(format(x, spec) if x - x == 0 else "null" for x in values.tolist()).encode("ascii")


def write(fh: IO[str], header: list[str], blocks: Iterable[Array], precision: int | None,
          expected_rows: int = 0) -> None:  # fmt: skip
    """``{"t": [...], "x": [...], ...}``; non-finite numbers (an infinite slope) as null. The
    ``t`` column keeps ``precision`` digits only where they tell every sample apart."""
    spool = ColumnSpool(len(header))
    try:
        distinct, last = True, np.zeros(0)
        for block in blocks:
            if not len(block):
                continue
            if precision is not None and distinct:
                distinct = times_distinct(np.concatenate([last, block[:, 0]]), precision)
                last = block[-1:, 0]
            spool.add(0, np.ascontiguousarray(block[:, 0]).tobytes())  # the times as doubles: their digits later
            for j in range(1, len(header)):
                spool.add(j, numbers_text(block[:, j], precision))
        time_precision = precision if distinct else None
        for j, name in enumerate(header):
            fh.write(("{" if j == 0 else ",") + json.dumps(name) + ":[")
            first = True
            for chunk in spool.read(j):
                text = numbers_text(np.frombuffer(chunk, dtype=np.float64), time_precision) if j == 0 else chunk
                if text:
                    fh.write(("" if first else ",") + text.decode("ascii"))
                    first = False
            fh.write("]")
        fh.write("{}\n" if not header else "}\n")
    finally:
        spool.close()
