"""Sampling flags: exact grid times, clean refusals of overflowing values, GIF timing (issue 10)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from animcli.timegrid import TimeGrid

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
ARM = str(EXAMPLES / "arm.yaml")


def animcli(*args: str):
    cmd = [sys.executable, "-c", "from animcli.cli import main; main()", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("fps", [10, 30, 24, 29.97, 7, 1000])
def test_fps_grid_is_start_plus_k_over_fps(fps):
    grid = TimeGrid(0.0, 3.0, fps=fps).all()
    k = np.arange(len(grid))
    expected = 0.0 + k / fps
    expected[-1] = 3.0
    assert np.array_equal(grid, expected)
    assert 0.3 in TimeGrid(0.0, 1.0, fps=10).all().tolist()  # was 0.30000000000000004


def test_interpolate_prints_tenths_at_10_fps():
    r = animcli("interpolate", ARM, "--fps", "10", "--end", "1", "--channels", "x")
    times = [line.split(",")[0] for line in r.stdout.splitlines()[1:]]
    assert times == ["0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0"]


def test_step_grid_keeps_start_plus_k_step():
    grid = TimeGrid(0.0, 1.0, step=0.1).all()
    assert grid[3] == 0.1 * 3  # 0.30000000000000004, as documented for --step


@pytest.mark.parametrize(
    ("args", "code", "words"),
    [
        (("interpolate", ARM, "--samples", "99999999999999999999"), 2, "--samples must be"),
        (("interpolate", ARM, "--samples", "0"), 2, "--samples must be"),
        (("interpolate", ARM, "--start", "-1e308", "--end", "1e308"), 1, "6.00e+309 samples"),
        (("interpolate", ARM, "--step", "1e-300"), 1, "samples from 0 s to"),
        (("interpolate", ARM, "--end", "inf"), 2, "--end must be a finite"),
        (("render", ARM, "-o", "x.gif", "--end", "inf"), 2, "--end must be a finite"),
        (("interpolate", ARM, "--fps", "inf"), 2, "--fps must be a positive"),
        (("render", ARM, "-o", "x.gif", "--fps", "-1"), 2, "--fps must be a positive"),
        (("render", ARM, "-o", "x.gif", "--fps", "0.001"), 2, "655.35 s"),
        (("render", ARM, "-o", "x.gif", "--start", "-1e308", "--end", "1e308"), 1, "frames from"),
    ],
)
def test_overflowing_values_are_clean_errors(args, code, words, tmp_path):
    r = subprocess.run([sys.executable, "-c", "from animcli.cli import main; main()", *args],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)  # fmt: skip
    assert r.returncode == code, r.stderr
    assert words in r.stderr and "internal error" not in r.stderr and r.stderr.count("\n") == 1
    assert not list(tmp_path.iterdir())


def test_samples_over_the_whole_float_range_stay_finite():
    r = animcli("interpolate", ARM, "--samples", "3", "--start", "-1e308", "--end", "1e308", "--channels", "x")
    assert r.returncode == 0, r.stderr
    rows = [line.split(",") for line in r.stdout.splitlines()[1:]]
    assert [float(t) for t, _ in rows] == [-1e308, 0.0, 1e308]
    assert all(np.isfinite(float(v)) for _, v in rows)


def gif_durations(path: Path) -> list[int]:
    out = []
    with Image.open(path) as im:
        for f in range(im.n_frames):
            im.seek(f)
            out.append(im.info["duration"])
    return out


@pytest.mark.parametrize("fps", [30, 24, 29.97, 12.5, 7])
def test_gif_plays_at_its_frame_rate(fps, tmp_path):
    out = tmp_path / "a.gif"
    r = animcli("render", ARM, "-o", str(out), "--fps", str(fps), "--size", "40x40", "--end", "3")
    assert r.returncode == 0, r.stderr
    d = gif_durations(out)
    assert all(x % 10 == 0 for x in d)
    ends = np.cumsum(d)
    exact = np.arange(1, len(d) + 1) * 1000.0 / fps
    assert np.abs(ends - exact).max() <= 5  # the running total stays within half a unit
    if fps == 30:
        assert d[:6] == [30, 40, 30, 30, 40, 30]


def test_gif_above_50_fps_drops_frames_with_one_warning(tmp_path):
    out = tmp_path / "a.gif"
    r = animcli("render", ARM, "-o", str(out), "--fps", "200", "--size", "40x40", "--end", "2")
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("warning") == 1 and "50 fps" in r.stderr
    d = gif_durations(out)
    assert len(d) == 101 and set(d) == {20}


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_precision_never_merges_distinct_times(fmt):
    r = animcli("interpolate", ARM, "--times", "100,100.01,100.02", "--precision", "3", "--channels", "x",
                "--format", fmt)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "100.01" in r.stdout and "100.02" in r.stdout
    # where the precision already tells the times apart, it applies to t too
    r = animcli("interpolate", ARM, "--times", "0.123456,1.5", "--precision", "3", "--channels", "x")
    assert r.stdout.splitlines()[1].startswith("0.123,")
