"""Renders people share and scrub (issue 17): MP4/WebM decoded back (frame count, rate, size, the
figure's joints where forward kinematics puts them), the HTML player in headless Chromium (its
controls step to frames whose joints sit where the PNG frames put them; playing one second
advances about fps frames), and the overlays and fills every output shares."""

from __future__ import annotations

import os
import re
from pathlib import Path

import browser
import numpy as np
import pytest
from click.testing import CliRunner

from animcli import load
from animcli.cli.main import cli
from animcli.output.scene import Settings, build_scene
from animcli.timegrid import TimeGrid

ROOT = Path(__file__).resolve().parent.parent
ARM, ROBOT = ROOT / "examples" / "arm.yaml", ROOT / "examples" / "robot.yaml"
needs_video = pytest.mark.skipif(not __import__("animcli.formats.video", fromlist=["x"]).available(),
                                 reason="imageio-ffmpeg (animcli[video]) is not installed")  # fmt: skip
needs_browser = pytest.mark.skipif(browser.chromium() is None, reason="no headless Chromium on this machine")


def _render(*args: str) -> str:
    result = CliRunner().invoke(cli, ["render", *args])
    assert result.exit_code == 0, result.output
    return result.stderr


def _joints(example: Path, size: tuple[int, int] | None = None, fps: float | None = None,
            end: float | None = None) -> tuple[np.ndarray, list]:  # fmt: skip
    """The frames' times and, per joint dot, its pixels ``(F, 2)`` and colour, as render lays them out."""
    clip = load(str(example))
    grid = TimeGrid.for_clip(clip.start, clip.end, fps or clip.render.get("fps") or clip.fps, end=end).all()
    scene = build_scene(clip, grid, Settings.from_clip(clip, size=size))
    dots = [(it.points[:, 0], it.color) for it in scene.items if it.kind == "dot"]
    return grid, dots


def _dot_at(image: np.ndarray, xy: np.ndarray, color: str, reach: int = 6) -> np.ndarray | None:
    """The centroid of the pixels of ``color`` within ``reach`` of ``xy``, or ``None``."""
    rgb = np.array([int(color[i : i + 2], 16) for i in (1, 3, 5)])
    x0, y0 = round(float(xy[0])), round(float(xy[1]))
    ys, xs = np.mgrid[max(0, y0 - reach) : y0 + reach + 1, max(0, x0 - reach) : x0 + reach + 1]
    patch = image[ys, xs, :3].astype(int)
    near = np.abs(patch - rgb).max(axis=-1) < 40
    if not near.any():
        return None
    return np.array([xs[near].mean(), ys[near].mean()])


def _assert_joints(image: np.ndarray, dots: list, frame: int, what: str) -> None:
    for xy, color in dots:
        got = _dot_at(image, xy[frame], color)
        assert got is not None, (what, frame, color)
        assert np.abs(got - xy[frame]).max() <= 2.0, (what, frame, got, xy[frame])


# -- video -------------------------------------------------------------------------------------


@needs_video
@pytest.mark.parametrize("suffix, codec", [(".mp4", "h264"), (".webm", "vp9")])
def test_video_decodes_to_the_frames_render_draws(suffix: str, codec: str, tmp_path: Path) -> None:
    import imageio

    out = tmp_path / f"arm{suffix}"
    _render(str(ARM), "-o", str(out), "--size", "241x180", "--fps", "12")  # odd width: padded to even
    reader = imageio.get_reader(out)
    meta = reader.get_meta_data()
    assert meta["codec"] == codec and meta["size"] == (242, 180)
    assert abs(meta["fps"] - 12) < 1e-6
    frames = [np.asarray(f) for f in reader]
    times, dots = _joints(ARM, (241, 180), 12)
    assert len(frames) == len(times)
    for k in (0, len(frames) // 3, len(frames) - 1):
        _assert_joints(frames[k], dots, k, suffix)


@needs_video
def test_video_keeps_an_exact_uncommon_rate(tmp_path: Path) -> None:
    import subprocess

    import imageio_ffmpeg

    for suffix in (".mp4", ".webm"):
        out = tmp_path / f"arm{suffix}"
        _render(str(ARM), "-o", str(out), "--size", "96x96", "--fps", "23.976", "--end", "3")
        log = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-i", str(out), "-vf", "showinfo", "-f", "null", "-"],
                             capture_output=True, text=True).stderr  # fmt: skip
        pts = np.array([float(x) for x in re.findall(r"pts_time:([0-9.]+)", log)])
        assert len(pts) == len(TimeGrid.for_clip(0, 3, 23.976).all())
        mean = (pts[-1] - pts[0]) / (len(pts) - 1)
        # MP4 keeps the rate exactly; WebM's millisecond timestamps keep its mean
        assert abs(mean - 1 / 23.976) < (1e-7 if suffix == ".mp4" else 2e-5), suffix


def test_video_without_the_extra_names_it_and_writes_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from animcli.formats import video

    monkeypatch.setattr(video, "available", lambda: False)
    out = tmp_path / "arm.mp4"
    result = CliRunner().invoke(cli, ["render", str(ARM), "-o", str(out)])
    assert result.exit_code == 1
    assert "pip install 'animcli[video]'" in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not out.exists() and not list(tmp_path.iterdir())


def test_quality_applies_to_video_only() -> None:
    result = CliRunner().invoke(cli, ["render", str(ARM), "-o", "x.gif", "--quality", "20"])
    assert result.exit_code == 2 and "--quality" in result.stderr


def test_an_unknown_suffix_lists_the_formats() -> None:
    result = CliRunner().invoke(cli, ["render", str(ARM), "-o", "arm.avi"])
    assert result.exit_code == 2
    for name in (".gif", ".mp4", ".webm", ".html", "folder"):
        assert name in result.stderr


# -- overlays and fills, in every output -------------------------------------------------------


def test_time_overlay_and_hidden_joints(tmp_path: Path) -> None:
    import imageio.v3 as iio

    plain, timed, bare = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    _render(str(ARM), "-o", f"{plain}/", "--end", "0.5")
    _render(str(ARM), "-o", f"{timed}/", "--end", "0.5", "--time")
    _render(str(ARM), "-o", f"{bare}/", "--end", "0.5", "--no-joints")
    a, b, c = (iio.imread(p / "frame_00003.png") for p in (plain, timed, bare))
    corner = (slice(0, 30), slice(0, 120))
    assert np.abs(a[corner].astype(int) - 255).max() == 0 and np.abs(b[corner].astype(int) - 255).max() > 100
    _, dots = _joints(ARM, end=0.5)
    assert _dot_at(a, dots[0][0][3], dots[0][1]) is not None and _dot_at(c, dots[0][0][3], dots[0][1], 2) is None


def test_fills_colour_boxes_circles_and_closed_polylines(tmp_path: Path) -> None:
    import imageio.v3 as iio

    clip = tmp_path / "f.yaml"
    clip.write_text("""
channels: {x: {keys: [[0, 0], [1, 1]]}}
skeleton:
  a: {translate: [x, 0], draw: [{box: [2, 2], fill: "#ff0000"}]}
  b: {translate: [4, 0], draw: [{circle: 1, fill: "#00ff00"}]}
  c: {translate: [8, 0], draw: [{polyline: [[-1, -1], [1, -1], [0, 1], [-1, -1]], fill: "#0000ff"}]}
render: {size: [200, 60]}
""")
    _render(str(clip), "-o", f"{tmp_path}/frames/", "--fps", "2")
    image = iio.imread(tmp_path / "frames" / "frame_00000.png")
    loaded = load(str(clip))
    scene = build_scene(loaded, np.array([0.0]), Settings.from_clip(loaded))
    centres = [scene.project(np.array([[p, 0.0, 0.0]]))[0] for p in (0.0, 4.0, 8.0)]
    for (x, y), rgb in zip(centres, [(255, 0, 0), (0, 255, 0), (0, 0, 255)], strict=True):
        assert np.abs(image[int(y) + 8, int(x), :3].astype(int) - rgb).max() < 30  # below the joint dot
    bad = tmp_path / "bad.yaml"
    bad.write_text(clip.read_text().replace("[0, 1], [-1, -1]]", "[0, 1]]"))
    result = CliRunner().invoke(cli, ["check", str(bad)])
    assert result.exit_code == 1 and "closed polyline" in result.stderr


# -- the HTML player -------------------------------------------------------------------------


def test_the_player_is_one_small_offline_file(tmp_path: Path) -> None:
    out = tmp_path / "arm.html"
    _render(str(ARM), "-o", str(out))
    text = out.read_text()
    assert out.stat().st_size < 300_000
    assert not re.findall(r"(?:https?:)?//[A-Za-z0-9.-]+\.[a-z]{2,}", text.replace("http://www.w3.org", ""))
    assert re.search(r'<button[^>]*aria-label="play"', text) and 'type="range"' in text and "<datalist" in text
    assert "<canvas" in text and "<img" not in text and "base64" not in text


@needs_browser
def test_the_player_steps_to_frames_whose_joints_match_the_png_frames(tmp_path: Path) -> None:
    import imageio.v3 as iio

    page = tmp_path / "arm.html"
    _render(str(ARM), "-o", str(page))
    _render(str(ARM), "-o", f"{tmp_path}/frames/")
    times, dots = _joints(ARM)
    steps = {
        0: "",
        37: 'for(let i=0;i<37;i++)document.dispatchEvent(new KeyboardEvent("keydown",{key:"ArrowRight"}));',
        150: f'const s=document.getElementById("time");s.value={float(times[150])!r};'
        's.dispatchEvent(new Event("input"));',
    }
    for frame, script in steps.items():
        shot = browser.screenshot(page, script, tmp_path / f"shot{frame}.png", (480, 480))
        image = iio.imread(shot)
        _assert_joints(image, dots, frame, "player")
        _assert_joints(iio.imread(tmp_path / "frames" / f"frame_{frame:05d}.png"), dots, frame, "png frame")
    title = browser.title_after(page, 'document.title=document.getElementById("clock").textContent;', 500)
    assert "frame 1 of" in title


@needs_browser
def test_the_3d_player_draws_what_the_png_frame_shows(tmp_path: Path) -> None:
    import imageio.v3 as iio

    page = tmp_path / "robot.html"
    _render(str(ROBOT), "-o", str(page), "--time")
    _render(str(ROBOT), "-o", f"{tmp_path}/frames/", "--time")
    script = 'for(let i=0;i<60;i++)document.dispatchEvent(new KeyboardEvent("keydown",{key:"ArrowRight"}));'
    shot = iio.imread(browser.screenshot(page, script, tmp_path / "shot.png", (480, 480)))[:480, :480, :3]
    png = iio.imread(tmp_path / "frames" / "frame_00060.png")[:, :, :3]
    differ = np.abs(shot.astype(int) - png.astype(int)).max(axis=-1) > 80
    assert differ.mean() < 0.02  # antialiasing (and the time's font) differ at edges, nothing else
    if os.environ.get("ANIMCLI_DOC_IMAGES"):  # the README's picture of the player is this test's
        browser.screenshot(page, script, ROOT / "docs" / "images" / "player.png", (520, 600), flush=False)


@needs_browser
def test_dragging_orbits_the_3d_camera_and_no_joints_hides_the_dots(tmp_path: Path) -> None:
    import imageio.v3 as iio

    page = tmp_path / "robot.html"
    _render(str(ROBOT), "-o", str(page))
    still = iio.imread(browser.screenshot(page, "", tmp_path / "still.png", (480, 480)))
    drag = ('const c=document.getElementById("stage");'
            'c.dispatchEvent(new PointerEvent("pointerdown",{clientX:100,clientY:100,pointerId:1}));'
            'c.dispatchEvent(new PointerEvent("pointermove",{clientX:220,clientY:130,pointerId:1}));'
            'c.dispatchEvent(new PointerEvent("pointerup",{clientX:220,clientY:130,pointerId:1}));')  # fmt: skip
    turned = iio.imread(browser.screenshot(page, drag, tmp_path / "turned.png", (480, 480)))
    assert (np.abs(still.astype(int) - turned.astype(int)).max(axis=-1) > 80).mean() > 0.01
    arm = tmp_path / "arm.html"
    _render(str(ARM), "-o", str(arm), "--no-joints")
    image = iio.imread(browser.screenshot(arm, "", tmp_path / "bare.png", (480, 480)))
    _, dots = _joints(ARM)
    assert all(_dot_at(image, xy[0], color, 2) is None for xy, color in dots)


@needs_browser
def test_playing_one_second_advances_about_fps_frames(tmp_path: Path) -> None:
    page = tmp_path / "arm.html"
    _render(str(ARM), "-o", str(page))
    script = ('document.getElementById("play").click();'
              'setTimeout(()=>{document.title=document.getElementById("clock").textContent;},1000);')  # fmt: skip
    title = browser.title_after(page, script)
    frame = int(re.search(r"frame (\d+) of", title).group(1)) - 1  # type: ignore[union-attr]
    assert 24 <= frame <= 36, title  # the arm is 30 fps
