"""Writing tables, rendering the arm, and starting the command."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import animcli
from animcli.formats.delimited import write_delimited

from .harness import REPEATS, Case

ROOT = Path(__file__).resolve().parent.parent
ROWS, COLS = 1_000_000, 8
STARTUP_REPEATS = 21  # process start-up is noisy: more runs


def csv_case(rng: np.random.Generator, folder: str) -> Case:
    table = rng.normal(size=(ROWS, COLS)) * 10.0 ** rng.integers(-3, 4, size=(ROWS, COLS))
    header = [f"c{i}" for i in range(COLS)]
    ours_path, theirs_path = os.path.join(folder, "ours.csv"), os.path.join(folder, "savetxt.csv")

    def ours() -> None:
        with open(ours_path, "w", newline="") as fh:
            write_delimited(fh, header, (table[a : a + 65536] for a in range(0, ROWS, 65536)), ",", None, ROWS)

    def theirs() -> None:
        np.savetxt(theirs_path, table, fmt="%.17g", delimiter=",", header=",".join(header), comments="")

    ours()
    back = np.loadtxt(ours_path, delimiter=",", skiprows=1, max_rows=20000)
    assert np.array_equal(back, table[:20000]), "CSV must round-trip exactly"
    return Case("CSV 1e6 x 8, exact round trip", "numpy.savetxt(fmt='%.17g')", ours, theirs, 1.0)


def _arm_render_case(folder: str, size: tuple[int, int], suffix: str, name: str, peer: str) -> Case:
    """The arm's 301 frames written by animcli's writer for ``suffix`` against matplotlib's
    FuncAnimation doing the same figure (PillowWriter for GIF, FFMpegWriter for MP4)."""
    from animcli.formats import writer_for
    from animcli.output.scene import Settings, build_scene

    clip = animcli.load(ROOT / "examples" / "arm.yaml")
    times = np.linspace(clip.start, clip.end, 301)
    writer = writer_for(f"x{suffix}", "animation")

    def ours() -> None:
        scene = build_scene(clip, times, Settings.from_clip(clip, size=size))
        writer.write(scene, os.path.join(folder, f"ours{suffix}"), 30.0)

    scene = build_scene(clip, times, Settings.from_clip(clip, size=size))

    def theirs() -> None:
        if suffix == ".mp4":
            import imageio_ffmpeg
            import matplotlib

            matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
        matplotlib_animation(scene, os.path.join(folder, f"mpl{suffix}"), video=suffix == ".mp4")

    return Case(name, peer, ours, theirs, 4.0, repeats=3 if suffix == ".mp4" else REPEATS)


def render_case(folder: str) -> Case:
    return _arm_render_case(folder, (256, 256), ".gif", "render arm, 301 frames 256x256",
                            "matplotlib FuncAnimation + PillowWriter")  # fmt: skip


def video_case(folder: str) -> Case:
    """MP4 of the arm: ours against matplotlib's FuncAnimation + FFMpegWriter on the same figure."""
    return _arm_render_case(folder, (480, 480), ".mp4", "render arm to MP4, 301 frames 480x480",
                            "matplotlib FuncAnimation + FFMpegWriter")  # fmt: skip


def matplotlib_animation(scene, path: str, video: bool = False) -> None:  # type: ignore[no-untyped-def]
    """The same figure drawn the usual way: one figure, artists updated per frame (a GIF, or with
    ``video`` an H.264 MP4 through ffmpeg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Circle

    width, height = scene.size
    fig = plt.figure(figsize=(width / 100, height / 100), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    ax.set_axis_off()
    artists = []
    for item in scene.items:
        if item.kind == "line":
            (a,) = ax.plot([], [], color=item.color, lw=scene.line_width * 0.75, solid_capstyle="round")
        elif item.kind == "circle":
            a = Circle((0, 0), 1, fill=False, color=item.color, lw=scene.line_width * 0.75)
            ax.add_patch(a)
        elif item.kind == "dot":
            (a,) = ax.plot([], [], "o", color=item.color, ms=4)
        else:
            a = None
        artists.append(a)
    (trail,) = ax.plot([], [], color="#f0a030", lw=1)

    def update(f: int) -> list:
        for item, a in zip(scene.items, artists, strict=True):
            if a is None:
                continue
            if item.kind == "circle":
                a.center = tuple(item.points[f, 0])
                a.set_radius(float(item.radius[f]))
            else:
                a.set_data(item.points[f, :, 0], item.points[f, :, 1])
        if scene.trail is not None:
            trail.set_data(scene.trail[: f + 1, 0], scene.trail[: f + 1, 1])
        return [a for a in artists if a is not None]

    anim = FuncAnimation(fig, update, frames=scene.frames, blit=False)
    if video:
        from matplotlib.animation import FFMpegWriter

        anim.save(path, writer=FFMpegWriter(fps=30, codec="libx264", extra_args=["-pix_fmt", "yuv420p", "-crf", "20"]))
    else:
        anim.save(path, writer=PillowWriter(fps=30))
    plt.close(fig)


def startup_case(folder: str) -> Case:
    clip = os.path.join(folder, "three.yaml")
    Path(clip).write_text("channels: {x: {keys: [[0, 0], [1, 5], [2, 0]]}}\n")
    animcli_cmd = [sys.executable, "-c", "from animcli.cli import main; main()", "interpolate", clip]
    import_cmd = [sys.executable, "-c", "import numpy, yaml, click"]

    # both with bytecode caching, as after any normal install (some shells turn it off)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}

    def ours() -> None:
        subprocess.run(animcli_cmd, check=True, stdout=subprocess.DEVNULL, env=env)

    def theirs() -> None:
        subprocess.run(import_cmd, check=True, env=env)

    # a ratio >= 1/1.2 means our start-up is at most 1.2x the bare imports
    return Case("start-up: interpolate a 3-key clip", "python -c 'import numpy, yaml, click'", ours, theirs,
                1 / 1.2, repeats=STARTUP_REPEATS)  # fmt: skip


def tempdir() -> tempfile.TemporaryDirectory:  # type: ignore[type-arg]
    return tempfile.TemporaryDirectory(prefix="animcli-bench-")
