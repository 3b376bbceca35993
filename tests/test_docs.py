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
