"""The docs are the user's contract, so they are run (issue 18): every clip written in them loads,
the snippets of docs/format.md combine into one clip that loads, and every command shown after a
``$`` prompt runs and succeeds, in a folder that holds the repository's examples and test data."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from animcli.loader import loads

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"```(yaml|json|console)\n(.*?)```", re.S)
NOT_RUN = ("make ", ". .venv/bin/activate")  # set-up, not examples of animcli


def _blocks(kind: str) -> list[tuple[str, str]]:
    return [(f"{p.name}#{k}", body) for p in DOCS for k, (lang, body) in enumerate(FENCE.findall(p.read_text()))
            if lang == kind]  # fmt: skip


def _merge(into: dict, doc: dict) -> None:
    for key, value in doc.items():
        if isinstance(value, dict) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        else:
            into[key] = value


@pytest.mark.parametrize("where, body", _blocks("yaml") + _blocks("json"), ids=lambda x: x if "#" in str(x) else "")
def test_every_clip_in_the_docs_loads(where: str, body: str) -> None:
    doc = yaml.safe_load(body)
    if isinstance(doc, dict) and "channels" in doc:
        loads(body, where)


def test_the_format_snippets_combine_into_one_clip_that_loads() -> None:
    merged: dict = {}
    for lang, body in FENCE.findall((ROOT / "docs" / "format.md").read_text()):
        if lang == "yaml":
            _merge(merged, yaml.safe_load(body))
    clip = loads(json.dumps(merged), "format.md")
    assert clip.skeleton is not None and len(clip.channels) > 10 and clip.render


def _commands() -> list[str]:
    out: list[str] = []
    for _, body in _blocks("console"):
        for line in body.splitlines():
            if line.startswith("$ ") and not line[2:].startswith(NOT_RUN) and line[2:] not in out:
                out.append(line[2:])
    return out


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with the examples and test data, and the files the docs call take.bvh and walk.glb."""
    folder = tmp_path_factory.mktemp("docs")
    for name in ("examples", "tests"):
        os.symlink(ROOT / name, folder / name)
    shutil.copy(ROOT / "tests/data/corpus/bvh/bvhpython_test_mocapbank.bvh", folder / "take.bvh")
    subprocess.run([sys.executable, "-c", "from animcli.cli import main; main()", "export", "take.bvh", "-o",
                    "walk.glb", "-q"], cwd=folder, check=True)  # fmt: skip
    return folder


@pytest.mark.parametrize("command", _commands())
def test_every_command_in_the_docs_runs(command: str, sandbox: Path) -> None:
    if ".mp4" in command or ".webm" in command:
        pytest.importorskip("imageio_ffmpeg", reason="the video extra is not installed")
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    done = subprocess.run(command, shell=True, cwd=sandbox, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"{command}\n{done.stderr}"
    assert "animcli: error" not in done.stderr and "Traceback" not in done.stderr, done.stderr


def _shown() -> list[tuple[str, str, list[str]]]:
    """Each documented command with the output shown under it (``...`` stands for lines left out)."""
    out: list[tuple[str, str, list[str]]] = []
    for where, body in _blocks("console"):
        command: str | None = None
        lines: list[str] = []
        for line in [*body.splitlines(), "$ "]:
            if line.startswith("$ ") or not line.strip():
                if command is not None and lines:
                    out.append((where, command, lines))
                command, lines = (line[2:] if line.startswith("$ ") else None), []
            elif command is not None and not command.startswith(NOT_RUN):
                lines.append(line.rstrip())
    return out


def _in_order(wanted: list[str], got: list[str]) -> bool:
    it = iter(got)
    return all(any(line == g for g in it) for line in wanted)


@pytest.mark.parametrize(("where", "command", "shown"), _shown(), ids=lambda x: x if isinstance(x, str) else "")
def test_the_output_shown_in_the_docs_is_what_the_command_prints(where: str, command: str, shown: list[str],
                                                                 sandbox: Path) -> None:  # fmt: skip
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}", COLUMNS="100")
    done = subprocess.run(command, shell=True, cwd=sandbox, env=env, capture_output=True, text=True, timeout=300)
    stdout, stderr = done.stdout.splitlines(), done.stderr.splitlines()
    lines = [ln for ln in shown if ln.strip() != "..."]
    on_stdout = [ln for ln in lines if ln in stdout]
    on_stderr = [ln for ln in lines if ln not in stdout]
    assert _in_order(on_stdout, stdout), (command, on_stdout, stdout[:20])
    assert _in_order(on_stderr, stderr), (command, on_stderr, stderr[:20])


STRICT_EXCEPTIONS = ("arm.yaml", "robot.yaml")  # the README names them: they show the overshoot warning


def test_the_examples_pass_check_strict_but_those_the_readme_names() -> None:
    readme = (ROOT / "README.md").read_text()
    for name in STRICT_EXCEPTIONS:
        assert f"`{name}`" in readme.split("passes `--strict` except", 1)[1][:200]
    for example in sorted((ROOT / "examples").glob("*.yaml")):
        done = subprocess.run([sys.executable, "-m", "animcli", "check", "--strict", "-q", str(example)],
                              capture_output=True, text=True, timeout=120)  # fmt: skip
        assert (done.returncode == 0) == (example.name not in STRICT_EXCEPTIONS), (example.name, done.stderr)


@pytest.mark.parametrize("field", ["shortest:", "{line:", "faces:", "camera:", "projection:", "extrapolate:", "fill:"])
def test_every_field_has_an_example_in_the_format_docs(field: str) -> None:
    blocks = [body for lang, body in FENCE.findall((ROOT / "docs" / "format.md").read_text()) if lang == "yaml"]
    assert any(field in body for body in blocks), field
