"""Rasterising a scene into frames, and writing them as a GIF or a folder of PNGs.

Frames are drawn with Pillow (which imageio and matplotlib bring) at 3× the target size and
box-filtered down, which antialiases every edge. For a GIF each frame is mapped to one fixed
palette through a lookup table made once for the whole animation, so no frame is quantised on
its own. Written atomically: a temporary file beside the target (or frames in a temporary folder), moved
into place at the end.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
from numpy.typing import NDArray

from .atomic import atomic_file
from .frames_folder import write_frames_folder
from .scene import GRID_COLOR, TRAIL_COLOR, Item, Scene, hex_rgb

SUPERSAMPLE = 3
Progress = Callable[[int, int], None]


def frames(scene: Scene) -> Iterator[object]:
    """RGB ``PIL.Image`` frames, one per sample time."""
    from PIL import Image, ImageDraw, ImageFont

    width, height = scene.size
    ss = SUPERSAMPLE
    big = (width * ss, height * ss)
    lw = max(1, round(scene.line_width * ss))
    try:
        font = ImageFont.load_default(size=12 * ss)
    except TypeError:  # Pillow < 10.1
        font = ImageFont.load_default()
    background = hex_rgb(scene.background)
    colors = {it.color: hex_rgb(it.color) for it in scene.items}
    outlines = {it.outline: hex_rgb(it.outline) for it in scene.items if it.outline}
    order = scene.order
    for f in range(scene.frames):
        image = Image.new("RGB", big, background)
        draw = ImageDraw.Draw(image)
        if scene.trail is not None and f > 0:
            draw.line([tuple(p) for p in scene.trail[: f + 1] * ss], fill=hex_rgb(TRAIL_COLOR), width=max(1, lw // 2))
        sequence = order[f] if order is not None else range(len(scene.items))
        for k in sequence:
            _draw_item(draw, scene.items[k], f, ss, lw, colors, outlines, font, background)
        yield image.reduce(ss)  # the mean of each ss × ss block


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
        draw.ellipse((x - r, y - r, x + r, y + r), outline=color, width=lw)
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


# --- palette --------------------------------------------------------------------------------


def palette_for(scene: Scene) -> NDArray[np.uint8]:
    """Up to 256 RGB colours: each drawn colour blended with the background in even steps."""
    bg = np.array(hex_rgb(scene.background), dtype=float)
    base = {hex_rgb(it.color) for it in scene.items} | {hex_rgb(it.outline) for it in scene.items if it.outline}
    base |= {hex_rgb(TRAIL_COLOR)}
    base.discard(tuple(int(c) for c in bg))  # type: ignore[arg-type]
    levels = max(2, min(32, 255 // max(1, len(base))))
    colors = [bg]
    for c in sorted(base):
        for k in range(1, levels + 1):
            colors.append(bg + (np.array(c, dtype=float) - bg) * k / levels)
    return np.clip(np.round(np.array(colors)), 0, 255).astype(np.uint8)[:256]


class PaletteMap:
    """Maps RGB frames to palette indices through a lookup table over colours quantised to 6 bits
    per channel, filled only for the colours that occur (antialiased frames have a few hundred)."""

    BITS = 6

    def __init__(self, palette: NDArray[np.uint8]) -> None:
        self.palette = palette.astype(np.int32)
        self.table = np.full(1 << (3 * self.BITS), -1, dtype=np.int16)

    def __call__(self, image: object) -> NDArray[np.uint8]:
        rgb = np.asarray(image)
        shift = 8 - self.BITS
        q = rgb >> shift
        codes = (q[..., 0].astype(np.int32) << (2 * self.BITS)) | (q[..., 1].astype(np.int32) << self.BITS) | q[..., 2]
        index = self.table[codes]
        missing = index < 0
        if np.any(missing):
            new = np.unique(codes[missing])
            # the colour at the centre of each quantisation cell
            half = 1 << (shift - 1)
            centre = np.stack(((new >> (2 * self.BITS)) & 63, (new >> self.BITS) & 63, new & 63), axis=1)
            centre = (centre << shift) + half
            d = ((centre[:, None, :] - self.palette[None]) ** 2).sum(axis=-1)
            self.table[new] = np.argmin(d, axis=1)
            index = self.table[codes]
        return index.astype(np.uint8)


# --- writers --------------------------------------------------------------------------------


GIF_MAX_FPS = 50.0  # browsers play shorter delays than 20 ms as 100 ms
GIF_MAX_DELAY_CS = 65535  # a GIF delay is a 16-bit count of 10 ms units


def gif_delays(frames: int, fps: float) -> list[int]:
    """Frame delays in ms, whole 10 ms units, distributed so the running total stays exact:
    frame ``k`` ends at ``round(100 (k+1) / fps)`` centiseconds (30 fps: 30, 40, 30, 30, 40, 30, ...)."""
    ends = np.floor(np.arange(1, frames + 1) * (100.0 / fps) + 0.5).astype(np.int64)
    delays = np.diff(np.concatenate(([0], ends)))
    return (np.maximum(delays, 1) * 10).tolist()


def write_gif(scene: Scene, path: str, fps: float, progress: Progress | None = None) -> None:
    """An animated GIF that loops forever, ``fps`` frames a second (at most 50; see :func:`gif_delays`)."""
    from PIL import Image

    palette = palette_for(scene)
    to_index = PaletteMap(palette)
    flat = palette.reshape(-1).tolist()
    flat += [0] * (768 - len(flat))
    images = []
    for k, frame in enumerate(frames(scene)):
        p = Image.fromarray(to_index(frame), mode="P")
        p.putpalette(flat)
        images.append(p)
        if progress:
            progress(k + 1, scene.frames)
    duration = gif_delays(len(images), fps)
    with atomic_file(path, "wb") as fh:
        images[0].save(fh, format="GIF", save_all=True, append_images=images[1:], duration=duration, loop=0,
                       optimize=False, disposal=1)  # fmt: skip


def write_png_folder(scene: Scene, folder: str, progress: Progress | None = None) -> None:
    """``frame_00000.png``, ... in ``folder`` (see ``frames_folder`` for which folders are used)."""
    write_frames_folder(folder, frames(scene), scene.frames, progress)
