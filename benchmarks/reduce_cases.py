"""``animcli reduce`` against Douglas–Peucker and gltf-transform's ``resample``, and its speed.

Per data set, per channel: keys before; ours with ``--interp linear`` and the error it reaches;
a Douglas–Peucker-style split (the worst sample of each segment, until none is off) at the same
bound; gltf-transform ``resample`` run on the same motion exported as glTF, at the *same achieved*
error (a ladder of its ``--tolerance`` is run, and per channel the largest tolerance whose
achieved error does not exceed ours is taken); ours with ``--interp hermite``. Errors are
measured the same way for all: on the frames, every key time and 3 points between each pair.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from animcli.clip import Clip

ROOT = Path(__file__).resolve().parent.parent
GLTF_TRANSFORM = ROOT / "node_modules" / ".bin" / "gltf-transform"
LADDER = np.geomspace(1e-7, 3e-1, 34)
DATA = [
    ("mocapbank.bvh (30 fps, 20 channels)", ROOT / "tests/data/corpus/bvh/bvhpython_test_mocapbank.bvh"),
    ("freebvh.bvh (10 channels)", ROOT / "tests/data/corpus/bvh/bvhpython_test_freebvh.bvh"),
    ("BoxAnimated.glb", ROOT / "tests/data/corpus/gltf/BoxAnimated/BoxAnimated.glb"),
]


def _errors(source: Clip, other: Clip, frames: np.ndarray) -> dict[str, float]:
    """Per channel of ``source``: the largest error of ``other`` (degrees for rotations)."""
    from animcli.reduction.clip_reducer import check_grid

    out = {}
    for name, ch in source.channels.items():
        if name not in other.channels:
            continue
        grid, _ = check_grid(np.unique(np.concatenate([frames, ch.key_times])))
        a, b = ch.curve.sample(grid), other.channels[name].curve.sample(grid)
        if ch.kind == "rotation":
            out[name] = float(np.rad2deg(2 * np.arccos(np.minimum(np.abs(np.einsum("ij,ij->i", a, b)), 1)).max()))
        else:
            out[name] = float(np.abs(a - b).max())
    return out


def _gltf_transform_ladder(source_path: Path, source: Clip, frames: np.ndarray, folder: str) -> list[tuple[dict, dict]]:
    """``(keys, errors)`` per channel for each tolerance of the ladder."""
    from animcli.formats import read_clip
    from animcli.formats.gltf_export import write

    if source_path.suffix in (".gltf", ".glb"):
        dense = str(source_path)
    else:
        dense = os.path.join(folder, "dense.glb")
        data, _ = write(source, dense, 1e-4, 0.01)
        Path(dense).write_bytes(data)
    runs = []
    for tol in LADDER:
        out = os.path.join(folder, "resampled.glb")
        subprocess.run([str(GLTF_TRANSFORM), "resample", dense, out, "--tolerance", f"{tol:.3g}"],
                       check=True, capture_output=True)  # fmt: skip
        back = read_clip(out)
        keys = {n: len(c.key_times) for n, c in back.channels.items()}
        runs.append((keys, _errors(source, back, frames)))
    return runs


def report(folder: str, speed: bool = True) -> Iterator[str]:
    """The table of each data set, then the timing of the 20,000-frame take."""
    from animcli import rotations as rot
    from animcli.formats import read_clip
    from animcli.formats.gltf_export import reduce_keys
    from animcli.reduction import reduce_clip
    from animcli.reduction.clip_reducer import check_grid, frame_times

    have_peer = GLTF_TRANSFORM.exists() and shutil.which("node") is not None
    if not have_peer:
        yield "gltf-transform not installed (run `npm ci`): its column is left empty"
    for title, path in DATA:
        source = read_clip(str(path))
        frames = frame_times(source.start, source.end, source.fps)
        _, lin_rep = reduce_clip(source, 1e-3, interp="linear")
        _, cub_rep = reduce_clip(source, 1e-3, interp="hermite")
        ladder = _gltf_transform_ladder(path, source, frames, folder) if have_peer else []
        yield ""
        yield f"reduce: {title}, default bounds (1e-3 value units, 0.1 degrees)"
        yield ("| channel | keys | linear (ours) | max error | Douglas-Peucker | gltf-transform at <= our error "
               "| hermite (ours) | max error |")  # fmt: skip
        yield "|---|---:|---:|---:|---:|---:|---:|---:|"
        totals = np.zeros(5, dtype=int)
        for lr, cr in zip(lin_rep, cub_rep, strict=True):
            ch = source.channels[lr.name]
            rotation = ch.kind == "rotation"
            bound = np.deg2rad(0.1) if rotation else 1e-3
            grid, _ = check_grid(np.unique(np.concatenate([frames, ch.key_times])))
            v = ch.curve.sample(grid)
            if rotation:
                v = rot.quat_shortest_path(v)
            dp = len(reduce_keys(grid, v.reshape(len(grid), -1), bound, rotation))
            peer = ""
            peer_keys = 0
            fits = [k[lr.name] for k, e in ladder if lr.name in e and e[lr.name] <= lr.error * (1 + 1e-6) + 1e-7]
            if ladder:
                peer_keys = min(fits) if fits else lr.before
                peer = str(peer_keys) if fits else f"({lr.before}: none as close)"
            unit = " deg" if rotation else ""
            yield (f"| {lr.name} | {lr.before} | {lr.after} | {lr.error:.3g}{unit} | {dp} | {peer} | {cr.after} "
                   f"| {cr.error:.3g}{unit} |")  # fmt: skip
            totals += [lr.before, lr.after, dp, peer_keys, cr.after]
        yield (f"| **all** | {totals[0]} | {totals[1]} | | {totals[2]} | {totals[3] if ladder else ''} | {totals[4]} "
               "| |")  # fmt: skip
    yield ""
    if speed:
        yield from _speed(folder)


def _speed(folder: str) -> Iterator[str]:
    """The 31-joint, 20,000-frame take in the columnar key form, reduced at the default bounds."""
    from .bvh_cases import take

    bvh = os.path.join(folder, "take20k.bvh")
    take(bvh)
    yaml_path = os.path.join(folder, "take20k.yaml")
    exe = [sys.executable, "-c", "from animcli.cli import main; main()"]
    subprocess.run([*exe, "import", bvh, "-o", yaml_path], check=True, capture_output=True)
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        done = subprocess.run([*exe, "reduce", yaml_path, "-o", os.path.join(folder, "reduced.yaml")],
                              check=True, capture_output=True, text=True)  # fmt: skip
        times.append(time.perf_counter() - t0)
    lines = [line for line in done.stderr.splitlines() if " keys " in line]
    before = sum(int(line.split("keys ")[1].split(" ")[0]) for line in lines)
    after = sum(int(line.split("→ ")[1].split(" ")[0]) for line in lines)
    best = min(times)
    size = os.path.getsize(yaml_path) / 1e6
    yield (f"reduce take20k.yaml (31 joints x 20,000 frames, columnar keys, {size:.0f} MB): {best:.1f} s wall, "
           f"loading included (median of 3: {sorted(times)[1]:.1f} s; limit 10 s {'ok' if best < 10 else 'MISS'}); "
           f"keys {before:,} -> {after:,}")  # fmt: skip
    from animcli.formats import read_clip
    from animcli.reduction import reduce_clip

    clip = read_clip(yaml_path)
    _, lin = reduce_clip(clip, interp="linear")
    _, cub = reduce_clip(clip, interp="hermite")
    halved = sum(c.after * 2 <= m.after for m, c in zip(lin, cub, strict=True))
    ratios = sorted(c.after / m.after for m, c in zip(lin, cub, strict=True))
    yield (f"take20k (smooth motion): hermite keys / linear keys per channel from {ratios[0]:.2f} to {ratios[-1]:.2f} "
           f"(median {ratios[len(ratios) // 2]:.2f}); at most half in {halved} of {len(ratios)} channels "
           f"(target: all {'ok' if halved == len(ratios) else 'MISS'}); linear {sum(m.after for m in lin):,} keys, "
           f"hermite {sum(c.after for c in cub):,}")  # fmt: skip
