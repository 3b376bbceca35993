"""Test-only readers for the shared corpus (BVH hierarchies, glTF animation samplers).

These are small readers for checking animcli against externally authored data; they are
not part of animcli.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

CORPUS = Path(__file__).resolve().parent / "data" / "corpus"  # a copy of the shared corpus, with its provenance


@dataclass
class BvhJoint:
    name: str
    parent: int
    offset: np.ndarray
    channels: list[str] = field(default_factory=list)


@dataclass
class Bvh:
    joints: list[BvhJoint]
    frames: np.ndarray  # (F, total channels)
    frame_time: float

    def channel_values(self, frame: int) -> dict[str, float]:
        """``JOINT/CHANNEL -> value`` for one frame."""
        out: dict[str, float] = {}
        k = 0
        for j in self.joints:
            for c in j.channels:
                out[f"{j.name}/{c}"] = float(self.frames[frame, k])
                k += 1
        return out


def read_bvh(path: Path) -> Bvh:
    tokens = re.findall(r"\S+", path.read_text())
    joints: list[BvhJoint] = []
    stack: list[int] = []
    i = 0
    pending: BvhJoint | None = None
    while tokens[i] != "MOTION":
        tok = tokens[i]
        if tok in ("ROOT", "JOINT"):
            pending = BvhJoint(tokens[i + 1], stack[-1] if stack else -1, np.zeros(3))
            i += 2
        elif tok == "End":  # an end site: skip its block
            depth = 0
            while True:
                i += 1
                if tokens[i] == "{":
                    depth += 1
                elif tokens[i] == "}":
                    depth -= 1
                    if depth == 0:
                        break
            i += 1
        elif tok == "{":
            assert pending is not None
            joints.append(pending)
            stack.append(len(joints) - 1)
            pending = None
            i += 1
        elif tok == "}":
            stack.pop()
            i += 1
        elif tok == "OFFSET":
            joints[stack[-1]].offset = np.array([float(t) for t in tokens[i + 1 : i + 4]])
            i += 4
        elif tok == "CHANNELS":
            n = int(tokens[i + 1])
            joints[stack[-1]].channels = tokens[i + 2 : i + 2 + n]
            i += 2 + n
        else:
            i += 1
    frames = int(tokens[i + 2])
    frame_time = float(tokens[i + 5])
    values = np.array([float(t) for t in tokens[i + 6 :]]).reshape(frames, -1)
    return Bvh(joints, values, frame_time)


def gltf_accessor(gltf: dict, index: int, folder: Path) -> np.ndarray:
    """A float accessor of a glTF file as ``(count, components)``."""
    acc = gltf["accessors"][index]
    view = gltf["bufferViews"][acc["bufferView"]]
    buf = gltf["buffers"][view["buffer"]]
    data = (folder / buf["uri"]).read_bytes()
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
    assert acc["componentType"] == 5126  # float32
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    stride = view.get("byteStride", 4 * width)
    raw = np.frombuffer(data, dtype=np.uint8, count=stride * (acc["count"] - 1) + 4 * width, offset=start)
    rows = np.lib.stride_tricks.as_strided(raw, shape=(acc["count"], 4 * width), strides=(stride, 1))
    return np.ascontiguousarray(rows).view("<f4").reshape(acc["count"], width).astype(np.float64)


def read_gltf(path: Path) -> dict:
    return json.loads(path.read_text())
