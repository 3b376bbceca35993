"""Output files appear whole or not at all, whatever goes wrong."""

from __future__ import annotations

import errno
import os
import subprocess
import sys
from pathlib import Path

import pytest

from animcli.cli.main import main

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "arm.yaml"


def run(*args: str) -> int:
    try:
        main(list(args))
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


def leftovers(folder: Path) -> list[str]:
    return [n for n in os.listdir(folder) if n.startswith(".animcli-")]


@pytest.fixture
def precious(tmp_path):
    out = tmp_path / "out.csv"
    out.write_text("precious")
    return out


def failing_write(exc: BaseException):
    calls = {"n": 0}
    real = __import__("animcli.number_text", fromlist=["formatted_blocks"]).formatted_blocks

    def blocks(*args, **kwargs):
        for text in real(*args, **kwargs):
            calls["n"] += 1
            if calls["n"] == 2:
                raise exc
            yield text

    return blocks


@pytest.mark.parametrize(
    "exc, words",
    [
        (OSError(errno.ENOSPC, "No space left on device"), "No space left on device"),
        (PermissionError(errno.EACCES, "Permission denied"), "Permission denied"),
        (KeyboardInterrupt(), "interrupted"),
    ],
)
def test_failure_mid_write_keeps_the_old_file(monkeypatch, capsys, precious, exc, words):
    monkeypatch.setattr("animcli.formats.delimited.formatted_blocks", failing_write(exc))
    code = run("interpolate", str(EXAMPLE), "--fps", "3000", "-o", str(precious))
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1
    assert len(err) == 1 and err[0].startswith("animcli: error:") and words in err[0]
    assert precious.read_text() == "precious"
    assert leftovers(precious.parent) == []


def test_failure_at_rename_keeps_the_old_file(monkeypatch, capsys, precious):
    def refuse(src, dst):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr("animcli.output.atomic.os.replace", refuse)
    assert run("interpolate", str(EXAMPLE), "-o", str(precious)) == 1
    assert "Permission denied" in capsys.readouterr().err
    assert precious.read_text() == "precious" and leftovers(precious.parent) == []


def test_render_and_plot_failures_leave_nothing(monkeypatch, tmp_path, capsys):
    gif = tmp_path / "a.gif"
    gif.write_bytes(b"old gif")

    def boom(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr("PIL.Image.Image.save", boom)
    assert run("render", str(EXAMPLE), "-o", str(gif), "--end", "0.2") == 1
    assert gif.read_bytes() == b"old gif" and leftovers(tmp_path) == []
    frames = tmp_path / "frames"
    assert run("render", str(EXAMPLE), "-o", f"{frames}/", "--end", "0.2") == 1
    assert not frames.exists() and leftovers(tmp_path) == []
    capsys.readouterr()


def test_unwritable_places_are_clean_errors(tmp_path):
    cmd = [sys.executable, "-c", "from animcli.cli import main; main()", "interpolate", str(EXAMPLE), "-o"]
    for target in ("/proc/animcli-test.csv", str(tmp_path / "missing" / "x.csv"), str(tmp_path)):
        p = subprocess.run([*cmd, target], capture_output=True, text=True, timeout=60)
        assert p.returncode == 1, (target, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
