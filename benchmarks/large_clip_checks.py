"""The large-clips issue's limits, measured from a fresh process each (time and peak memory),
with the peers it names side by side: PyYAML's C loader, and numpy.savetxt for the CSV."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator

import numpy as np

from . import big_clips

# runs a command and reports its wall time and the peak memory of its process tree (a child's
# peak RSS starts at its parent's size at fork, so the measuring process is kept small)
PROBE = (
    "import resource, subprocess, sys, time\n"
    "t0 = time.perf_counter()\n"
    "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)\n"
    "took = time.perf_counter() - t0\n"
    "print(took, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)\n"
)
ANIMCLI = [sys.executable, "-c", "from animcli.cli import main; main()"]


def measured(cmd: list[str]) -> tuple[float, float]:
    """Seconds and peak MB of ``cmd`` (the best time of two runs, the first also warming the disk cache)."""
    runs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", PROBE, *cmd], check=True, capture_output=True, text=True)
        seconds, peak = out.stdout.split()
        runs.append((float(seconds), float(peak)))
    return min(r[0] for r in runs), max(r[1] for r in runs)


def _verdict(ok: bool) -> str:
    return "ok" if ok else "MISS"


def checks(folder: str) -> Iterator[str]:
    rng = np.random.default_rng(12)
    files = {
        "columnar": ("columnar.yaml", big_clips.columnar_yaml(rng)),
        "json": ("columnar.json", big_clips.columnar_json(np.random.default_rng(12))),
        "mapping": ("mapping.yaml", big_clips.mapping_rotations(rng)),
        "pairs": ("pairs.yaml", big_clips.pairs(rng)),
    }
    paths = {}
    for key, (name, text) in files.items():
        paths[key] = os.path.join(folder, name)
        with open(paths[key], "w") as fh:
            fh.write(text)
    keys = f"{big_clips.JOINTS * big_clips.FRAMES:,} rotation keys"
    took, peak = measured([*ANIMCLI, "check", paths["columnar"]])
    yield (f"check, {keys} in the columnar form ({os.path.getsize(paths['columnar']) / 1e6:.0f} MB): {took:.2f} s, "
           f"peak {peak:.0f} MB (limits 1.5 s, 400 MB) {_verdict(took < 1.5 and peak < 400)}")  # fmt: skip
    took, peak = measured([*ANIMCLI, "check", paths["json"]])
    yield f"check, the same clip as JSON: {took:.2f} s, peak {peak:.0f} MB (limit 1 s) {_verdict(took < 1)}"

    took, peak = measured([*ANIMCLI, "check", paths["mapping"]])
    import yaml

    with open(paths["mapping"]) as fh:
        text = fh.read()
    t0 = time.perf_counter()
    yaml.load(text, Loader=yaml.CSafeLoader)
    peer = time.perf_counter() - t0
    yield (f"check, 200,000 rotation keys as mappings: {took:.2f} s, peak {peak:.0f} MB (limits 3 s, 500 MB) "
           f"{_verdict(took < 3 and peak < 500)}; yaml.load(CSafeLoader) of the file alone: {peer:.2f} s, "
           f"{peer / took:.1f}x ours")  # fmt: skip
    took, peak = measured([*ANIMCLI, "check", paths["pairs"]])
    yield f"check, 200,000 [t, v] keys: {took:.2f} s, peak {peak:.0f} MB (limit 1 s) {_verdict(took < 1)}"

    # interpolate the 620,000-key clip at its own frames to a CSV file, load included, against
    # numpy.savetxt writing the same table
    csv = os.path.join(folder, "mocap.csv")
    took, _ = measured([*ANIMCLI, "interpolate", paths["columnar"], "-o", csv])
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    t0 = time.perf_counter()
    np.savetxt(os.path.join(folder, "savetxt.csv"), table, fmt="%.17g", delimiter=",")
    peer = time.perf_counter() - t0
    yield (f"interpolate, {keys} at their {big_clips.FRAMES:,} frames to CSV ({table.shape[1]} columns), load "
           f"included: {took:.2f} s; numpy.savetxt of the table: {peer:.2f} s; {took / peer:.2f}x savetxt "
           f"(limit 2x) {_verdict(took <= 2 * peer)}")  # fmt: skip
