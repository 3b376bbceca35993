"""Unlucky and hostile command lines (issue 25): closed and full standard streams, impossible
numbers, outputs that collide; every one ends in one located line and the right exit code,
never a traceback or an "internal error"."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ARM, ROBOT = ROOT / "examples" / "arm.yaml", ROOT / "examples" / "robot.yaml"
COMMANDS = {
    "interpolate": ["interpolate", str(ARM)],
    "check": ["check", str(ARM)],
    "check-json": ["check", "--format", "json", str(ROBOT)],
    "list": ["list", "modes"],
    "help": ["--help"],
    "version": ["--version"],
    "command-help": ["render", "--help"],
    "import": ["import", str(ARM)],
    "reduce": ["reduce", str(ARM)],
    "convert": ["convert", "euler:ZYX", "quat", "90", "0", "0"],
    "render": ["render", str(ARM), "-o", "-", "--format", "png", "--end", "0.1"],
}


def _run(args: list[str], **kw: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "animcli", *args], text=True, timeout=120, **kw)  # type: ignore[call-overload, no-any-return]


def _one_error(stderr: str, *words: str) -> None:
    lines = [ln for ln in stderr.splitlines() if ln.strip() and "warning" not in ln]
    assert len(lines) == 1 and lines[0].startswith("animcli: error: "), stderr
    assert "Traceback" not in stderr and "internal error" not in stderr
    for w in words:
        assert w in lines[0], stderr


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_closed_standard_output_fails_with_one_line(name: str) -> None:
    done = _run(COMMANDS[name], stderr=subprocess.PIPE, preexec_fn=lambda: os.close(1))
    assert done.returncode == 1
    _one_error(done.stderr, "standard output is closed")


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_full_standard_output_fails_with_one_line(name: str) -> None:
    with open("/dev/full", "w") as full:
        done = _run(COMMANDS[name], stdout=full, stderr=subprocess.PIPE)
    assert done.returncode == 1
    _one_error(done.stderr, "No space left on device")


@pytest.mark.parametrize("name", ["list", "help", "version", "command-help", "interpolate", "check-json"])
def test_a_reader_that_stops_early_ends_quietly(name: str) -> None:
    proc = subprocess.Popen([sys.executable, "-m", "animcli", *COMMANDS[name]], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    assert proc.stdout is not None
    proc.stdout.close()
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 0 and stderr.strip() == "", stderr


def test_a_closed_standard_input_is_said(tmp_path: Path) -> None:
    done = _run(["interpolate", "-"], capture_output=True, preexec_fn=lambda: os.close(0))
    assert done.returncode == 1
    _one_error(done.stderr, "standard input is closed")


def test_a_closed_standard_output_never_becomes_the_output_file(tmp_path: Path) -> None:
    out = tmp_path / "a.csv"
    done = _run(["interpolate", str(ARM), "--samples", "3", "-o", str(out)], stderr=subprocess.PIPE,
                preexec_fn=lambda: os.close(1))  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert out.read_text().startswith("t,") and out.read_text().count("\n") == 4


# -- impossible numbers ----------------------------------------------------------------------------

BVH = """HIERARCHY
ROOT a
{
OFFSET 0 0 0
CHANNELS 3 Xposition Yposition Zposition
End Site
{
OFFSET 0 1 0
}
}
MOTION
Frames: FRAMES
Frame Time: TIME
0 0 0
1 1 1
"""


HEADERS = [
    ("2", "1e-320", ["Frame Time", ":13:"]),
    ("2", "inf", ["t.bvh:13:"]),
    ("1000000000", "0.03", ["Frames says 1000000000", "2 frame lines"]),
]


@pytest.mark.parametrize(("frames", "time", "words"), HEADERS)
def test_impossible_bvh_headers_are_located(frames: str, time: str, words: list[str], tmp_path: Path) -> None:
    path = tmp_path / "t.bvh"
    path.write_text(BVH.replace("FRAMES", frames).replace("TIME", time))
    done = _run(["check", str(path)], capture_output=True)
    assert done.returncode == 1
    _one_error(done.stderr, *words)


def test_keys_at_the_largest_double_are_refused_by_reduce(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("animcli: 1\nchannels:\n  x: {keys: [[0, -1.7e308], [1, 1.7e308], [2, -1.7e308]]}\n")
    done = _run(["reduce", str(path)], capture_output=True)
    assert done.returncode == 1
    _one_error(done.stderr, "channels.x", "not finite")


@pytest.mark.parametrize("suffix", [".json", ".yaml"])
def test_an_integer_of_5000_digits_is_one_short_located_error(suffix: str, tmp_path: Path) -> None:
    path = tmp_path / f"digits{suffix}"
    digits = "9" * 5000
    if suffix == ".json":
        path.write_text('{"animcli": 1, "channels": {"x": {"keys": [[0, ' + digits + "]]}}}")
    else:
        path.write_text(f"animcli: 1\nchannels:\n  x: {{keys: [[0, {digits}]]}}\n")
    done = _run(["check", str(path)], capture_output=True)
    assert done.returncode == 1
    _one_error(done.stderr, "channels.x.keys[0][1]", "5,000 characters")
    assert len(done.stderr) < 300


def test_json_nested_too_deep_says_so(tmp_path: Path) -> None:
    path = tmp_path / "deep.json"
    path.write_text('{"animcli": 1, "x": ' + "[" * 2000 + "]" * 2000 + "}")
    done = _run(["check", str(path)], capture_output=True)
    assert done.returncode == 1
    _one_error(done.stderr, "nested too deep")


@pytest.mark.parametrize("camera", ["nan,0", "inf,0", "0,-inf"])
def test_a_camera_that_is_not_finite_is_a_usage_error(camera: str, tmp_path: Path) -> None:
    done = _run(["render", str(ROBOT), "-o", str(tmp_path / "r.gif"), "--camera", camera], capture_output=True)
    assert done.returncode == 2
    _one_error(done.stderr, "--camera", "finite")


def test_export_of_a_clip_with_nothing_to_export_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "lone.yaml"
    path.write_text("animcli: 1\nchannels:\n  x: {keys: [[0, 0], [1, 1]]}\n")
    done = _run(["export", str(path), "-o", str(tmp_path / "e.glb")], capture_output=True)
    assert done.returncode == 1
    _one_error(done.stderr, "nothing to export")
    assert not (tmp_path / "e.glb").exists()


# -- outputs that collide ------------------------------------------------------------------------


def test_several_clips_onto_a_file_are_a_usage_error(tmp_path: Path) -> None:
    target = tmp_path / "existing.csv"
    target.write_text("mine\n")
    done = _run(["interpolate", str(ARM), str(ROBOT), "-o", str(target)], capture_output=True)
    assert done.returncode == 2
    _one_error(done.stderr, "is a file")
    assert target.read_text() == "mine\n"


def test_clips_of_the_same_stem_into_one_folder_are_refused_before_any_work(tmp_path: Path) -> None:
    (tmp_path / "d1").mkdir()
    (tmp_path / "d2").mkdir()
    for d in ("d1", "d2"):
        (tmp_path / d / "x.yaml").write_text(ARM.read_text())
    (tmp_path / "sway.yaml").write_text(ARM.read_text())
    (tmp_path / "sway.json").write_text(ARM.read_text())
    for clips in (["d1/x.yaml", "d2/x.yaml"], ["sway.yaml", "sway.json"]):
        done = _run(["interpolate", *clips, "-o", "out/"], capture_output=True, cwd=tmp_path)
        assert done.returncode == 2
        _one_error(done.stderr, clips[0], clips[1])
        assert not (tmp_path / "out").exists()


def test_a_folder_on_a_read_only_filesystem_is_one_line(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a read-only tmpfs needs root")
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(ro)], capture_output=True).returncode:
        pytest.skip("cannot mount a tmpfs here")
    try:
        for args in (["interpolate", str(ARM), str(ROBOT), "-o", f"{ro}/out/"], ["interpolate", str(ARM), "-o",
                                                                                  f"{ro}/a.csv"]):  # fmt: skip
            done = _run(args, capture_output=True)
            assert done.returncode == 1
            _one_error(done.stderr, "Read-only file system")
    finally:
        subprocess.run(["umount", "-l", str(ro)], capture_output=True)


def test_a_chain_of_ten_thousand_joints_exports_and_says_why_yaml_cannot_hold_it(tmp_path: Path) -> None:
    from benchmarks.hostile_checks import bvh_nested

    path = tmp_path / "deep.bvh"
    path.write_text(bvh_nested(10_000))
    done = _run(["export", str(path), "-o", str(tmp_path / "again.bvh"), "-q"], capture_output=True)
    assert done.returncode == 0, done.stderr[-500:]  # written depth first without recursion
    again = _run(["interpolate", str(tmp_path / "again.bvh"), "--samples", "2", "--channels", "j9999_rotation"],
                 capture_output=True)  # fmt: skip
    assert again.returncode == 0, again.stderr[-500:]
    imported = _run(["import", str(path)], capture_output=True)
    assert imported.returncode == 1
    _one_error(imported.stderr, "more than 480 deep", "BVH or glTF")


def test_export_never_writes_a_number_that_is_not_finite(tmp_path: Path) -> None:
    path = tmp_path / "inf.yaml"
    joint = "  a: {translate: [x, 0, 0], rotate: {euler: [0, 0, 0]}, draw: [[0, 0, 0], [1, 0, 0]]}\n"
    keys = "  x: {keys: [[0, -1.7e308], [1, 1.7e308], [2, -1.7e308]]}\n"
    path.write_text("animcli: 1\nchannels:\n" + keys + "skeleton:\n" + joint)
    for suffix in (".glb", ".gltf", ".bvh"):
        done = _run(["export", str(path), "-o", str(tmp_path / f"out{suffix}")], capture_output=True)
        assert done.returncode == 1
        _one_error(done.stderr, "not finite")
        assert not (tmp_path / f"out{suffix}").exists()
