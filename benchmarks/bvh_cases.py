"""A 31-joint, 20,000-frame BVH take: animcli against pybvh and bvhio, and the CSV of joint positions."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator

import numpy as np

from .harness import Case

JOINTS, FRAMES = 31, 20_000


def take(path: str) -> None:
    """A chain-and-branches skeleton (ZXY rotations, root positions) with smooth random motion."""
    rng = np.random.default_rng(5)
    lines = ["HIERARCHY"]
    depth = 0
    for j in range(JOINTS):
        if j == 0:
            lines += [
                "ROOT Hips",
                "{",
                "  OFFSET 0 0 0",
                "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
            ]
        else:
            pad = "  " * depth
            offset = f"  OFFSET 0 {rng.uniform(3, 9):.4f} 0"
            lines += [f"{pad}JOINT j{j}", f"{pad}{{", pad + offset, f"{pad}  CHANNELS 3 Zrotation Xrotation Yrotation"]
        depth += 1
        if j % 6 == 5:  # close a limb of six joints
            lines += [
                "  " * depth + "End Site",
                "  " * depth + "{",
                "  " * depth + "  OFFSET 0 2 0",
                "  " * depth + "}",
            ]
            for _ in range(5):
                depth -= 1
                lines.append("  " * depth + "}")
    while depth:
        depth -= 1
        lines.append("  " * depth + "}")
    t = np.arange(FRAMES)[:, None] / 120.0
    columns = 6 + 3 * (JOINTS - 1)
    motion = np.sin(t * rng.uniform(0.2, 2, columns) + rng.uniform(0, 6, columns)) * rng.uniform(5, 60, columns)
    lines += ["MOTION", f"Frames: {FRAMES}", "Frame Time: 0.008333"]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
        np.savetxt(fh, motion, fmt="%.4f")


def cases(folder: str) -> list[Case]:
    path = os.path.join(folder, "take.bvh")
    take(path)

    def ours() -> object:
        import animcli

        clip = animcli.load(path)
        return clip.joint_positions(next(iter(clip.channels.values())).key_times)

    def pybvh_fk() -> object:
        import pybvh

        return pybvh.read_bvh_file(path).joint_positions()

    def bvhio_read() -> object:
        import bvhio

        return bvhio.readAsBvh(path)

    return [
        Case(
            "BVH: 31 joints x 20,000 frames, load + world positions",
            "pybvh read + its vectorised FK",
            ours,
            pybvh_fk,
            1.2,
            repeats=3,
        ),
        Case("BVH: the same take, reading", "bvhio's reader (readAsBvh)", ours, bvhio_read, 10.0, repeats=1),
    ]


def checks(folder: str) -> Iterator[str]:
    path = os.path.join(folder, "take.bvh")
    if not os.path.exists(path):
        take(path)
    out = os.path.join(folder, "joints.csv")
    cli = [sys.executable, "-c", "from animcli.cli import main; main()"]
    cmd = [*cli, "interpolate", path, "--joints", "--no-channels", "-o", out]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    took = time.perf_counter() - t0
    script = (
        "import sys, animcli; c = animcli.load(sys.argv[1]); "
        "c.joint_positions(next(iter(c.channels.values())).key_times)"
    )
    tiny = os.path.join(folder, "tiny.bvh")
    with open(path) as fh:
        head, motion = fh.read().split("MOTION\n")
    frames = motion.splitlines()[2:4]  # the same hierarchy, two frames
    with open(tiny, "w") as fh:
        fh.write(head + "MOTION\nFrames: 2\nFrame Time: 0.008333\n" + "\n".join(frames) + "\n")
    from .large_clip_checks import measured

    _, big_peak = measured([sys.executable, "-c", script, path])
    _, small_peak = measured([sys.executable, "-c", script, tiny])
    size = os.path.getsize(path) / 1e6
    above = big_peak - small_peak
    verdict = "ok" if above <= 4 * size else "MISS"
    yield (f"memory of animcli.load + joint_positions for take.bvh: {above:.0f} MB above a 2-frame file, "
           f"{above / size:.1f}x the file's {size:.0f} MB (limit 4x) {verdict}")  # fmt: skip
    yield (f"interpolate take.bvh --joints --no-channels ({os.path.getsize(path) / 1e6:.0f} MB, {FRAMES:,} frames) "
           f"to CSV: {took:.2f} s (limit 2 s) {'ok' if took < 2 else 'MISS'}")  # fmt: skip
