"""``animcli export`` (issue 13, writing): exact channels play back as the clip to float32
rounding, baked ones within their bounds; read back by animcli's reader and, where Node is
present, by Khronos glTF-Validator and three.js (tests/js)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from animcli import loads
from animcli.cli.main import cli
from animcli.clip import Clip
from animcli.curves.rotation import RotationChannel
from animcli.curves.scalar import ScalarChannel
from animcli.formats import read_clip, read_clip_bytes
from animcli.formats.gltf_export import reduce_keys, write

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
CORPUS = ROOT / "tests" / "data" / "corpus" / "gltf"


def _export(clip_path: Path | str, out: Path, *flags: str) -> str:
    result = CliRunner().invoke(cli, ["export", str(clip_path), "-o", str(out), *flags])
    assert result.exit_code == 0, result.output
    return result.output


def _origins(clip: Clip, x: np.ndarray) -> dict[str, np.ndarray]:
    poses = clip.skeleton.poses(clip.sample(x), len(x), np.pi / 180 if clip.units == "degrees" else 1.0)  # type: ignore[union-attr]
    return {j.name: p.origin() for j, p in zip(clip.skeleton.joints, poses, strict=True)}  # type: ignore[union-attr]


@pytest.mark.parametrize("example", EXAMPLES, ids=[p.stem for p in EXAMPLES])
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_exported_skeletons_play_the_clip_within_the_bounds(example: Path, suffix: str, tmp_path: Path) -> None:
    out = tmp_path / f"{example.stem}{suffix}"
    _export(example, out, "--up", "keep")  # the channels as written (the turn to y up: below)
    original, back = read_clip(str(example)), read_clip(str(out))
    x = np.linspace(max(original.start, 0.0), original.end, 397)
    if original.skeleton is None:  # each rotation channel drives a node of its own name
        for name, ch in original.channels.items():
            d = np.einsum("ij,ij->i", ch.curve.sample(x), back.channels[f"{name}_rotation"].curve.sample(x))
            assert np.rad2deg(2 * np.arccos(np.clip(np.abs(d), 0, 1))).max() <= 0.0105, name
        return
    a, b = _origins(original, x), _origins(back, x)
    extent = max(float(np.max(np.abs(v))) for v in a.values()) + 1e-9
    depth = len(original.skeleton.joints)  # type: ignore[union-attr]
    # each joint's rotation is within 0.01 degrees: positions within that angle times the reach,
    # summed down the chain, plus float32 rounding
    tolerance = depth * np.deg2rad(0.01) * extent + 1e-5 * extent
    for name in a:
        assert np.max(np.abs(a[name] - b[name])) <= tolerance, (example.stem, name)


def every_mode_clip() -> Clip:
    """A clip with a channel of every mode glTF plays exactly."""
    t = np.array([0.0, 0.4, 1.0, 1.7, 2.5])
    rng = np.random.default_rng(3)
    p = rng.normal(size=(5, 3))
    q = rng.normal(size=(5, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    curves = {
        "step_v": ScalarChannel(t, p, "step"),
        "linear_v": ScalarChannel(t, p, "linear"),
        **{f"{m}_v": ScalarChannel(t, p, m) for m in ("catmull-rom", "natural", "pchip", "akima", "tcb")},
        "slerp_r": RotationChannel(t, q, "slerp"),
        "step_r": RotationChannel(t, q, "step"),
        "long_r": RotationChannel(t, q, "slerp", shortest=False),  # half turns split in two
        "hermite_r": RotationChannel(t, q, "hermite"),
    }
    return Clip.from_channels({k.replace("-", "_"): c for k, c in curves.items()}, end=2.5)


def test_exact_channels_are_written_as_glTF_plays_them(tmp_path: Path) -> None:
    clip = every_mode_clip()
    data, report = write(clip, "x.glb", up="keep")
    assert all("exact" in line for line in report), report
    out = tmp_path / "exact.glb"
    out.write_bytes(data)
    back = read_clip(str(out))
    x = np.linspace(-0.2, 2.7, 401)  # not at a key's time: float32 times move a step by 1e-8 s
    for name, ch in clip.channels.items():
        kind = "rotation" if ch.kind == "rotation" else "translation"
        ours, theirs = ch.curve.sample(x), back.channels[f"{name}_{kind}"].curve.sample(x)
        if ch.kind == "rotation":
            assert np.max(np.abs(np.abs(np.einsum("ij,ij->i", ours, theirs)) - 1)) < 1e-6, name
        else:
            np.testing.assert_allclose(theirs, ours, rtol=1e-6, atol=1e-6, err_msg=name)


def test_baked_channels_keep_their_bound_and_are_reported(tmp_path: Path) -> None:
    t = np.array([0.0, 1.0, 2.0])
    clip = Clip.from_channels({"eased": ScalarChannel(t, np.array([[0, 0, 0], [1, 2, 3], [0, 1, 0.0]]), "sine-in-out"),
                               "spun": RotationChannel(t, np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.0]]),
                                                       "squad")})  # fmt: skip
    for max_error, max_angle in ((1e-4, 0.01), (1e-2, 1.0)):
        data, report = write(clip, "x.glb", max_error, max_angle, up="keep")
        assert sum("baked" in line for line in report) == 2
        out = tmp_path / "baked.glb"
        out.write_bytes(data)
        back = read_clip(str(out))
        x = np.linspace(0, 2, 2001)
        v = np.abs(back.channels["eased_translation"].curve.sample(x) - clip.channels["eased"].curve.sample(x))
        assert v.max() <= max_error * 1.01 + 1e-6
        d = np.einsum("ij,ij->i", back.channels["spun_rotation"].curve.sample(x), clip.channels["spun"].curve.sample(x))
        assert np.rad2deg(2 * np.arccos(np.clip(np.abs(d), 0, 1))).max() <= max_angle * 1.05 + 1e-3


def test_reduce_keys_keeps_what_the_bound_needs() -> None:
    t = np.linspace(0, 1, 1001)
    v = np.stack([t, np.where(t < 0.5, 0.0, 1.0)], axis=1)  # a line and a step
    keep = reduce_keys(t, v, 1e-9, False)
    assert 0 in keep and 1000 in keep and len(keep) <= 6
    assert np.allclose(np.interp(t, t[keep], v[keep, 1]), v[:, 1], atol=1e-9)


CORPUS_ANIMATIONS = [(m, str(a)) for m in ("AnimatedCube", "AnimatedTriangle", "BoxAnimated", "RiggedFigure",
                                             "RiggedSimple", "SimpleSkin") for a in (0,)]  # fmt: skip
CORPUS_ANIMATIONS += [("InterpolationTest", str(a)) for a in range(9)]


def test_an_import_of_a_corpus_file_exports_the_same_animation(tmp_path: Path) -> None:
    for model, anim in CORPUS_ANIMATIONS:
        src = CORPUS / model / f"{model}.gltf"
        out = tmp_path / f"{model}.glb"
        _export(src, out, "--animation", anim)
        a, b = read_clip(str(src), animation=anim), read_clip(str(out))
        x = np.linspace(-0.1, a.end + 0.1, 301)
        for name, ch in a.channels.items():
            ours, theirs = ch.curve.sample(x), b.channels[name].curve.sample(x)
            if ch.kind == "rotation":
                assert np.max(np.abs(np.abs(np.einsum("ij,ij->i", ours, theirs)) - 1)) < 1e-6, (model, name)
            else:
                np.testing.assert_allclose(theirs, ours, atol=1e-5, err_msg=f"{model} {name}")


# --- the Khronos validator and three.js, where Node is present --------------------------------

NODE = shutil.which("node")
JS = ROOT / "tests" / "js"
HAVE_JS = (
    NODE is not None
    and (ROOT / "node_modules" / "gltf-validator").is_dir()
    and (ROOT / "node_modules" / "three").is_dir()
)
needs_node = pytest.mark.skipif(not HAVE_JS, reason="Node and the npm test packages (npm ci) are not installed")


def _validate(path: Path) -> None:
    report = json.loads(subprocess.run([NODE, str(JS / "validate.mjs"), str(path)], check=True, capture_output=True,
                                       text=True, cwd=ROOT).stdout)  # type: ignore[list-item]  # fmt: skip
    issues = report["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, (path.name, issues["messages"])


@needs_node
@pytest.mark.parametrize("example", EXAMPLES, ids=[p.stem for p in EXAMPLES])
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_the_khronos_validator_finds_no_errors_or_warnings(example: Path, suffix: str, tmp_path: Path) -> None:
    out = tmp_path / f"{example.stem}{suffix}"
    _export(example, out)
    _validate(out)


@needs_node
def test_the_validator_passes_every_mode_and_every_corpus_re_export(tmp_path: Path) -> None:
    for suffix in (".glb", ".gltf"):
        data, _ = write(every_mode_clip(), f"modes{suffix}")
        (tmp_path / f"modes{suffix}").write_bytes(data)
        _validate(tmp_path / f"modes{suffix}")
    for model, anim in CORPUS_ANIMATIONS:
        out = tmp_path / f"{model}{anim}.glb"
        _export(CORPUS / model / f"{model}.gltf", out, "--animation", anim)
        _validate(out)


@needs_node
@pytest.mark.parametrize("example", [*EXAMPLES, None], ids=[*(p.stem for p in EXAMPLES), "every-mode"])
def test_three_js_plays_what_animcli_samples(example: Path | None, tmp_path: Path) -> None:
    out = tmp_path / "played.glb"
    if example is None:
        out.write_bytes(write(every_mode_clip(), "modes.glb")[0])
    else:
        _export(example, out)
    clip = read_clip(str(out))
    x = np.linspace(0, clip.end, 23)
    played = json.loads(subprocess.run([NODE, str(JS / "play.mjs"), str(out), ",".join(map(repr, x.tolist()))],
                                       check=True, capture_output=True, text=True, cwd=ROOT).stdout)  # type: ignore[list-item]  # fmt: skip
    for node, values in played.items():
        for path, key in (("translation", "position"), ("rotation", "quaternion"), ("scale", "scale")):
            name = f"{node}_{path}"
            if name not in clip.channels:
                continue
            ours = clip.channels[name].curve.sample(x)
            theirs = np.array(values[key])
            if path == "rotation":
                theirs = theirs[:, [3, 0, 1, 2]]
                assert np.max(np.abs(np.abs(np.einsum("ij,ij->i", ours, theirs)) - 1)) < 1e-6, name
            else:
                np.testing.assert_allclose(theirs, ours, atol=1e-5, err_msg=name)


def _kinked(rng: np.random.Generator | None = None) -> str:
    """A sine-out vector channel with a key off the bake grid: its eased segment arrives flat and
    the next leaves steep, so the curve kinks at the key (issue 25, 10b)."""
    if rng is None:
        times, values = [0.0, 0.8842, 2.0], [[0, 0, 0], [1, 2, 0.5], [0, 0, 0]]
    else:
        times = np.sort(rng.uniform(0.05, 1.95, 3)).tolist()
        times = [0.0, *times, 2.0]
        values = rng.uniform(-2, 2, (len(times), 3)).tolist()
    keys = ", ".join(f"[{t!r}, {v}]" for t, v in zip(times, values, strict=True))
    return f"""animcli: 1
fps: 30
channels:
  p: {{type: vector, interp: sine-out, keys: [{keys}]}}
skeleton:
  root: {{translate: p, draw: [[0, 0, 0], [0, 0, 1]], children: {{tip: {{translate: [0, 0, 1]}}}}}}
"""


@pytest.mark.parametrize("seed", [None, 1, 2, 3, 4, 5, 6])
def test_a_bake_keeps_kinks_between_grid_times_and_reports_what_it_measured(seed: int | None) -> None:
    clip = loads(_kinked(None if seed is None else np.random.default_rng(seed)), "kink.yaml")
    data, report = write(clip, "kink.glb", 1e-4, 0.01, up="keep")
    back = read_clip_bytes(data, "kink.glb")
    t = np.unique(np.concatenate([np.linspace(0, 2, 40001), clip.channels["p"].key_times]))
    source = clip.sample(t)["p"]
    baked = back.sample(t)["root_translation"]
    worst = float(np.max(np.abs(source - baked)))
    assert worst <= 1e-4 * 1.05 + 1e-6, worst  # float32 keys; the grid missed a kink by 15-700x
    stated = [float(line.rsplit("max error ", 1)[1]) for line in report if line.startswith("p: baked")]
    assert stated and max(stated) <= 1e-4
    assert worst <= max(stated) * 1.5 + 1e-6  # the report measured it, between the grid times too


Z_TO_Y = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # -90 degrees about x (issue 26)


@pytest.mark.parametrize("suffix", [".glb", ".bvh"])
def test_a_z_up_clip_is_written_y_up_turned_at_its_roots(suffix: str, tmp_path: Path) -> None:
    """glTF and BVH are y up: a z-up 3D clip is turned once at its roots, so it stands up in every
    y-up tool (it lay on its side); --up keep writes its own axes."""
    robot = ROOT / "examples" / "robot.yaml"
    original = read_clip(str(robot))
    assert original.up == "z"
    x = np.linspace(0, original.end, 37)
    ours = original.joint_positions(x)
    size = max(float(np.max(np.abs(v))) for v in ours.values())
    for up, turn in (("y", Z_TO_Y), ("keep", np.eye(3))):
        out = tmp_path / f"robot-{up}{suffix}"
        _export(robot, out, "--up", up)
        back = read_clip(str(out))
        assert back.up == "y"
        theirs = back.joint_positions(x)
        for name, p in ours.items():
            np.testing.assert_allclose(theirs[name], p @ turn.T, atol=2e-4 * size, err_msg=f"{up} {name}")


def test_a_y_up_file_is_exported_untouched(tmp_path: Path) -> None:
    take = CORPUS.parent / "bvh" / "bvhio_example.bvh"
    _export(take, tmp_path / "again.bvh", "--order", "keep")
    a, b = read_clip(str(take)), read_clip(str(tmp_path / "again.bvh"))
    x = np.linspace(0, a.end, 11)
    for name, p in a.joint_positions(x).items():
        np.testing.assert_allclose(b.joint_positions(x)[name], p, atol=1e-9)


@needs_node
def test_three_js_world_positions_of_an_exported_z_up_clip_are_animcli_s_turned(tmp_path: Path) -> None:
    robot = ROOT / "examples" / "robot.yaml"
    out = tmp_path / "robot.glb"
    _export(robot, out)
    clip = read_clip(str(robot))
    x = np.linspace(0, clip.end, 23)
    played = json.loads(subprocess.run([NODE, str(JS / "play.mjs"), str(out), ",".join(map(repr, x.tolist()))],
                                       check=True, capture_output=True, text=True, cwd=ROOT).stdout)  # type: ignore[list-item]  # fmt: skip
    ours = clip.joint_positions(x)
    size = max(float(np.max(np.abs(v))) for v in ours.values())
    for name, p in ours.items():
        theirs = np.array(played[name]["world"])
        np.testing.assert_allclose(theirs, p @ Z_TO_Y.T, atol=2e-4 * size, err_msg=name)  # baked within bounds


SHAPES = """animcli: 1
fps: 10
channels:
  turn: {type: rotation, interp: slerp, keys: [{t: 0, euler: [0, 0, 0]}, {t: 1, euler: [60, 20, 10]}]}
  slide: {type: vector, keys: [[0, [0, 0, 0]], [1, [1, 0.5, 0]]]}
  bend: {keys: [[0, 0], [1, 45]]}
skeleton:
  base:
    translate: slide
    rotate: turn
    draw: [{box: [1, 0.5, 0.3], faces: distinct}, {circle: 0.2, at: [0, 0, 1]}]
    children:
      arm:
        translate: [0, 0, 1]
        rotate: {axis: [1, 0, 0], angle: bend}
        draw: [[0, 0, 0], [0, 1, 0], [0.2, 1, 0.3]]
        color: "#2ca02c"
        children:
          tip: {translate: [0, 1, 0], draw: [{line: [[0, 0, 0], [0, 0, 0.5]]}, {box: [0.2, 0.2, 0.2], fill: "#ffcc00"}]}
"""


def _drawn_world(clip: Clip, x: np.ndarray) -> dict[str, np.ndarray]:
    """Each joint's mesh vertices where animcli poses them ``(F, V, 3)``, in the clip's world."""
    from animcli.formats.gltf_meshes import shape_primitives

    poses = clip.skeleton.poses(clip.sample(x), len(x), clip.angle_scale)  # type: ignore[union-attr]
    out = {}
    for joint, pose in zip(clip.skeleton.joints, poses, strict=True):  # type: ignore[union-attr]
        local = [p for _, p, _, _, _ in shape_primitives(joint, 3)]
        if local:
            out[joint.name] = pose.apply(np.concatenate(local))
    return out


def test_draw_shapes_become_meshes_the_validator_passes(tmp_path: Path) -> None:
    """export wrote bare nodes: a viewer showed an empty scene (issue 26, item 3)."""
    clip = loads(SHAPES, "shapes.yaml")
    data, _ = write(clip, "shapes.glb")
    doc = json.loads(data[20 : 20 + int.from_bytes(data[12:16], "little")])
    assert {n["name"] for n in doc["nodes"] if "mesh" in n} == {"base", "arm", "tip"}
    modes = sorted({p["mode"] for m in doc["meshes"] for p in m["primitives"]})
    assert modes == [1, 3, 4]  # lines, a line strip, triangles
    assert len(doc["materials"]) >= 4
    bare, _ = write(clip, "shapes.glb", meshes=False)
    assert b'"meshes"' not in bare
    if HAVE_JS:
        (tmp_path / "shapes.glb").write_bytes(data)
        _validate(tmp_path / "shapes.glb")


@needs_node
def test_three_js_draws_the_meshes_where_animcli_draws_them(tmp_path: Path) -> None:
    clip = loads(SHAPES, "shapes.yaml")
    out = tmp_path / "shapes.glb"
    out.write_bytes(write(clip, "shapes.glb")[0])  # exact channels only: linear, slerp (and a bound angle)
    x = np.linspace(0, 1, 5)
    played = json.loads(subprocess.run([NODE, str(JS / "play.mjs"), str(out), ",".join(map(repr, x.tolist()))],
                                       check=True, capture_output=True, text=True, cwd=ROOT).stdout)  # type: ignore[list-item]  # fmt: skip
    ours = _drawn_world(clip, x)
    size = max(float(np.max(np.abs(v))) for v in ours.values())
    for name, vertices in ours.items():
        theirs = np.array(played[name]["vertices"])
        np.testing.assert_allclose(theirs, vertices @ Z_TO_Y.T, atol=1e-6 * size, err_msg=name)  # float32
