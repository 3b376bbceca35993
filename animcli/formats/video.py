"""Video writers: H.264 in MP4 and VP9 in WebM, through imageio-ffmpeg (``animcli[video]``).

Frames are drawn at twice the size and box-filtered down (antialiasing; GIF and PNG frames use
three times, but a codec smooths edges anyway) and streamed to ffmpeg one at a time as they are
drawn (memory stays flat in the number of frames), at the exact frame rate (passed as a
rational), as ``yuv420p`` with even sizes (an odd width or height gets one more column or row of
background). MP4 gets ``+faststart`` so it
plays while it downloads. The file is written beside the target under a temporary name and
renamed only when ffmpeg has exited with status 0 and the file is on disk, so a failed (a full
disk) or interrupted render leaves nothing behind and an existing file untouched.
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
    default 20 for H.264, 32 for VP9). The file replaces ``path`` only when ffmpeg exited with
    status 0 and the file is on disk; otherwise one :class:`OutputError` line says what failed
    (ffmpeg's last message, such as "No space left on device") and an existing file stays."""
    require()
    suffix = os.path.splitext(path)[1].lower()
    codec, crf, options = CODECS[suffix]
    with atomic_path(path, suffix) as tmp:
        _encode(scene, tmp, path, fps, progress, codec, quality if quality is not None else crf, options)


def _encode(scene: Scene, tmp: str, path: str, fps: float, progress: Progress | None, codec: str, crf: int,
            options: list[str]) -> None:  # fmt: skip
    """Stream the scene's frames through ffmpeg into ``tmp``, padded to even sizes, and check its
    exit status. ffmpeg runs in a session of its own (a Ctrl-C reaches animcli only, which stops
    it) with its messages kept in a file, so nothing of it reaches the terminal."""
    import subprocess
    import tempfile
    from fractions import Fraction

    import imageio_ffmpeg

    width, height = scene.size
    even = (width + width % 2, height + height % 2)
    background = np.array(hex_rgb(scene.background), dtype=np.uint8)
    rate = Fraction(fps).limit_denominator(1_000_000)
    command = [
        imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-nostdin", "-hide_banner", "-loglevel", "error",
        "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{even[0]}x{even[1]}", "-r", str(rate), "-i", "pipe:0",
        "-an", "-c:v", codec, "-pix_fmt", "yuv420p", "-crf", str(crf), *options, tmp,
    ]  # fmt: skip
    padded = np.empty((even[1], even[0], 3), dtype=np.uint8)
    padded[:] = background
    with tempfile.TemporaryFile() as log:
        try:
            encoder = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=log,
                                       start_new_session=True)  # fmt: skip
        except OSError as exc:
            raise OutputError(f"{path}: cannot start the video encoder: {exc.strerror or exc}") from None
        assert encoder.stdin is not None
        try:
            try:
                for k, frame in enumerate(frames(scene, VIDEO_SUPERSAMPLE)):
                    padded[:height, :width] = np.asarray(frame)
                    encoder.stdin.write(padded.tobytes())
                    if progress:
                        progress(k + 1, scene.frames)
                encoder.stdin.close()
            except BrokenPipeError:  # ffmpeg stopped reading: its exit status and message tell why
                pass
            status = encoder.wait()
        except BaseException:
            encoder.kill()
            encoder.wait()
            raise
        if status != 0:
            log.seek(0)
            raise OutputError(f"{path}: the video encoder failed: {_last_message(log.read(), status)}")


def _last_message(text: bytes, status: int) -> str:
    """ffmpeg's last line of error output (what failed), or its exit status."""
    lines = [ln.strip() for ln in text.decode("utf-8", "replace").splitlines() if ln.strip()]
    if not lines:
        return f"ffmpeg exited with status {status}"
    line = lines[-1]
    return line if len(line) <= 240 else line[:237] + "..."
