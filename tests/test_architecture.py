"""The seams of the architecture: every entry of every table and registry is reachable from the
command line and listed in its --help; clips built from arrays equal loaded ones; per-key
mixed rotation modes equal their oracles segment by segment."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import quaternion as npq
from click.testing import CliRunner
from conftest import same_rotation
from PIL import Image
from scipy.spatial.transform import Rotation, RotationSpline, Slerp

import animcli
from animcli.cli.main import cli
from animcli.curves.rotation_modes import ROTATION_MODE_TABLE
from animcli.curves.scalar_modes import SCALAR_MODE_TABLE
from animcli.formats import READERS, WRITERS
from animcli.rotation_forms import FORM_NAMES, ROTATION_FORM_TABLE

CLIP = """\
fps: 4
channels:
  x: {keys: [[0, 0], [1, 2], [2, 1]]}
  r: {keys: [{t: 0, quat: [1, 0, 0, 0]}, {t: 2, euler: [90, 0, 0]}]}
"""


def invoke(*args: str, input: str | None = None):
    return CliRunner().invoke(cli, list(args), input=input, catch_exceptions=False)


def help_text(*command: str) -> str:
    return " ".join(invoke(*command, "--help").output.split())


GLTF_SAMPLES = Path(__file__).resolve().parent / "data" / "corpus" / "gltf"


def _sample(reader: str, suffix: str) -> bytes:
    """A file each reader reads, for each of its suffixes."""
    if reader == "bvh":
        return (GLTF_SAMPLES.parent / "bvh" / "bvhio_example.bvh").read_bytes()
    if reader == "gltf":
        name = "BoxAnimated/BoxAnimated.glb" if suffix == ".glb" else "AnimatedTriangle/AnimatedTriangle.embedded.gltf"
        return (GLTF_SAMPLES / name).read_bytes()
    return CLIP.encode()


@pytest.mark.parametrize("name", list(READERS))
def test_every_reader_is_listed_and_reads_by_suffix_and_by_content(name, tmp_path):
    reader = READERS[name]
    assert name in help_text() and all(s in help_text() for s in reader.suffixes)
    for suffix in reader.suffixes:
        p = tmp_path / f"clip{suffix}"
        p.write_bytes(_sample(name, suffix))
        assert invoke("check", str(p)).exit_code == 0
        assert invoke("check", "-", input=_sample(name, suffix)).exit_code == 0  # told by its content


@pytest.mark.parametrize("name", [w.name for w in WRITERS.values() if w.kind == "table"])
def test_every_table_writer_is_listed_and_chosen_by_name_and_suffix(name, tmp_path):
    writer = WRITERS[name]
    assert name in help_text("interpolate")
    by_name = invoke("interpolate", "-", "--format", name, input=CLIP).output
    out = tmp_path / f"t{writer.suffixes[0]}"
    assert invoke("interpolate", "-", "-o", str(out), input=CLIP).exit_code == 0
    assert out.read_text() == by_name
    if name == "json":
        assert list(json.loads(by_name))[:2] == ["t", "x"]
    else:
        sep = "," if name == "csv" else "\t"
        assert by_name.splitlines()[0].split(sep)[:2] == ["t", "x"]


@pytest.mark.parametrize("name", [w.name for w in WRITERS.values() if w.kind == "animation"])
def test_every_animation_writer_is_listed_and_chosen_by_its_output(name, tmp_path):
    writer = WRITERS[name]
    assert name in help_text("render")
    out = tmp_path / "frames/" if writer.folder else tmp_path / f"a{writer.suffixes[0]}"
    target = f"{out}/" if writer.folder else str(out)
    r = invoke("render", "-", "-o", target, "--size", "32x32", "--fps", "2", input=CLIP)
    assert r.exit_code == 0, r.output
    first = sorted(Path(out).iterdir())[0] if writer.folder else out
    if name in ("mp4", "webm"):
        import imageio

        assert imageio.get_reader(first).get_meta_data()["size"] == (32, 32)
    elif name == "html":
        assert 'width="32" height="32"' in Path(first).read_text()
    else:
        with Image.open(first) as im:
            assert im.size == (32, 32)


def clip_for_mode(name: str) -> str:
    if name in ROTATION_MODE_TABLE:
        keys = "[{t: 0, quat: [1, 0, 0, 0]}, {t: 1, rotvec: [0, 0, 40]}, {t: 2, rotvec: [30, 0, 40]}]"
        return f"channels:\n  r: {{type: rotation, interp: {name}, keys: {keys}}}\n"
    extra = ", bezier: [0.3, 0, 0.7, 1]" if "bezier" in SCALAR_MODE_TABLE[name].required else ""
    return f"channels:\n  x: {{interp: {name}{extra}, keys: [[0, 0], [1, 2], [2, 1]]}}\n"


@pytest.mark.parametrize("name", [*SCALAR_MODE_TABLE, *ROTATION_MODE_TABLE])
def test_every_mode_is_listed_and_usable_from_a_clip_and_compare(name):
    assert name in re.split(r"[\s,.;:]+", help_text("plot"))
    text = clip_for_mode(name)
    r = invoke("check", "-", input=text)
    assert r.exit_code == 0 and name in r.output
    assert animcli.loads(text).channels[next(iter(animcli.loads(text).channels))].modes[0] == name
    from animcli.output.plot_data import from_clip
    from animcli.rotation_forms import Representation

    clip = animcli.loads(text)
    data = from_clip(clip, list(clip.channels), Representation("quat"), compare=[name])
    assert {c.group for c in data.panels[0].curves} == {name}


@pytest.mark.parametrize("form", list(ROTATION_FORM_TABLE))
def test_every_form_is_listed_and_usable_as_columns_keys_and_convert(form, rng):
    shown = FORM_NAMES[list(ROTATION_FORM_TABLE).index(form)]
    assert shown in help_text("interpolate") and shown in help_text("convert")
    rep = "euler:XYZ" if form == "euler" else form
    r = invoke("interpolate", "-", "--rotations", rep, "--channels", "r", "--times", "0.7", input=CLIP)
    assert r.exit_code == 0, r.output
    spec = ROTATION_FORM_TABLE[form]
    header, row = r.output.splitlines()
    assert header.split(",")[1:] == [f"r.{s}" for s in spec.suffixes]
    # the row read back as a key of that form, and through convert, is the same orientation
    numbers = [float(x) for x in row.split(",")[1:]]
    expected = animcli.loads(CLIP).sample([0.7])["r"]
    if form == "matrix":
        value = str(np.array(numbers).reshape(3, 3).tolist())
    elif form == "axis-angle":
        value = f"{numbers[:3]}, angle: {numbers[3]}"
    else:
        value = str(numbers)
    order = ", order: XYZ" if form == "euler" else ""
    key = f"channels:\n  r: {{keys: [{{t: 0, {spec.key_field}: {value}{order}}}]}}\n"
    assert same_rotation(animcli.loads(key).sample([0.0])["r"], expected) < 1e-12
    c = invoke("convert", rep, "quat", *map(str, numbers))
    assert c.exit_code == 0, c.output
    assert same_rotation(np.array([[float(x) for x in c.output.split()]]), expected) < 1e-12


def test_a_clip_from_arrays_equals_the_loaded_one():
    loaded = animcli.loads(CLIP)
    built = animcli.Clip.from_channels(
        {"x": animcli.ScalarChannel([0, 1, 2], [0, 2, 1]),
         "r": animcli.RotationChannel([0, 2], [[1, 0, 0, 0], animcli.rotations.quat_from_euler([90, 0, 0], "ZYX",
                                                                                               degrees=True)])},
        fps=4,
    )  # fmt: skip
    t = np.linspace(-1, 3, 41)
    for name in ("x", "r"):
        np.testing.assert_allclose(built.sample(t)[name], loaded.sample(t)[name], atol=1e-15)
    assert (built.start, built.end, built.fps) == (loaded.start, loaded.end, loaded.fps)
    assert [c.kind for c in built.channels.values()] == ["scalar", "rotation"]
    for bad in ("t", "a,b", "", "1x"):
        with pytest.raises(ValueError):
            animcli.Clip.from_channels({bad: animcli.ScalarChannel([0], [1.0])})


def test_per_key_mixed_rotation_modes_equal_their_oracles_segment_by_segment(rng):
    # even spacing so numpy-quaternion's squad is the oracle of squad segments
    t = np.arange(9.0)
    steps = animcli.rotations.quat_from_rotvec(rng.normal(size=(9, 3)) * 0.5)
    q = np.empty((9, 4))
    q[0] = steps[0]
    for j in range(1, 9):
        q[j] = animcli.rotations.quat_multiply(steps[j], q[j - 1])
    q = animcli.rotations.quat_sign_continuous(q)
    modes = ["slerp", "spline", "squad", "step", "nlerp", "slerp", "spline", "squad", "slerp"]
    mixed = animcli.RotationChannel(t, q, modes)
    r = Rotation.from_quat(np.roll(q, -1, axis=1))
    oracles = {
        "slerp": lambda s: np.roll(Slerp(t, r)(s).as_quat(), 1, axis=-1),
        "spline": lambda s: np.roll(RotationSpline(t, r)(s).as_quat(), 1, axis=-1),
        "squad": lambda s: npq.as_float_array(npq.squad(npq.as_quat_array(q), t, s)),
        "step": lambda s: q[np.floor(s).astype(int)],
    }
    for i, mode in enumerate(modes[:-1]):
        s = np.linspace(t[i], t[i + 1], 50, endpoint=False)
        if mode == "nlerp":
            u = (s - t[i])[:, None]
            n = (1 - u) * q[i] + u * q[i + 1]
            ref = n / np.linalg.norm(n, axis=1, keepdims=True)
        else:
            ref = oracles[mode](s)
        assert same_rotation(mixed.sample(s), ref) < 1e-12, mode


def test_the_core_imports_nothing_from_the_edges():
    import ast

    root = Path(animcli.__file__).parent
    core = [root / "rotations.py", root / "rotation_forms.py", root / "rotation_input.py", root / "clip.py",
            root / "convert.py", root / "timegrid.py", root / "skeleton.py", *root.glob("curves/*.py")]  # fmt: skip
    for path in core:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                name = ("." * node.level) + node.module
                assert not any(edge in name for edge in ("output", "cli", "formats", "loader", "click")), (path, name)


def test_sample_table_api_streams_blocks():
    from animcli.output.table import TableSpec
    from animcli.rotation_forms import Representation
    from animcli.timegrid import TimeGrid

    clip = animcli.loads(CLIP)
    spec = TableSpec(clip, ["x", "r"], Representation("quat"))
    blocks = list(spec.chunks(TimeGrid(0, 2, fps=4).blocks(3)))
    assert [len(b) for b in blocks] == [3, 3, 3] and spec.header()[:2] == ["t", "x"]
