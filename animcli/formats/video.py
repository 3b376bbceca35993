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

import contextlib
import importlib.util
import os
import tempfile
from collections.abc import Callable

import numpy as np

from ..errors import OutputError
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
    import imageio_ffmpeg

    suffix = os.path.splitext(path)[1].lower()
    codec, crf, options = CODECS[suffix]
    width, height = scene.size
    even = (width + width % 2, height + height % 2)
    background = np.array(hex_rgb(scene.background), dtype=np.uint8)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise OutputError(f"{path}: folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=".animcli-", suffix=suffix, dir=folder)
    os.close(fd)
    try:
        writer = imageio_ffmpeg.write_frames(
            tmp, even, fps=fps, codec=codec, pix_fmt_in="rgb24", pix_fmt_out="yuv420p", quality=None,
            macro_block_size=1, ffmpeg_log_level="error", output_params=["-crf", str(quality if quality is not None
                                                                                   else crf), *options],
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
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError | RuntimeError) and not isinstance(exc, OutputError):
            raise OutputError(f"{path}: the video encoder failed: {exc}") from None
        raise
