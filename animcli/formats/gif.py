"""The GIF writer: every frame mapped to one fixed palette, delays that keep the running time.

Each frame is mapped to one palette through a lookup table made once for the whole animation, so
no frame is quantised on its own. Written atomically: a temporary file beside the target, renamed
at the end.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..errors import LimitError, UsageError
from ..output.atomic import atomic_file
from ..output.posed import hex_rgb
from ..output.render import frames
from ..output.scene import TRAIL_COLOR, Scene

Progress = Callable[[int, int], None]


def palette_for(scene: Scene) -> NDArray[np.uint8]:
    """Up to 256 RGB colours: each drawn colour blended with the background in even steps."""
    bg = np.array(hex_rgb(scene.background), dtype=float)
    base = {hex_rgb(it.color) for it in scene.items} | {hex_rgb(it.outline) for it in scene.items if it.outline}
    base |= {hex_rgb(it.fill) for it in scene.items if it.fill}
    if scene.show_time:
        from ..output.scene import label_color

        base.add(hex_rgb(label_color(scene.background)))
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


GIF_PIXEL_BUDGET = 1 << 30  # frames x width x height held while a GIF is written (its encoder keeps every frame)
GIF_MAX_FPS = 50.0  # browsers play shorter delays than 20 ms as 100 ms
GIF_MAX_DELAY_CS = 65535  # a GIF delay is a 16-bit count of 10 ms units


def playable_rate(rate: float, from_flag: bool) -> tuple[float, str | None]:
    """The frame rate a GIF can play and a warning when it differs: at most 50 fps; a frame
    longer than 655.35 s is refused (``UsageError`` when the rate came from ``--fps``)."""
    if rate > GIF_MAX_FPS:
        note = (f"a GIF plays at most {GIF_MAX_FPS:g} fps (browsers slow shorter delays to 100 ms); "
                f"frames at {rate:g} fps dropped to {GIF_MAX_FPS:g} fps (PNG frames keep every one)")  # fmt: skip
        return GIF_MAX_FPS, note
    if 100.0 / rate > GIF_MAX_DELAY_CS:
        message = (f"a GIF frame lasts at most {GIF_MAX_DELAY_CS / 100:g} s, and {rate:g} fps asks "
                   f"{1 / rate:g} s per frame; give a higher --fps or write PNG frames")  # fmt: skip
        raise UsageError(message) if from_flag else LimitError(message)
    return rate, None


def gif_delays(frames: int, fps: float) -> list[int]:
    """Frame delays in ms, whole 10 ms units, distributed so the running total stays exact:
    frame ``k`` ends at ``round(100 (k+1) / fps)`` centiseconds (30 fps: 30, 40, 30, 30, 40, 30, ...)."""
    ends = np.floor(np.arange(1, frames + 1) * (100.0 / fps) + 0.5).astype(np.int64)
    delays = np.diff(np.concatenate(([0], ends)))
    return (np.maximum(delays, 1) * 10).tolist()


def write(scene: Scene, path: str, fps: float, progress: Progress | None = None) -> None:
    """An animated GIF that loops forever, ``fps`` frames a second (at most 50; see :func:`gif_delays`)."""
    from PIL import Image

    width, height = scene.size
    held = scene.frames * width * height
    if held > GIF_PIXEL_BUDGET:
        raise LimitError(f"a GIF of {scene.frames:,} frames at {width}x{height} holds {held:,} pixels while it is "
                         f"written, more than the {GIF_PIXEL_BUDGET:,} animcli allows; lower --size or --fps, or write "
                         "a video or PNG frames, which stream")  # fmt: skip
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
