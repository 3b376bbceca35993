"""Rasterising a scene into frames: the pixels stage of ``render``.

Frames are drawn with Pillow (which imageio and matplotlib bring) at 3× the target size (less for
frames so large that it would pass ``MAX_DRAWN_PIXELS``) and
box-filtered down, which antialiases every edge. The animation writers of ``animcli.formats``
(GIF, PNG frames) take these frames.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from .posed import GRID_COLOR, hex_rgb
from .scene import TRAIL_COLOR, Item, Scene, label_color

SUPERSAMPLE = 3
MAX_DRAWN_PIXELS = 40_000_000  # pixels of one supersampled frame (8000x8000 at 3x was 1.7 GB); larger ones take less


def frames(scene: Scene, supersample: int = SUPERSAMPLE) -> Iterator[object]:
    """RGB ``PIL.Image`` frames, one per sample time, drawn at ``supersample`` times the size and
    box-filtered down (3 for GIF and PNG; video, which its codec smooths anyway, takes 2)."""
    from PIL import Image, ImageDraw, ImageFont

    width, height = scene.size
    ss = max(1, min(supersample, int(np.sqrt(MAX_DRAWN_PIXELS / (width * height)))))  # large frames: less
    big = (width * ss, height * ss)
    lw = max(1, round(scene.line_width * ss))
    try:
        font = ImageFont.load_default(size=12 * ss)
    except TypeError:  # Pillow < 10.1
        font = ImageFont.load_default()
    background = hex_rgb(scene.background)
    colors = {it.color: hex_rgb(it.color) for it in scene.items}
    outlines = {it.outline: hex_rgb(it.outline) for it in scene.items if it.outline}
    outlines |= {it.fill: hex_rgb(it.fill) for it in scene.items if it.fill}
    order = scene.order
    for f in range(scene.frames):
        image = Image.new("RGB", big, background)
        draw = ImageDraw.Draw(image)
        if scene.trail is not None and f > 0:
            draw.line([tuple(p) for p in scene.trail[: f + 1] * ss], fill=hex_rgb(TRAIL_COLOR), width=max(1, lw // 2))
        sequence = order[f] if order is not None else range(len(scene.items))
        for k in sequence:
            _draw_item(draw, scene.items[k], f, ss, lw, colors, outlines, font, background)
        if scene.show_time and scene.times is not None:
            draw.text((8 * ss, 8 * ss), time_text(float(scene.times[f])), fill=label_color(scene.background), font=font,
                      stroke_width=ss, stroke_fill=background)  # fmt: skip
        yield image.reduce(ss)  # the mean of each ss × ss block


def time_text(t: float) -> str:
    """The time overlay's text: ``t = 1.250 s``."""
    return f"t = {t:.3f} s"


def _draw_item(draw, item: Item, f: int, ss: int, lw: int, colors, outlines, font, background) -> None:  # type: ignore[no-untyped-def]
    if item.visible is not None and not item.visible[f]:
        return
    pts = item.points[f] * ss
    color = colors[item.color]
    if item.kind == "line":
        width = max(1, lw // 2) if item.color == GRID_COLOR else lw
        draw.line([tuple(p) for p in pts], fill=color, width=width, joint="curve")
    elif item.kind == "polygon":
        draw.polygon([tuple(p) for p in pts], fill=color, outline=outlines[item.outline], width=max(1, lw // 2))
    elif item.kind == "circle":
        assert item.radius is not None
        r = float(item.radius[f]) * ss
        x, y = pts[0]
        draw.ellipse((x - r, y - r, x + r, y + r), outline=color, width=lw,
                     fill=outlines[item.fill] if item.fill else None)  # fmt: skip
    elif item.kind == "dot":
        assert item.radius is not None
        r = float(item.radius[f]) * ss
        x, y = pts[0]
        draw.ellipse((x - r, y - r, x + r, y + r), fill=color)
    else:
        x, y = pts[0]
        # a halo in the background colour keeps the text readable over any line it crosses
        draw.text((x, y + 8 * ss), item.text, fill=color, font=font, anchor="mt", stroke_width=ss,
                  stroke_fill=background)  # fmt: skip
