"""Outputs that are not plain new files (issue 25): a full disk, a failing encoder, FIFOs, device
nodes, symlinks, read-only and private files, signals. Nothing good is replaced by something bad,
no node is replaced by a file, and no temporary file is left behind."""

from __future__ import annotations

import contextlib
import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ARM = ROOT / "examples" / "arm.yaml"
ANIMCLI = [sys.executable, "-m", "animcli"]
needs_video = pytest.mark.skipif(not __import__("animcli.formats.video", fromlist=["x"]).available(),
                                 reason="imageio-ffmpeg (animcli[video]) is not installed")  # fmt: skip


def _run(*args: str, env: dict[str, str] | None = None, **kw: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*ANIMCLI, *args], capture_output=True, text=True, timeout=120,
                          env={**os.environ, **(env or {})}, **kw)  # type: ignore[call-overload]  # fmt: skip


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob(".animcli-*"))


def _one_error_line(stderr: str) -> str:
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("animcli: error: "), stderr
    assert "Traceback" not in stderr
    return lines[0]


# -- video: the encoder's exit status and every write are checked before the rename -------------


FAKE_FFMPEG = """#!/bin/sh
# reads the frames, writes a broken file where the real one would go, then fails as a full disk does
for last; do :; done
cat > /dev/null
printf 'broken' > "$last"
echo "[out#0/mp4 @ 0x1] Error writing trailer: No space left on device" >&2
exit 1
"""


@needs_video
@pytest.mark.parametrize("suffix", [".mp4", ".webm"])
def test_a_failing_encoder_keeps_the_old_video_and_says_why(suffix: str, tmp_path: Path) -> None:
    fake = tmp_path / "ffmpeg"
    fake.write_text(FAKE_FFMPEG)
    fake.chmod(0o755)
    out = tmp_path / f"out{suffix}"
    out.write_bytes(b"a good video")
    result = _run("render", str(ARM), "-o", str(out), "--end", "0.2", env={"IMAGEIO_FFMPEG_EXE": str(fake)})
    assert result.returncode == 1
    line = _one_error_line(result.stderr)
    assert str(out) in line and "No space left on device" in line
    assert out.read_bytes() == b"a good video"
    assert _leftovers(tmp_path) == []


@contextlib.contextmanager
def _tiny_disk(folder: Path, size: str = "300k"):
    """A tmpfs of ``size`` at ``folder`` (root only; skipped where mounting is not allowed)."""
    folder.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


@needs_video
def test_a_video_on_a_full_disk_fails_and_keeps_the_old_file(tmp_path: Path) -> None:
    with _tiny_disk(tmp_path / "disk") as disk:
        out = disk / "out.mp4"
        first = _run("render", str(ARM), "-o", str(out), "--size", "64x64", "--end", "0.3")
        assert first.returncode == 0, first.stderr
        good = out.read_bytes()
        result = _run("render", str(ARM), "-o", str(out), "--size", "960x960")
        assert result.returncode == 1, result.stderr
        assert "No space left on device" in _one_error_line(result.stderr)
        assert out.read_bytes() == good
        assert _leftovers(disk) == []


def test_a_table_on_a_full_disk_fails_and_keeps_the_old_file(tmp_path: Path) -> None:
    with _tiny_disk(tmp_path / "disk") as disk:
        out = disk / "out.csv"
        out.write_text("t\n0\n")
        result = _run("interpolate", str(ARM), "--samples", "200000", "-o", str(out))
        assert result.returncode == 1
        assert "No space left on device" in _one_error_line(result.stderr)
        assert out.read_text() == "t\n0\n"
        assert _leftovers(disk) == []


# -- FIFOs, device nodes and symlinks: written into or followed, never renamed over ---------------


def _drain(path: Path, into: list[bytes]) -> threading.Thread:
    def read() -> None:
        with open(path, "rb") as fh:
            into.append(fh.read())

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    return reader


@pytest.mark.parametrize("command", [["interpolate", str(ARM)], ["render", str(ARM), "--end", "0.2"],
                                     ["plot", str(ARM), "--format", "png"], ["import", str(ARM)]])  # fmt: skip
def test_a_fifo_is_written_into_and_stays_a_fifo(command: list[str], tmp_path: Path) -> None:
    fifo = tmp_path / ("out.gif" if command[0] == "render" else "fifo")
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = _drain(fifo, got)
    result = _run(*command, "-o", str(fifo))
    reader.join(30)
    assert result.returncode == 0, result.stderr
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert got and len(got[0]) > 10
    assert _leftovers(tmp_path) == []


def test_a_device_node_is_written_into_and_stays_a_device(tmp_path: Path) -> None:
    node = tmp_path / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # what /dev/null is
    except (PermissionError, OSError) as exc:
        pytest.skip(f"cannot make a device node here: {exc}")
    for command in (["interpolate", str(ARM)], ["render", str(ARM), "--end", "0.2"]):
        suffix = ["-o", str(node)] if command[0] == "interpolate" else ["-o", str(tmp_path / "x.gif")]
        if command[0] == "render":
            os.symlink(node, tmp_path / "x.gif")
        result = _run(*command, *suffix)
        assert result.returncode == 0, result.stderr
    assert stat.S_ISCHR(os.lstat(node).st_mode)
    assert _leftovers(tmp_path) == []


def test_a_link_to_standard_output_writes_to_it(tmp_path: Path) -> None:
    link = tmp_path / "out.csv"
    os.symlink("/proc/self/fd/1", link)
    result = _run("interpolate", str(ARM), "--samples", "3", "-o", str(link))
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("t,")
    assert os.path.islink(link) and os.readlink(link) == "/proc/self/fd/1"


def test_a_symlink_to_a_file_is_followed_and_stays_a_link(tmp_path: Path) -> None:
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "data.csv"
    target.write_text("old\n")
    link = tmp_path / "out.csv"
    os.symlink(target, link)
    result = _run("interpolate", str(ARM), "--samples", "3", "-o", str(link))
    assert result.returncode == 0, result.stderr
    assert os.path.islink(link) and os.readlink(link) == str(target)
    assert target.read_text().startswith("t,")
    assert _leftovers(tmp_path) == []


def test_a_folder_socket_target_is_refused(tmp_path: Path) -> None:
    import socket

    path = tmp_path / "sock"
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(path))
        result = _run("interpolate", str(ARM), "-o", str(path))
    assert result.returncode == 1
    assert "socket" in _one_error_line(result.stderr)
    assert stat.S_ISSOCK(os.lstat(path).st_mode)


# -- permissions ---------------------------------------------------------------------------------


def test_an_overwritten_file_keeps_its_permission_bits(tmp_path: Path) -> None:
    out = tmp_path / "private.csv"
    out.write_text("old\n")
    out.chmod(0o600)
    assert _run("interpolate", str(ARM), "--samples", "3", "-o", str(out)).returncode == 0
    assert out.read_text().startswith("t,") and stat.S_IMODE(out.stat().st_mode) == 0o600


def test_a_read_only_target_is_refused_unless_forced(tmp_path: Path) -> None:
    out = tmp_path / "frozen.csv"
    out.write_text("old\n")
    out.chmod(0o444)
    result = _run("interpolate", str(ARM), "--samples", "3", "-o", str(out))
    assert result.returncode == 1
    assert "read-only" in _one_error_line(result.stderr) and "--force" in result.stderr
    assert out.read_text() == "old\n"
    forced = _run("interpolate", str(ARM), "--samples", "3", "-o", str(out), "--force")
    assert forced.returncode == 0, forced.stderr
    assert out.read_text().startswith("t,") and stat.S_IMODE(out.stat().st_mode) == 0o444


# -- signals: SIGTERM and SIGHUP clean up as Ctrl-C does -----------------------------------------


def _wait_for(predicate, seconds: float = 60.0) -> bool:  # type: ignore[no-untyped-def]
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return False


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_a_signal_mid_table_leaves_no_temporary_file(sig: signal.Signals, tmp_path: Path) -> None:
    out = tmp_path / "big.csv"
    out.write_text("old\n")
    proc = subprocess.Popen([*ANIMCLI, "interpolate", str(ARM), "--samples", "20000000", "-o", str(out)],
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert _wait_for(lambda: any(p.stat().st_size > 0 for p in tmp_path.glob(".animcli-*")))
        proc.send_signal(sig)
        _, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 1
    assert "interrupted" in _one_error_line(stderr)
    assert out.read_text() == "old\n"
    assert _leftovers(tmp_path) == []


def test_a_signal_mid_frames_leaves_no_temporary_folder(tmp_path: Path) -> None:
    out = tmp_path / "frames"
    proc = subprocess.Popen([*ANIMCLI, "render", str(ARM), "-o", f"{out}/", "--fps", "60", "--size", "400x400"],
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert _wait_for(lambda: any(p.is_dir() and any(p.iterdir()) for p in tmp_path.glob(".animcli-*")))
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 1 and "interrupted" in _one_error_line(stderr)
    assert _leftovers(tmp_path) == []


def test_a_stale_temporary_folder_of_frames_is_cleared_not_called_foreign(tmp_path: Path) -> None:
    out = tmp_path / "frames"
    stale = out / ".animcli-killed"
    stale.mkdir(parents=True)
    (stale / "frame_00000.png").write_bytes(b"half")
    result = _run("render", str(ARM), "-o", f"{out}/", "--end", "0.1")
    assert result.returncode == 0, result.stderr
    assert not stale.exists() and (out / "frame_00000.png").exists()
    other = out / ".animcli-other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    assert _run("render", str(ARM), "-o", f"{out}/", "--end", "0.1").returncode == 1  # not ours: refused


@needs_video
def test_ctrl_c_during_a_video_prints_one_line_and_nothing_of_ffmpeg(tmp_path: Path) -> None:
    """A terminal's Ctrl-C signals the whole foreground process group: ffmpeg used to get it too and
    print two lines after animcli's own."""
    out = tmp_path / "long.mp4"
    proc = subprocess.Popen([*ANIMCLI, "render", str(ARM), "-o", str(out), "--fps", "50", "--size", "640x640"],
                            stderr=subprocess.PIPE, text=True, start_new_session=True)  # fmt: skip
    try:
        assert _wait_for(lambda: any(p.stat().st_size > 0 for p in tmp_path.glob(".animcli-*.mp4")))
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: to the group
        _, stderr = proc.communicate(timeout=60)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 1
    assert stderr.strip() == "animcli: error: interrupted; nothing was written", stderr
    assert _leftovers(tmp_path) == [] and not out.exists()


def test_dev_stdout_onto_a_file_the_shell_appends_to_keeps_what_was_there(tmp_path: Path) -> None:
    log = tmp_path / "log.csv"
    log.write_text("old\n")
    with open(log, "a") as fh:  # animcli ... -o /dev/stdout >> log.csv
        done = subprocess.run([*ANIMCLI, "interpolate", str(ARM), "--samples", "2", "-o", "/dev/stdout", "-q"],
                              stdout=fh, stderr=subprocess.PIPE, text=True, timeout=60)  # fmt: skip
    assert done.returncode == 0, done.stderr
    lines = log.read_text().splitlines()
    assert lines[0] == "old" and lines[1].startswith("t,") and len(lines) == 4
