"""Work over a limit is refused before it is allocated, with the true figure; what can stream
streams (issue 25): JSON tables in bounded memory, GIF frames within a stated budget, a reference
grid of a reduce within the sample limit, a glTF accessor within what its buffer holds."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from animcli.formats import json_table

ONE = """animcli: 1
channels:
  x: {interp: natural, keys: [[0, 0], [1, 1], [2, 0]]}
"""

PEAK = """import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=False, stdout=subprocess.DEVNULL)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
"""


def _peak_kb(*args: str) -> int:
    """The peak memory (KB) of ``animcli ARGS`` run alone in a fresh process."""
    done = subprocess.run([sys.executable, "-c", PEAK, sys.executable, "-m", "animcli", *args], capture_output=True,
                          text=True, timeout=300, check=True)  # fmt: skip
    return int(done.stdout.split()[-1])


def test_a_json_table_of_ten_million_samples_streams(tmp_path: Path) -> None:
    clip = tmp_path / "one.yaml"
    clip.write_text(ONE)
    small = _peak_kb("interpolate", str(clip), "--samples", "10", "--format", "json")
    big = _peak_kb(
        "interpolate", str(clip), "--samples", "10000000", "--format", "json", "-o", str(tmp_path / "b.json")
    )
    assert big - small < 100_000, (small, big)  # built whole: 2.2 GB
    with open(tmp_path / "b.json", "rb") as fh:
        head = fh.read(12)
    assert head == b'{"t":[0.0,2.'


@pytest.mark.parametrize("precision", [None, 4])
def test_a_spooled_table_reads_back_as_the_table(precision: int | None, monkeypatch: pytest.MonkeyPatch) -> None:
    import io

    rng = np.random.default_rng(25)
    table = rng.normal(size=(5000, 3)) * 10.0 ** rng.integers(-30, 30, size=(5000, 3))
    table[:, 0] = np.sort(np.abs(table[:, 0]))
    table[7, 1], table[8, 2], table[9, 1] = np.nan, np.inf, -0.0
    monkeypatch.setattr(json_table, "SPOOL_MEMORY", 10_000)  # past this much text, a temporary file
    out = io.StringIO()
    json_table.write(out, ["t", "a", "b"], [table[k : k + 700] for k in range(0, 5000, 700)], precision)
    data = json.loads(out.getvalue())
    assert list(data) == ["t", "a", "b"] and all(len(v) == 5000 for v in data.values())
    got = np.array([[np.nan if v is None else v for v in data[c]] for c in ("t", "a", "b")]).T
    expect = table.copy()
    expect[8, 2] = np.nan
    if precision is None:
        assert np.array_equal(got, expect, equal_nan=True)
    else:
        assert np.allclose(got[:, 1:], expect[:, 1:], rtol=1e-3, equal_nan=True)
        assert len(np.unique(got[:, 0])) == len(np.unique(table[:, 0]))  # the times stay apart


def _animcli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "animcli", *args], capture_output=True, text=True, timeout=300)


def test_a_reduce_at_thirty_million_fps_is_refused_with_its_figure(tmp_path: Path) -> None:
    clip = tmp_path / "fast.yaml"
    clip.write_text(ONE.replace("animcli: 1", "animcli: 1\nfps: 3e7"))
    done = _animcli("reduce", str(clip), "-o", str(tmp_path / "r.yaml"))
    assert done.returncode == 1
    assert "60,000,000 frames, more than the 2,000,000" in done.stderr and done.stderr.count("\n") == 1
    assert not (tmp_path / "r.yaml").exists()


def test_a_huge_gif_is_refused_before_its_frames_are_drawn(tmp_path: Path) -> None:
    clip = tmp_path / "big.yaml"
    clip.write_text(ONE + "render: {size: [8000, 8000]}\nskeleton:\n  a: {translate: [x, 0], draw: [[0, 0], [1, 0]]}\n")
    done = _animcli("render", str(clip), "-o", str(tmp_path / "big.gif"))
    assert done.returncode == 1, done.stderr
    assert "61 frames at 8000x8000 holds 3,904,000,000 pixels" in done.stderr and done.stderr.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.yaml"]


def test_a_large_frame_is_drawn_with_less_supersampling(tmp_path: Path) -> None:
    clip = tmp_path / "big.yaml"
    clip.write_text(ONE + "skeleton:\n  a: {translate: [x, 0], draw: [[0, 0], [1, 0]]}\n")
    peak = _peak_kb("render", str(clip), "-o", "-", "--format", "png", "--size", "6000x6000")
    assert peak < 900_000  # at 3x: 18000x18000 RGB, 970 MB for the canvas alone
