"""Names written into YAML (issue 25): whatever text a clip's name, a joint's label or a source
file's name holds, ``import`` and ``reduce`` write a clip that loads back to the same names and
nothing else (a newline in a name injects no ``fps:`` line)."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from animcli import load, loads
from animcli.formats import read_clip_bytes
from animcli.formats.yaml_clip import dump

ROOT = Path(__file__).resolve().parent.parent
ARM = load(ROOT / "examples" / "arm.yaml")
GLTF = ROOT / "tests" / "data" / "corpus" / "gltf" / "BoxAnimated" / "BoxAnimated.gltf"

NASTY = ["walk\\", 'say "hi"', "a\nfps: 1000\nend: 99", "\x1b[31mred", "\uffff", "\ufeffbom", "yes", "null", "~",
         "- item", "#hash", "key: value", "\u2028\u2029\x85", "😀", "'", "", " padded ", "\t", "a\rb"]  # fmt: skip


def _again(clip):  # type: ignore[no-untyped-def]
    return loads(dump(clip), "again.yaml")


def test_nasty_names_and_labels_load_back_the_same() -> None:
    for text in NASTY:
        clip = copy.copy(ARM)
        clip.name = text
        assert clip.skeleton is not None
        clip.skeleton.joints[0].label = text or "x"
        back = _again(clip)
        assert back.name == text
        assert back.fps == ARM.fps and back.end == ARM.end  # nothing injected
        assert back.skeleton is not None and back.skeleton.joints[0].label == (text or "x")


@settings(max_examples=300, deadline=None)
@given(st.text(min_size=0, max_size=30))
def test_any_name_loads_back_the_same(text: str) -> None:
    clip = copy.copy(ARM)
    clip.name = text
    assert _again(clip).name == text


def test_a_gltf_animation_name_with_a_newline_injects_nothing() -> None:
    doc = json.loads(GLTF.read_text())
    folder = GLTF.parent
    import base64

    doc["buffers"][0]["uri"] = (
        "data:;base64," + base64.b64encode((folder / doc["buffers"][0]["uri"]).read_bytes()).decode()
    )
    doc["animations"][0]["name"] = "walk\nfps: 1000\nend: 99"
    clip = read_clip_bytes(json.dumps(doc).encode(), "evil\nend: 5.gltf")
    text = dump(clip)
    assert "\nfps: 1000" not in text and "\nend: 5" not in text
    back = loads(text, "again.yaml")
    assert back.name == "walk\nfps: 1000\nend: 99" and back.fps == clip.fps
    assert np.float32(back.end) == np.float32(clip.end)  # the file's float32, as its float32 text
    t = np.linspace(0, clip.end, 9)
    for name, values in clip.sample(t).items():
        assert np.allclose(values, back.sample(t)[name], atol=1e-5)


def test_a_piped_clip_names_the_file_it_came_from(tmp_path: Path) -> None:
    """import take.bvh | reduce - wrote 'from <stdin>'; the header names every source it came from."""
    import subprocess
    import sys

    take = ROOT / "tests" / "data" / "corpus" / "bvh" / "bvhio_example.bvh"
    animcli = f"{sys.executable} -m animcli"
    done = subprocess.run(f"{animcli} import {take} | {animcli} reduce - -q | {animcli} reduce - -q", shell=True,
                          capture_output=True, text=True, timeout=300, check=True)  # fmt: skip
    assert done.stdout.splitlines()[0] == f"# written by animcli from <stdin>, which came from {take}"
    assert loads(done.stdout).origins == ["<stdin>", str(take)]
