"""`render -o DIR/` never deletes a user's files (issue 10: data loss)."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
ARGS = ("--fps", "4", "--end", "0.5", "--size", "40x40")


def render(out: str, *extra: str, clip: str | None = None, cwd: Path | None = None):
    cmd = [sys.executable, "-c", "from animcli.cli import main; main()", "render", clip or str(EXAMPLES / "arm.yaml"),
           "-o", out, *ARGS, *extra]  # fmt: skip
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=cwd)


def snapshot(folder: Path) -> dict[str, bytes | None]:
    out: dict[str, bytes | None] = {}
    for root, dirs, files in os.walk(folder):
        for d in dirs:
            out[os.path.relpath(os.path.join(root, d), folder) + "/"] = None
        for f in files:
            p = os.path.join(root, f)
            out[os.path.relpath(p, folder)] = Path(p).read_bytes()
    return out


@pytest.mark.parametrize("slash", ["/", ""])
def test_a_folder_of_other_files_is_refused_and_left_whole(tmp_path, slash):
    folder = tmp_path / "work"
    folder.mkdir()
    (folder / "notes.txt").write_text("my notes")
    (folder / "sub").mkdir()
    (folder / "sub" / "keep.yaml").write_text("x: 1")
    (folder / "frame_00000.png").write_bytes(b"old")
    before = snapshot(folder)
    mode = stat.S_IMODE(os.stat(folder).st_mode)
    r = render(f"{folder}{slash}")
    assert r.returncode == 1, r.stderr
    assert "holds 'notes.txt'" in r.stderr  # the first foreign entry, by name
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert snapshot(folder) == before
    assert stat.S_IMODE(os.stat(folder).st_mode) == mode


def test_the_input_folder_is_refused_even_as_dot(tmp_path):
    clip = tmp_path / "arm.yaml"
    clip.write_bytes((EXAMPLES / "arm.yaml").read_bytes())
    before = snapshot(tmp_path)
    mode = stat.S_IMODE(os.stat(tmp_path).st_mode)
    for out in ("./", "."):
        r = render(out, clip="arm.yaml", cwd=tmp_path)
        assert r.returncode == 1, r.stderr
        assert "input" in r.stderr or "arm.yaml" in r.stderr
    assert snapshot(tmp_path) == before
    assert stat.S_IMODE(os.stat(tmp_path).st_mode) == mode
    # the folder is still usable afterwards
    r = subprocess.run([sys.executable, "-c", "from animcli.cli import main; main()", "check", "arm.yaml"],
                       capture_output=True, text=True, cwd=tmp_path)  # fmt: skip
    assert r.returncode == 0, r.stderr


def test_an_empty_or_frames_only_folder_is_used_and_keeps_its_mode(tmp_path):
    folder = tmp_path / "frames"
    folder.mkdir()
    os.chmod(folder, 0o755)
    r = render(f"{folder}/")
    assert r.returncode == 0, r.stderr
    assert sorted(os.listdir(folder)) == [f"frame_{k:05d}.png" for k in range(3)]
    # more old frames than new ones: the stale ones go, nothing else changes
    for k in range(3, 8):
        (folder / f"frame_{k:05d}.png").write_bytes(b"stale")
    r = render(str(folder), "--fps", "2")
    assert r.returncode == 0, r.stderr
    assert sorted(os.listdir(folder)) == [f"frame_{k:05d}.png" for k in range(2)]
    assert stat.S_IMODE(os.stat(folder).st_mode) == 0o755
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".animcli")]


def test_a_new_folder_gets_the_usual_mode(tmp_path):
    folder = tmp_path / "new"
    r = render(f"{folder}/")
    assert r.returncode == 0, r.stderr
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(os.stat(folder).st_mode) == 0o777 & ~mask
