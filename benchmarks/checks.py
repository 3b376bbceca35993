"""The performance issue's checks that are limits, not ratios: streaming memory."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator

STREAM_SAMPLES = 20_000_000


def checks(folder: str) -> Iterator[str]:
    clip = os.path.join(folder, "stream.yaml")
    with open(clip, "w") as fh:
        fh.write("channels:\n  x: {interp: natural, keys: [[0, 0], [1, 5], [2, -3], [3, 1]]}\n"
                 "  r: {interp: squad, keys: [{t: 0, quat: [1, 0, 0, 0]}, {t: 3, euler: [90, 10, 0]}]}\n")  # fmt: skip
    # measured from a small, fresh Python: a child's peak RSS starts at its parent's size at fork
    # (Linux keeps the high-water mark across exec), and this benchmark process is large by now
    probe = (
        "import resource, subprocess, sys, time\n"
        "t0 = time.perf_counter()\n"
        "p = subprocess.Popen(sys.argv[1:], stdout=subprocess.PIPE)\n"
        "p.stdout.readline(); p.stdout.readline()\n"
        "first = time.perf_counter() - t0\n"
        "rows = 1 + sum(1 for _ in p.stdout)\n"
        "p.wait()\n"
        "peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024\n"
        "print(rows, first, time.perf_counter() - t0, peak)\n"
    )
    cmd = [sys.executable, "-c", probe, sys.executable, "-c", "from animcli.cli import main; main()",
           "interpolate", clip, "--samples", str(STREAM_SAMPLES)]  # fmt: skip
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.split()
    rows, first, total, peak = int(out[0]), float(out[1]), float(out[2]), float(out[3])
    ok = peak < 300 and rows == STREAM_SAMPLES
    yield (f"streaming: --samples {STREAM_SAMPLES:,} -> {rows:,} rows in {total:.1f} s, first row after "
           f"{first:.2f} s, peak memory {peak:.0f} MB (limit 300 MB) {'ok' if ok else 'MISS'}")  # fmt: skip
