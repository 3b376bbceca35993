"""Reading a glTF character: animcli's reader against pygltflib + numpy doing the same work."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .harness import Case

FIGURE = (
    Path(__file__).resolve().parent.parent / "tests" / "data" / "corpus" / "gltf" / "RiggedFigure" / "RiggedFigure.gltf"
)
FPS = 30.0


def _peer() -> dict[str, np.ndarray]:
    """pygltflib loads the file; numpy decodes each sampler's accessors and samples them at 30 fps
    (lerp for vectors, shortest-path slerp for rotations, clamped outside the keys)."""
    from pygltflib import GLTF2

    gltf = GLTF2().load(str(FIGURE))
    blobs = [Path(FIGURE.parent, b.uri).read_bytes() for b in gltf.buffers]

    def accessor(i: int) -> np.ndarray:
        acc = gltf.accessors[i]
        view = gltf.bufferViews[acc.bufferView]
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc.type]
        start = (view.byteOffset or 0) + (acc.byteOffset or 0)
        return (
            np.frombuffer(blobs[view.buffer], "<f4", acc.count * width, start).reshape(acc.count, width).astype(float)
        )

    anim = gltf.animations[0]
    out: dict[str, np.ndarray] = {}
    end = max(accessor(s.input)[-1, 0] for s in anim.samplers)
    x = np.arange(int(end * FPS) + 1) / FPS
    for c, ch in enumerate(anim.channels):
        s = anim.samplers[ch.sampler]
        t, v = accessor(s.input)[:, 0], accessor(s.output)
        if ch.target.path == "rotation":
            k = np.clip(np.searchsorted(t, x, side="right") - 1, 0, len(t) - 2)
            u = np.clip((x - t[k]) / (t[k + 1] - t[k]), 0, 1)[:, None]
            q0, q1 = v[k], v[k + 1]
            d = np.sum(q0 * q1, axis=1, keepdims=True)
            q1 = np.where(d < 0, -q1, q1)
            theta = np.arccos(np.clip(np.abs(d), -1, 1))
            sin = np.sin(theta)
            safe = np.where(sin < 1e-9, 1.0, sin)
            w0 = np.where(sin < 1e-9, 1 - u, np.sin((1 - u) * theta) / safe)
            w1 = np.where(sin < 1e-9, u, np.sin(u * theta) / safe)
            out[f"{c}"] = w0 * q0 + w1 * q1
        else:
            out[f"{c}"] = np.stack([np.interp(x, t, v[:, d]) for d in range(v.shape[1])], axis=1)
    return out


def _ours() -> dict[str, np.ndarray]:
    from animcli.formats import read_clip

    clip = read_clip(str(FIGURE))
    x = np.arange(int(clip.end * FPS) + 1) / FPS
    return clip.sample(x)


def import_case() -> Case:
    assert len(_ours()) == len(_peer()) == 57
    return Case("glTF: read a 57-channel figure, sample 30 fps", "pygltflib + numpy decode and sampling",
                _ours, _peer, 2.0)  # fmt: skip
