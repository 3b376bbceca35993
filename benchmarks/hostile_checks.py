"""Issue 25's limits for hostile and dense files, each measured from a fresh process (time and
peak memory): loaders linear in the file (a glTF chain of 10⁵ nodes, a BVH of 20,000 sibling
joints, a check of 10⁴ nested joints: each under 2 s), a JSON table of 10⁷ samples streamed, and a
plot of a 30,000-frame take (matplotlib's own ``plot`` of the same arrays side by side)."""

from __future__ import annotations

import base64
import json
import os
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from .large_clip_checks import ANIMCLI, measured

CORPUS = Path(__file__).resolve().parent.parent / "tests" / "data" / "corpus" / "gltf"


def gltf_chain(nodes: int) -> str:
    """BoxAnimated's animation on the last of a chain of ``nodes`` nodes, as one .gltf text."""
    doc = json.loads((CORPUS / "BoxAnimated" / "BoxAnimated.gltf").read_text())
    data = (CORPUS / "BoxAnimated" / "BoxAnimated0.bin").read_bytes()
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    doc["nodes"] = [{"name": f"n{i}", "children": [i + 1], "translation": [0, 1, 0]} for i in range(nodes - 1)]
    doc["nodes"].append({"name": f"n{nodes - 1}"})
    doc["scenes"] = [{"nodes": [0]}]
    doc["animations"][0]["channels"] = [{"sampler": 0, "target": {"node": nodes - 1, "path": "rotation"}}]
    return json.dumps(doc)


def bvh_siblings(joints: int, channels: bool) -> str:
    """A BVH of ``joints`` sibling joints under one root, two frames; each joint with three
    rotation channels and an End Site, or (``channels`` false) none."""
    lines = ["HIERARCHY", "ROOT Hips", "{", "OFFSET 0 0 0",
             "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"]  # fmt: skip
    for i in range(joints):
        if channels:
            lines += [f"JOINT j{i}", "{", "OFFSET 0 1 0", "CHANNELS 3 Zrotation Xrotation Yrotation", "End Site",
                      "{", "OFFSET 0 1 0", "}", "}"]  # fmt: skip
        else:
            lines += [f"JOINT j{i}", "{", "OFFSET 0 1 0", "CHANNELS 0", "}"]
    width = 6 + (3 * joints if channels else 0)
    lines += ["}", "MOTION", "Frames: 2", "Frame Time: 0.033333", " ".join(["0"] * width), " ".join(["1"] * width)]
    return "\n".join(lines) + "\n"


def bvh_nested(depth: int) -> str:
    """A BVH whose joints nest ``depth`` deep, two frames."""
    lines = ["HIERARCHY", "ROOT Hips", "{", "OFFSET 0 0 0",
             "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"]  # fmt: skip
    for i in range(depth):
        lines += [f"JOINT j{i}", "{", "OFFSET 0 1 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    lines += ["End Site", "{", "OFFSET 0 1 0", "}", *["}"] * (depth + 1), "MOTION", "Frames: 2", "Frame Time: 0.1"]
    row = " ".join(["0"] * (6 + 3 * depth))
    return "\n".join([*lines, row, row.replace("0", "1")]) + "\n"


def bvh_long(frames: int, seed: int = 25) -> str:
    """One joint turning on every one of ``frames`` frames (a random walk of its angles)."""
    angles = np.cumsum(np.random.default_rng(seed).normal(size=(frames, 3)), axis=0)
    head = ["HIERARCHY", "ROOT a", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation", "End Site", "{",
            "OFFSET 0 1 0", "}", "}", "MOTION", f"Frames: {frames}", "Frame Time: 0.0333333"]  # fmt: skip
    return "\n".join(head + [" ".join(f"{v:.4f}" for v in row) for row in angles]) + "\n"


MATPLOTLIB_PEER = """import sys, numpy as np, matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from animcli import load
clip = load(sys.argv[1]); t = np.linspace(clip.start, clip.end, 2 * len(clip.channels["a_rotation"].key_times))
q = clip.sample(t)["a_rotation"]; keys = clip.channels["a_rotation"].curve.quats
fig, ax = plt.subplots(figsize=(10, 4), dpi=100)
for c in range(4):
    ax.plot(t, q[:, c]); ax.plot(clip.channels["a_rotation"].key_times, keys[:, c], "o", ms=5, mfc="white")
fig.savefig(sys.argv[2])
"""


def _verdict(ok: bool) -> str:
    return "ok" if ok else "MISS"


def checks(folder: str) -> Iterator[str]:
    files = {
        "chain.gltf": gltf_chain(100_000),
        "siblings.bvh": bvh_siblings(20_000, channels=False),
        "siblings3.bvh": bvh_siblings(20_000, channels=True),
        "nested.bvh": bvh_nested(10_000),
        "long.bvh": bvh_long(30_000),
        "one.yaml": "animcli: 1\nchannels:\n  x: {interp: natural, keys: [[0, 0], [1, 1], [2, 0]]}\n",
    }
    paths = {name: os.path.join(folder, name) for name in files}
    for name, text in files.items():
        with open(paths[name], "w") as fh:
            fh.write(text)
    for name, what in (("chain.gltf", "a glTF chain of 100,000 nodes"),
                       ("siblings.bvh", "a BVH of 20,000 sibling joints"),
                       ("siblings3.bvh", "a BVH of 20,000 sibling joints with 3 rotation channels each"),
                       ("nested.bvh", "a BVH of 10,000 nested joints")):  # fmt: skip
        took, peak = measured([*ANIMCLI, "check", "-q", paths[name]])
        size = os.path.getsize(paths[name]) / 1e6
        verdict = "reported: the issue's case is the one without channels" if name == "siblings3.bvh" else \
            f"limit 2 s {_verdict(took < 2)}"  # fmt: skip
        yield f"check -q, {what} ({size:.1f} MB): {took:.2f} s, peak {peak:.0f} MB ({verdict})"
    took, peak = measured([*ANIMCLI, "interpolate", paths["one.yaml"], "--samples", "10000000", "--format", "json",
                           "-o", os.path.join(folder, "big.json")])  # fmt: skip
    yield f"interpolate --samples 10000000 --format json: {took:.2f} s, peak {peak:.0f} MB (streamed)"
    ours, ours_peak = measured([*ANIMCLI, "plot", paths["long.bvh"], "-o", os.path.join(folder, "long.png")])
    theirs, _ = measured([sys.executable, "-c", MATPLOTLIB_PEER, paths["long.bvh"], os.path.join(folder, "m.png")])
    yield (f"plot of a 30,000-frame take: {ours:.2f} s, peak {ours_peak:.0f} MB; matplotlib's own plot of the same "
           f"arrays {theirs:.2f} s: {ours / theirs:.2f}x its time")  # fmt: skip
