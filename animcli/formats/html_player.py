"""The HTML player (``render -o out.html``): one self-contained page that draws the figure live.

The posed figure of render stage 1 (world coordinates of every primitive at every frame) is
embedded as compact JSON — integers in a fixed quantum of the figure's extent, each frame stored
as its change from the previous one, static primitives once — with the camera and view fit of
stage 2. The page's script projects and draws it on a ``<canvas>`` as stage 3 draws PNG frames
(the same line widths, depth order, hidden back faces, labels, trail and time overlay), so a
frame of the player matches the frame ``render -o DIR/`` writes. Controls: Play/Pause, a time
slider from start to end (key times marked with a ``<datalist>``), speed, loop / once /
ping-pong, ArrowLeft/ArrowRight to step one frame, the time and frame as text, and in 3D drag to
orbit. Nothing is fetched: the page holds no URL at all. The page itself is
``player_page.html`` beside this module.
"""

from __future__ import annotations

import html
import json
import re
from collections.abc import Callable
from importlib import resources
from typing import Any

import numpy as np

from ..output.atomic import atomic_file
from ..output.posed import GRID_COLOR
from ..output.render import SUPERSAMPLE
from ..output.scene import TRAIL_COLOR, Scene, label_color

Progress = Callable[[int, int], None]
QUANTUM_STEPS = 2**17  # the figure's extent in integer steps (far below a pixel)


def _encode(points: np.ndarray, origin: np.ndarray, quantum: float, dim: int) -> dict[str, Any]:
    """Points ``(F, P, 3)`` as integers: static (one frame) or first frame then per-frame changes."""
    q = np.rint((points[..., :dim] - origin[:dim]) / quantum).astype(np.int64)
    if np.all(q == q[:1]):
        return {"s": 1, "n": int(q.shape[1]), "d": q[0].ravel().tolist()}
    delta = np.diff(q, axis=0, prepend=np.zeros_like(q[:1]))
    return {"s": 0, "n": int(q.shape[1]), "d": delta.ravel().tolist()}


def payload(scene: Scene, fps: float, keys: list[float]) -> dict[str, Any]:
    """What the page draws, as plain JSON-ready data."""
    fig = scene.world
    assert fig is not None
    dim = fig.dim
    everything = np.concatenate([it.points.reshape(-1, 3) for it in fig.items] + [fig.origins.reshape(-1, 3)])
    everything = everything[np.all(np.isfinite(everything), axis=1)]
    lo, hi = everything.min(axis=0), everything.max(axis=0)
    quantum = float(max(np.max(hi - lo), 1e-9)) / QUANTUM_STEPS
    items = []
    group, last_joint, faces = -1, None, 0
    for i, it in enumerate(fig.items):
        if it.kind == "dot" and not scene.view.get("joints", True):  # --no-joints
            continue
        entry: dict[str, Any] = {"k": it.kind, "c": it.color, "p": _encode(it.points, lo, quantum, dim)}
        if it.role == "label":
            entry["c"] = label_color(scene.background)
            entry["t"] = it.text
            entry["drop"] = scene.view.get("label_drop", {}).get(i, 0.0)
        if it.role != "figure":
            entry["r"] = it.role
        if it.outline:
            entry["o"] = it.outline
        if it.fill:
            entry["f"] = it.fill
        if it.radius is not None:
            entry["rad"] = _encode(np.asarray(it.radius, dtype=np.float64).reshape(-1, 1, 1), np.zeros(1), quantum, 1)
        if it.normal is not None:  # box faces come six at a time: the box's centre gives the normal
            if faces == 0 or it.joint != last_joint:
                group, faces = group + 1, 0
            faces = (faces + 1) % 6
            last_joint = it.joint
            entry["g"] = group
        items.append(entry)
    trail = int(scene.view.get("trail", -1))
    return {
        "size": list(scene.size), "fps": fps, "times": np.asarray(scene.times).tolist(), "keys": keys,
        "dim": dim, "background": scene.background, "lineWidth": scene.line_width, "ss": SUPERSAMPLE,
        "grid": GRID_COLOR, "trailColor": TRAIL_COLOR, "label": label_color(scene.background),
        "origin": lo.tolist(), "quantum": quantum, "mid": scene.view["mid"], "scale": scene.view["scale"],
        "camera": scene.view.get("camera"), "items": items, "showTime": scene.show_time,
        "trail": _encode(fig.origins[trail][:, None, :], lo, quantum, dim) if trail >= 0 else None,
    }  # fmt: skip


PLACEHOLDER = re.compile(r"__(TITLE|DATA|W|H)__")
SCRIPT_ESCAPES = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026", "\u2028": "\\u2028", "\u2029": "\\u2029"}


def script_json(data: Any) -> str:
    """``data`` as JSON that is safe inside a ``<script>`` element: ``<``, ``>``, ``&`` and the
    line separators U+2028/2029 written as ``\\u`` escapes, so no text in it (``</script>``,
    ``<!--<script>``) can end or change the element; ``JSON.parse`` reads it back unchanged."""
    text = json.dumps(data, separators=(",", ":"), ensure_ascii=False)
    return re.sub("[<>&\u2028\u2029]", lambda m: SCRIPT_ESCAPES[m.group(0)], text)


def fill(template: str, title: str, data: Any, size: tuple[int, int]) -> str:
    """The page: every placeholder of ``template`` replaced in one pass, so nothing a value holds
    (a title of ``__DATA__``) is read as a placeholder again; the title HTML-escaped."""
    values = {"TITLE": html.escape(title, quote=True), "DATA": script_json(data), "W": str(int(size[0])),
              "H": str(int(size[1]))}  # fmt: skip
    return PLACEHOLDER.sub(lambda m: values[m.group(1)], template)


def write(scene: Scene, path: str, fps: float, progress: Progress | None = None, keys: list[float] | None = None,
          title: str = "animcli") -> None:  # fmt: skip
    """The player page for ``scene`` at ``fps``; ``keys`` are marked on the time slider."""
    template = resources.files("animcli.formats").joinpath("player_page.html").read_text(encoding="utf-8")
    page = fill(template, title, payload(scene, fps, keys or []), scene.size)
    with atomic_file(path, "w") as fh:
        fh.write(page)
    if progress:
        progress(scene.frames, scene.frames)
