"""Large clips of the sizes mocap makes ordinary, written the ways a user or ``import`` writes them."""

from __future__ import annotations

import json

import numpy as np

JOINTS = 31
FRAMES = 20_000
FPS = 120.0


def _mocap(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Times ``(FRAMES,)`` and smooth ZXY Euler angles ``(JOINTS, FRAMES, 3)`` in degrees."""
    t = np.arange(FRAMES) / FPS
    phase = rng.uniform(0, 6.28, (JOINTS, 1, 3))
    amp = rng.uniform(5, 80, (JOINTS, 1, 3))
    angles = amp * np.sin(t[None, :, None] * rng.uniform(0.5, 3, (JOINTS, 1, 3)) + phase)
    return t, np.round(angles, 4)


def columnar_yaml(rng: np.random.Generator) -> str:
    """31 rotation channels x 20,000 keys in the columnar form, one list per line (as ``import`` writes)."""
    t, angles = _mocap(rng)
    times = "[" + ", ".join(repr(float(x)) for x in t) + "]"
    out = [f"fps: {FPS:g}\nchannels:\n"]
    for j in range(JOINTS):
        rows = ", ".join(f"[{a!r}, {b!r}, {c!r}]" for a, b, c in angles[j].tolist())
        out.append(f"  joint{j}:\n    type: rotation\n    interp: slerp\n    keys:\n"
                   f"      order: ZXY\n      t: {times}\n      euler: [{rows}]\n")  # fmt: skip
    return "".join(out)


def columnar_json(rng: np.random.Generator) -> str:
    """The same clip as :func:`columnar_yaml`, written as JSON."""
    t, angles = _mocap(rng)
    channels = {f"joint{j}": {"type": "rotation", "interp": "slerp",
                              "keys": {"order": "ZXY", "t": t.tolist(), "euler": angles[j].tolist()}}
                for j in range(JOINTS)}  # fmt: skip
    return json.dumps({"fps": FPS, "channels": channels})


def mapping_rotations(rng: np.random.Generator, n: int = 200_000) -> str:
    """One rotation channel of ``n`` keys written as mappings with quaternions."""
    t = np.cumsum(rng.uniform(0.01, 0.1, n))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    lines = [f"    - {{t: {a!r}, quat: [{w!r}, {x!r}, {y!r}, {z!r}]}}\n"
             for a, (w, x, y, z) in zip(t.tolist(), q.tolist(), strict=True)]  # fmt: skip
    return "channels:\n  r:\n    interp: slerp\n    keys:\n" + "".join(lines)


def pairs(rng: np.random.Generator, n: int = 200_000) -> str:
    """One scalar channel of ``n`` ``[t, v]`` keys, one per line."""
    t = np.cumsum(rng.uniform(0.01, 0.1, n))
    lines = [f"      - [{a!r}, {b!r}]\n" for a, b in zip(t.tolist(), np.sin(t).tolist(), strict=True)]
    return "channels:\n  x:\n    interp: catmull-rom\n    keys:\n" + "".join(lines)
