"""Video writers: H.264 in MP4 and VP9 in WebM, through imageio-ffmpeg (``animcli[video]``).

Frames are drawn at twice the size and box-filtered down (antialiasing; GIF and PNG frames use
three times, but a codec smooths edges anyway) and streamed to ffmpeg one at a time as they are
drawn (memory stays flat in the number of frames), at the exact frame rate (passed as a
rational), as ``yuv420p`` with even sizes (an odd width or height gets one more column or row of
background). MP4 gets ``+faststart`` so it
plays while it downloads. The file is written beside the target under a temporary name and
renamed when ffmpeg has finished, so a failed or interrupted render leaves nothing behind.
"""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Callable

import numpy as np

from ..errors import OutputError
from ..output.atomic import atomic_path
from ..output.posed import hex_rgb
from ..output.render import frames
from ..output.scene import Scene

Progress = Callable[[int, int], None]
EXTRA = "pip install 'animcli[video]'"
VIDEO_SUPERSAMPLE = 2  # antialiasing: the codec smooths edges too, so 2x2 (GIF and PNG frames use 3x3)
CODECS = {  # suffix: (codec, default CRF, extra ffmpeg output options)
    ".mp4": ("libx264", 20, ["-movflags", "+faststart", "-preset", "veryfast"]),
    ".webm": ("libvpx-vp9", 32, ["-b:v", "0", "-row-mt", "1", "-deadline", "good", "-cpu-used", "4"]),
}


def available() -> bool:
    """Whether the video extra (imageio-ffmpeg, which ships an ffmpeg) is installed."""
    return importlib.util.find_spec("imageio_ffmpeg") is not None


def require() -> None:
    """``OutputError`` (exit 1) naming the extra when it is missing: checked before any work."""
    if not available():
        raise OutputError(f"writing video needs the video extra, which is not installed: {EXTRA}")


def write(scene: Scene, path: str, fps: float, progress: Progress | None = None, quality: int | None = None) -> None:
    """A video of the scene at ``fps`` frames a second; ``quality`` is the CRF (lower is better;
    default 20 for H.264, 32 for VP9)."""
    require()
    suffix = os.path.splitext(path)[1].lower()
    codec, crf, options = CODECS[suffix]
    try:
        with atomic_path(path, suffix) as tmp:
            _encode(scene, tmp, fps, progress, codec, quality if quality is not None else crf, options)
    except RuntimeError as exc:  # ffmpeg refused or failed (atomic_path reports OSError itself)
        raise OutputError(f"{path}: the video encoder failed: {exc}") from None


def _encode(scene: Scene, tmp: str, fps: float, progress: Progress | None, codec: str, crf: int,
            options: list[str]) -> None:  # fmt: skip
    """Stream the scene's frames through ffmpeg into ``tmp``, padded to even sizes."""
    import imageio_ffmpeg

    width, height = scene.size
    even = (width + width % 2, height + height % 2)
    background = np.array(hex_rgb(scene.background), dtype=np.uint8)
    writer = imageio_ffmpeg.write_frames(
        tmp, even, fps=fps, codec=codec, pix_fmt_in="rgb24", pix_fmt_out="yuv420p", quality=None,
        macro_block_size=1, ffmpeg_log_level="error", output_params=["-crf", str(crf), *options],
    )  # fmt: skip
    writer.send(None)  # start ffmpeg
    padded = np.empty((even[1], even[0], 3), dtype=np.uint8)
    padded[:] = background
    for k, frame in enumerate(frames(scene, VIDEO_SUPERSAMPLE)):
        padded[:height, :width] = np.asarray(frame)
        writer.send(padded)
        if progress:
            progress(k + 1, scene.frames)
    writer.close()
